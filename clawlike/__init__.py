"""clawlike: 1D finite-volume wave propagation in LeVeque's form, with granular flows."""

__version__ = "0.1.0"
