"""Fixel host tool: the library (fixel.api) first, the CLI (fixel.cli) on top of it."""

__version__ = "0.1.0"
