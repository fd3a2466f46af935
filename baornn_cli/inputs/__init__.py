"""What a user writes: run configs, scenes, trajectories, and the checks that read them.

Every reader here turns a file or option into a frozen dataclass and raises
:class:`~baornn_cli.errors.BaornnError` with a one-line ``file: field: problem`` message.
"""
