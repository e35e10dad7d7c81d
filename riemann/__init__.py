"""Built-in entries; see clawlike.registry."""
