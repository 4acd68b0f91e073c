"""The ``feeler`` command. ``main(argv)`` is what the console script and the tests call."""

from feeler.cli.main import build_parser, main

__all__ = ["build_parser", "main"]
