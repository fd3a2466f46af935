"""A run that uses none of the newer options writes the log it wrote before they existed.

``tests/data/golden_log.json`` was computed at commit 38001fa (before joint limits, orientation,
SRDF, several robots and the ROS 2 export) from a recorded 1.5 s circle and a 1.0 s rectangle
on the shipped iiwa and rock, seed 7: the SHA-256 of every message of every channel in file
order (topic, log time, bytes), with only the wall-clock field ``compute_us`` of the step
message zeroed, and the ``baornn.run`` metadata with its version and command line left out.

Each new feature adds the run-file keys that switch it off to ``OFF`` (a feature on by default,
like velocity limits) and may add new keys to the recorded config; every key that existed keeps
its value. Everything else must stay the same to the bit. Regenerate the golden file only for a
deliberate change of the log contract: ``python tests/test_log_golden.py --write``.
"""

from __future__ import annotations

import hashlib
import json
import sys
from pathlib import Path

import pytest
from mcap.reader import make_reader

from baornn_cli.inputs.config import load_run_config
from baornn_cli.runlog.proto import RUN_META, STEP_TOPIC, step_message_class
from baornn_cli.sim.loop import prepare
from baornn_cli.sim.runner import record_run

GOLDEN = Path(__file__).parent / "data" / "golden_log.json"
RUNS = {"circle": 1.5, "rectangle": 1.0}
#: Run-file keys that switch off the features that are on by default (none before them).
OFF: dict[str, object] = {"velocity_limits": False}


def log_digest(path: Path) -> dict[str, object]:
    """The digest of a run log: one hash of every message, and the run metadata."""
    step_cls = step_message_class()
    h = hashlib.sha256()
    counts: dict[str, int] = {}
    meta: dict[str, object] = {}
    with open(path, "rb") as f:
        reader = make_reader(f)
        for _schema, channel, message in reader.iter_messages(log_time_order=False):
            data = message.data
            if channel.topic == STEP_TOPIC:
                step = step_cls.FromString(data)
                step.compute_us = 0.0
                data = step.SerializeToString()
            h.update(channel.topic.encode() + message.log_time.to_bytes(8, "little") + data)
            counts[channel.topic] = counts.get(channel.topic, 0) + 1
        for rec in reader.iter_metadata():
            if rec.name == RUN_META:
                skip = ("version", "command_line")
                meta = {k: v for k, v in rec.metadata.items() if k not in skip}
    return {"messages": h.hexdigest(), "counts": counts, "run_meta": meta}


def record(traj: str, out: Path, extra: dict[str, object]) -> Path:
    values = {"traj": traj, "lambda": 0.005, "duration": RUNS[traj], "seed": 7, **extra}
    record_run(prepare(load_run_config(None, values)), out, command_line=["baornn"])
    return out


@pytest.mark.parametrize("traj", sorted(RUNS))
def test_a_run_without_new_options_writes_the_log_it_wrote_before(
    traj: str, tmp_path: Path
) -> None:
    """Same seed, none of the new options: every message is the same to the bit, and every
    config key that existed before keeps its value."""
    golden = json.loads(GOLDEN.read_text())[traj]
    got = log_digest(record(traj, tmp_path / f"{traj}.mcap", OFF))
    assert got["counts"] == golden["counts"]
    assert got["messages"] == golden["messages"]
    run_meta, want_meta = got["run_meta"], golden["run_meta"]
    assert isinstance(run_meta, dict) and isinstance(want_meta, dict)
    config, want_config = json.loads(run_meta.pop("config")), json.loads(want_meta.pop("config"))
    assert {k: config.get(k) for k in want_config} == want_config
    for key, value in want_meta.items():
        if key == "json_keys":
            assert set(json.loads(value)) <= set(json.loads(run_meta[key]))
        else:
            assert run_meta[key] == value, key


if __name__ == "__main__" and sys.argv[1:] == ["--write"]:
    import tempfile

    with tempfile.TemporaryDirectory() as d:
        out = {t: log_digest(record(t, Path(d) / f"{t}.mcap", OFF)) for t in sorted(RUNS)}
    GOLDEN.write_text(json.dumps(out, indent=1, sort_keys=True) + "\n")
    print(f"wrote {GOLDEN}")
