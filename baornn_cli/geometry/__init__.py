"""Distances between the arm and the world: convex hulls and the geometry engines.

:mod:`~baornn_cli.geometry.engine` is the interface; ``coal_engine`` (default) and
``fcl_engine`` (certified cross-check) implement it.
"""
