"""Aspect-ratio scaling study of the sedimenting collapse (``clawlike scaling``)."""


def add_parser(subparsers, name: str) -> None:
    subparsers.add_parser(name, help="aspect-ratio scaling study (in progress)")
