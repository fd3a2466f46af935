"""Run log writer, reader and repair (docs/method.md, "The run log"), checked with the STANDARD
mcap reader and its protobuf decoder, never with our own classes."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import polars as pl
import pytest
from mcap.reader import make_reader
from mcap.stream_reader import StreamReader
from mcap.writer import Writer
from mcap_protobuf.decoder import DecoderFactory
from scipy.spatial.transform import Rotation

from baornn_cli.errors import OutputExistsError, RunLogError
from baornn_cli.runlog.proto import step_message_class
from baornn_cli.runlog.reader import read_result, read_run, repair
from baornn_cli.runlog.step_decode import decode_steps
from baornn_cli.runlog.step_encode import StepEncoder
from baornn_cli.runlog.writer import T0_NS, Recorder, StaticScene

TS = 0.001
M, L, NO = 7, 8, 2
FRAMES = tuple(f"link_{i}" for i in range(9))
TETRA_V = np.array([[0, 0, 0], [0.1, 0, 0], [0, 0.1, 0], [0, 0, 0.1]], dtype=float)
TETRA_F = np.array([[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]])


def static_scene() -> StaticScene:
    return StaticScene(
        frame_names=FRAMES,
        link_meshes=[(n, TETRA_V, TETRA_F) for n in FRAMES[1:]],
        obstacles=[("box", TETRA_V + np.array([0.5, 0, 0.3]), TETRA_F)],
        reference_path=np.column_stack([np.linspace(0, 1, 50), np.zeros(50), np.ones(50)]),
    )


def step_values(k: int) -> dict:
    """Deterministic, all-nonzero-ish values of step k."""
    rng = np.random.default_rng(k)
    ld = rng.random(L) + 0.01
    return dict(
        step=k, t=k * TS, q=rng.normal(size=M), x_ref=rng.normal(size=3),
        x_ee=rng.normal(size=3), error=float(rng.random()), min_distance=float(ld.min()),
        link_distances=ld, objective=float(rng.random()), accepted=bool(k % 3),
        antenna_length=float(rng.random()), step_size=float(rng.random()),
        compute_us=float(rng.random() * 100), obstacle_distances=rng.random(NO) + 0.01,
        self_distance=float(rng.random()),
    )  # fmt: skip


def _rot(k: int) -> np.ndarray:
    return Rotation.from_rotvec(np.outer(np.arange(len(FRAMES)), [0.2, -0.1, 0.01 * k + 3.1]))


def translations(k: int) -> np.ndarray:
    return np.arange(len(FRAMES))[:, None] * [0.0, 0.0, 0.1] + k * 1e-4


def transforms(k: int) -> np.ndarray:
    """Each frame's translation and quaternion (x, y, z, w) at step k, by scipy."""
    return np.hstack([translations(k), _rot(k).as_quat()])


def write_run(path: Path, n: int, status: str = "complete", **kw) -> Recorder:
    meta = {"config": {"ts": TS, "traj": "circle"}, "seed": 3, "ts": TS,
            "joint_names": [f"joint_{i}" for i in range(M)],
            "link_names": list(FRAMES[1:]), "ee_link": "link_8"}  # fmt: skip
    att = path.parent / "robot.urdf"
    att.write_text("<robot name='r'/>")
    rec = Recorder(path, meta, static_scene(), [att], **kw)
    for k in range(n):
        due = rec.frame_due(k * TS)
        closest = (np.array([0.1, 0.2, k * 1e-3]), np.array([0.5, 0.0, 0.3])) if due else None
        rec.write_step(**step_values(k), transforms=transforms(k) if due else None, closest=closest)
    rec.close(status, {"note": "synthetic"})
    return rec


@pytest.fixture(scope="module")
def run_file(tmp_path_factory: pytest.TempPathFactory) -> Path:
    path = tmp_path_factory.mktemp("rec") / "run.mcap"
    write_run(path, 1000)
    return path


def decoded(path: Path, topic: str) -> list:
    with open(path, "rb") as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        return list(reader.iter_decoded_messages(topics=[topic]))


def test_standard_reader_decodes_every_step_field(run_file: Path) -> None:
    """Every /baornn/step message decodes with mcap_protobuf to exactly what was written,
    at log_time = t0 + k*Ts, on schema baornn.Step."""
    msgs = decoded(run_file, "/baornn/step")
    assert len(msgs) == 1000
    for k, (schema, _channel, message, step) in enumerate(msgs):
        assert schema.name == "baornn.Step" and schema.encoding == "protobuf"
        assert message.log_time == T0_NS + k * 1_000_000
        want = step_values(k)
        for name, value in want.items():
            got = getattr(step, name)
            if isinstance(value, np.ndarray):
                assert list(got) == value.tolist(), name
            else:
                assert got == value, name


def test_encoder_bytes_identical_to_official_serializer() -> None:
    """The hand-packed encoder gives the bytes of Step(...).SerializeToString(), zeros, big
    step numbers (multi-byte varints) and long vectors (two-byte lengths) included."""
    cls = step_message_class()
    rng = np.random.default_rng(1)
    cases = ((7, 8, 1, 0), (7, 8, 0, 127), (7, 8, 3, 20000), (20, 3, 20, 2**40), (1, 0, 1, 5))
    for m, nl, no, step in cases:
        for zeros in (False, True):
            v = dict(step=step, t=0.0 if zeros else 1.5, q=rng.normal(size=m).tolist(),
                     x_ref=[0.0, 1.0, -2.0], x_ee=[1.0, 2.0, 3.0], error=0.0 if zeros else 0.1,
                     min_distance=float("inf"), link_distances=rng.random(nl).tolist(),
                     objective=-0.0 if zeros else 2.0, accepted=not zeros, antenna_length=1e-9,
                     step_size=0.0, compute_us=12.5, obstacle_distances=rng.random(no).tolist(),
                     self_distance=0.0 if zeros else float("inf"))  # fmt: skip
            vectors = ("q", "x_ref", "link_distances", "obstacle_distances")
            arrays = {k: np.array(v[k]) for k in vectors}
            ours = StepEncoder(m, nl, no).encode(**{**v, **arrays})
            if nl:  # proto serializers omit an empty packed field; decoding still agrees
                assert ours == cls(**v).SerializeToString()
            back = cls.FromString(ours)
            assert back.step == step and list(back.q) == v["q"] and back.accepted == v["accepted"]


def test_tf_timestamps_rate_and_poses(run_file: Path) -> None:
    """/tf is foxglove.FrameTransforms at ~50 Hz of sim time, every frame by name under
    "world", each transform's timestamp == log_time, rotation and translation as given."""
    msgs = decoded(run_file, "/tf")
    assert len(msgs) == 50  # 1 s of sim time at 50 Hz
    times = np.array([m[2].log_time for m in msgs])
    assert np.allclose(np.diff(times), 20_000_000)
    for schema, _c, message, tfs in msgs:
        assert schema.name == "foxglove.FrameTransforms"
        k = (message.log_time - T0_NS) // 1_000_000
        R = _rot(k).as_matrix()
        assert [tf.child_frame_id for tf in tfs.transforms] == list(FRAMES)
        for i, tf in enumerate(tfs.transforms):
            assert tf.parent_frame_id == "world"
            assert tf.timestamp.seconds * 10**9 + tf.timestamp.nanos == message.log_time
            quat = [tf.rotation.x, tf.rotation.y, tf.rotation.z, tf.rotation.w]
            assert np.allclose(Rotation.from_quat(quat).as_matrix(), R[i], atol=1e-12)
            tr = [tf.translation.x, tf.translation.y, tf.translation.z]
            assert np.allclose(tr, translations(k)[i])


def test_scene_topics(run_file: Path) -> None:
    """/baornn/scene (foxglove.SceneUpdate) holds frame-locked link meshes, obstacles and the
    reference path; /baornn/scene/live holds the end-effector trail and the closest-point
    segment; every entity timestamp == log_time."""
    static = decoded(run_file, "/baornn/scene")
    assert static and static[0][0].name == "foxglove.SceneUpdate"
    ents = {e.id: e for e in static[0][3].entities}
    for name in FRAMES[1:]:
        e = ents[f"link/{name}"]
        assert e.frame_id == name and e.frame_locked
        tri = e.triangles[0]
        assert np.allclose([[p.x, p.y, p.z] for p in tri.points], TETRA_V)
        assert list(tri.indices) == TETRA_F.ravel().tolist()
        assert tri.pose.orientation.w == 1.0
    assert ents["obstacle/box"].frame_id == "world" and not ents["obstacle/box"].frame_locked
    assert len(ents["reference_path"].lines[0].points) == 50
    live = decoded(run_file, "/baornn/scene/live")
    assert live[0][0].name == "foxglove.SceneUpdate" and len(live) == 50
    for _s, _c, message, update in [*static, *live]:
        for e in update.entities:
            assert e.timestamp.seconds * 10**9 + e.timestamp.nanos == message.log_time
    last = {e.id: e for e in live[-1][3].entities}
    assert len(last["ee_path"].lines[0].points) == 50  # 1 s so far, within the 2 s window
    seg = last["closest"].lines[0].points
    assert [seg[1].x, seg[1].y, seg[1].z] == [0.5, 0.0, 0.3]


def test_trail_is_a_trailing_window(tmp_path: Path) -> None:
    """The executed path shows only the last trail_s of sim time, not the whole run."""
    path = tmp_path / "trail.mcap"
    write_run(path, 600, trail_s=0.1)
    last = decoded(path, "/baornn/scene/live")[-1][3]
    assert len(next(e for e in last.entities if e.id == "ee_path").lines[0].points) == 5


def test_metadata_and_attachments(run_file: Path) -> None:
    """baornn.run (JSON values, t0_ns, ts, version, command line), baornn.result and the
    attachments are in the file; read_run decodes them."""
    with open(run_file, "rb") as f:
        reader = make_reader(f)
        meta = {m.name: m.metadata for m in reader.iter_metadata()}
        atts = {a.name: a.data for a in reader.iter_attachments()}
    run = meta["baornn.run"]
    assert json.loads(run["joint_names"]) == [f"joint_{i}" for i in range(M)]
    assert run["ee_link"] == "link_8" and int(run["t0_ns"]) == T0_NS
    assert json.loads(run["config"])["traj"] == "circle" and "version" in run
    assert "command_line" in run
    assert meta["baornn.result"]["status"] == "complete"
    assert atts == {"robot.urdf": b"<robot name='r'/>"}
    log = read_run(run_file)
    assert log.status == "complete" and log.result and log.result["note"] == "synthetic"
    assert log.result["steps"] == 1000 and log.meta["seed"] == 3


def test_read_run_table(run_file: Path) -> None:
    """read_run returns every step with the contract columns, vectors as List(Float64)."""
    steps = read_run(run_file).steps
    assert steps.height == 1000 and steps["step"].to_list() == list(range(1000))
    assert steps.schema["q"] == pl.List(pl.Float64)
    assert steps["q"][7].to_list() == step_values(7)["q"].tolist()
    assert steps["accepted"].dtype == pl.Boolean and steps["t"][999] == 999 * TS


@pytest.fixture(scope="module")
def chunked_file(tmp_path_factory: pytest.TempPathFactory) -> Path:
    path = tmp_path_factory.mktemp("chunks") / "run.mcap"
    write_run(path, 3000, flush_interval_s=0.0)  # a chunk every 64 steps
    return path


@pytest.mark.parametrize("fraction", [0.05, 0.3, 0.5, 0.77, 0.999])
def test_truncated_file_reads_as_prefix(chunked_file: Path, tmp_path: Path,
                                        fraction: float) -> None:  # fmt: skip
    """A file cut at an arbitrary byte reads as a prefix of the steps, status truncated."""
    data = chunked_file.read_bytes()
    cut = tmp_path / "cut.mcap"
    cut.write_bytes(data[: int(len(data) * fraction)])
    log = read_run(cut)
    n = log.steps.height
    assert log.status == "truncated"
    assert log.result is None or n == 3000  # a cut in the summary keeps every step
    assert 0 < n <= 3000 if fraction > 0.1 else n < 3000
    assert log.steps["step"].to_list() == list(range(n))
    assert log.steps["objective"].to_list() == [step_values(k)["objective"] for k in range(n)]


def test_repair_gives_indexed_file(chunked_file: Path, tmp_path: Path) -> None:
    """repair() of a torn file gives a file the standard reader reads via its summary,
    with every recovered step and a baornn.result marked truncated."""
    data = chunked_file.read_bytes()
    cut, fixed = tmp_path / "cut.mcap", tmp_path / "fixed.mcap"
    cut.write_bytes(data[: len(data) * 2 // 3])
    n = repair(cut, fixed)
    assert n == read_run(cut).steps.height > 0
    with open(fixed, "rb") as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        summary = reader.get_summary()
        assert summary is not None and summary.statistics is not None
        step_ch = next(c.id for c in summary.channels.values() if c.topic == "/baornn/step")
        assert summary.statistics.channel_message_counts[step_ch] == n
        assert {a.name for a in reader.iter_attachments()} == {"robot.urdf"}
    log = read_run(fixed)
    assert log.status == "truncated" and log.steps.height == n and log.meta["seed"] == 3
    with pytest.raises(OutputExistsError):
        repair(cut, fixed)


CHILD = textwrap.dedent(
    """
    import sys, time, numpy as np
    from pathlib import Path
    from baornn_cli.runlog.writer import Recorder, StaticScene
    rec = Recorder(Path(sys.argv[1]), {"ts": 0.001}, StaticScene(frame_names=("a",)))
    print("ready", flush=True)
    q, x, ld = np.zeros(7), np.zeros(3), np.ones(8)
    k = 0
    while True:
        rec.write_step(k, k * 0.001, q, x, x, 0.1, 1.0, ld, 0.2, True, 0.1, 0.1, 5.0,
                       transforms=np.eye(1, 7, 6), closest=None)
        print(k, time.monotonic(), flush=True)  # the writer's clock when step k was written
        k += 1
        time.sleep(0.0003)  # ~2-3k steps/s: a 1 MB chunk would take longer than 1 s to fill
    """
)


def test_sigkill_loses_at_most_about_one_second(tmp_path: Path) -> None:
    """A writer SIGKILLed after 2.3 s of its own clock has on disk every step but those of
    the last flush interval (1 s, plus the 64 steps between two clock reads), and read_run
    reads them as truncated. Times are the writer's clock at each step, as the child reports
    them, so a slow or loaded machine changes how many steps are lost, not the verdict."""
    path = tmp_path / "killed.mcap"
    env = {**os.environ, "PYTHONPATH": str(Path(__file__).resolve().parents[1])}
    times: list[float] = []
    with subprocess.Popen([sys.executable, "-c", CHILD, str(path)], stdout=subprocess.PIPE,
                          text=True, env=env) as proc:  # fmt: skip
        assert proc.stdout is not None
        assert proc.stdout.readline().strip() == "ready"
        for line in proc.stdout:
            k, t = line.split()
            assert int(k) == len(times)
            times.append(float(t))
            if times[-1] - times[0] >= 2.3:
                break
        proc.send_signal(signal.SIGKILL)
        times += [float(line.split()[1]) for line in proc.stdout.read().splitlines()]
    t = np.array(times)  # t[k]: when step k was written (a step after the last line is lost)
    recovered = read_run(path)
    assert recovered.status == "truncated" and recovered.steps.height > 0
    check_span = (t[64:] - t[:-64]).max()  # longest time between two flush checks
    lost_s = t[-1] - t[recovered.steps.height - 1]
    print(f"written {t.size}, recovered {recovered.steps.height}, lost {lost_s:.2f} s")
    assert lost_s <= 1.0 + check_span


def test_close_interrupted_round_trips(tmp_path: Path) -> None:
    """close("interrupted") at any point (also before any step) gives a valid indexed file
    whose status reads back as interrupted; a second close does nothing."""
    for n in (0, 37):
        path = tmp_path / f"int{n}.mcap"
        rec = write_run(path, n, status="interrupted")
        rec.close("complete")
        log = read_run(path)
        assert log.status == "interrupted" and log.steps.height == n
        assert list(log.steps.columns)[:3] == ["step", "t", "q"]
        with open(path, "rb") as f:
            assert make_reader(f).get_summary() is not None


def test_not_a_run_log(tmp_path: Path) -> None:
    """A non-MCAP file, or an MCAP without /baornn/step, is a one-line RunLogError naming it."""
    bad = tmp_path / "bad.mcap"
    bad.write_text("hello")
    with pytest.raises(RunLogError, match=r"bad\.mcap") as err:
        read_run(bad)
    assert "\n" not in str(err.value)
    other = tmp_path / "other.mcap"
    with open(other, "wb") as f:
        w = Writer(f)
        w.start()
        w.register_channel("/x", "json", 0)
        w.finish()
    with pytest.raises(RunLogError, match=r"other\.mcap.*/baornn/step"):
        read_run(other)


def test_existing_output_is_not_overwritten(run_file: Path) -> None:
    """With overwrite=False a Recorder refuses to replace an existing file."""
    with pytest.raises(OutputExistsError, match="exists"):
        Recorder(run_file, {"ts": TS}, static_scene(), overwrite=False)


def test_stream_reader_sees_torn_file_records(chunked_file: Path, tmp_path: Path) -> None:
    """Sanity: the standard stream reader itself fails at a tear (so read_run must stop there)."""
    cut = tmp_path / "cut.mcap"
    cut.write_bytes(chunked_file.read_bytes()[:5000])
    with open(cut, "rb") as f, pytest.raises(Exception):  # noqa: B017
        for _ in StreamReader(f).records:
            pass


def test_fast_decoder_matches_generic_decoder() -> None:
    """The vectorised decode of our own layout equals the per-message protobuf decode, which
    is used for any other encoding (here: the official serializer, zeros omitted)."""
    cls = step_message_class()
    enc = StepEncoder(M, L, NO)
    vals = [step_values(k) for k in (0, 1, 127, 128, 16383, 16384, 70000)]
    ours = [enc.encode(**d) for d in vals]
    official = [cls(**{k: v.tolist() if isinstance(v, np.ndarray) else v
                       for k, v in d.items()}).SerializeToString() for d in vals]  # fmt: skip
    official[0] = cls(step=0, q=[0.0] * M, x_ref=[0.0] * 3, x_ee=[0.0] * 3,
                      link_distances=[1.0] * L,
                      obstacle_distances=[1.0] * NO).SerializeToString()  # fmt: skip
    fast, slow = decode_steps(ours, M, L, NO), decode_steps(official, M, L, NO)
    for name in fast:
        if name != "t":  # arm_distance: absent in both (a run of one robot), NaN
            assert np.array_equal(fast[name][1:], slow[name][1:], equal_nan=True), name
    assert fast["step"].tolist() == [0, 1, 127, 128, 16383, 16384, 70000]
    assert slow["t"][0] == 0.0 and slow["q"][0].tolist() == [0.0] * M


def test_recorder_rejects_vectors_it_cannot_pack_as_float64(tmp_path: Path) -> None:
    """The step encoder packs the vectors' bytes: a float32 q (or a list) at the first step is
    a TypeError naming the field, not a corrupt log."""
    rec = Recorder(tmp_path / "r.mcap", {"ts": TS}, StaticScene(frame_names=("a",)))
    v = step_values(0)
    for name, bad in (("q", v["q"].astype(np.float32)), ("link_distances", [0.1] * L)):
        with pytest.raises(TypeError, match=name):
            rec.write_step(**{**v, name: bad})
    rec.write_step(**v)
    rec.close("complete")
    assert len(decoded(tmp_path / "r.mcap", "/baornn/step")) == 1


@pytest.mark.parametrize("fraction", [1.0, 0.999, 0.5])
def test_read_result_is_read_runs_result(chunked_file: Path, tmp_path: Path,
                                         fraction: float) -> None:  # fmt: skip
    """read_result (the summary's metadata index: no message read) gives read_run's result,
    for a complete log and, read front to back, for torn ones (cut in the summary: the
    result, written before it, is still there; cut in the data: no result)."""
    data = chunked_file.read_bytes()
    cut = tmp_path / "cut.mcap"
    cut.write_bytes(data[: int(len(data) * fraction)])
    want = read_run(cut).result
    assert read_result(cut) == want
    assert (want is None) == (fraction == 0.5)
    assert want is None or want["note"] == "synthetic"
