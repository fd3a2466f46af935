"""Entry point for ``python -m baornn_cli``."""

from baornn_cli.cli.app import main

main()
