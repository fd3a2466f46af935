"""baornn: batch experiments with the BAORNN controller for redundant manipulators."""

__version__ = "0.1.0"
