"""The run log: one MCAP file per run, written for Foxglove and read back for reports.

Write: ``writer`` (topics, metadata) with ``proto`` (``baornn.Step``), ``foxwire`` (Foxglove
messages) and ``layout``. Read: ``reader`` (complete and torn files), ``frames`` (``/tf`` and the
scene), ``runparams`` (the recorded run parameters).
"""
