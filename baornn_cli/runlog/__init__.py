"""The run log: one MCAP file per run, written for Foxglove and read back for reports.

Write: ``writer`` (``Recorder``: topics, metadata, flushing) with ``scene`` (the ``/tf`` and
scene messages), ``proto`` (the ``baornn.Step`` schema), ``step_encode`` / ``step_decode``
(its wire codec), ``foxwire`` (Foxglove messages) and ``layout``. Read: ``reader`` (complete
and torn files), ``frames`` (``/tf`` and the scene), ``runparams`` (the recorded run parameters).
"""
