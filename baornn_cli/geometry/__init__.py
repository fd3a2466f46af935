"""Distances between the arm and the world: convex hulls and the geometry engines.

:mod:`~baornn_cli.geometry.engine` is the interface and
:func:`~baornn_cli.geometry.engines.make_engine` builds one by name; ``coal_engine`` (default)
and ``fcl_engine`` (certified cross-check) implement it.
"""
