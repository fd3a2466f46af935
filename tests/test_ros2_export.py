"""ROS 2 export (docs/ros2.md): the bag is read back with ``rosbags``, a ROS 2 reader that did
not write it, and compared with the run log read by the standard ``mcap`` reader and its
protobuf decoder, never with our own reading code."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
import yaml
from conftest import write_file
from mcap.reader import make_reader
from mcap.records import Attachment, Channel, Message, Metadata, Schema
from mcap.stream_reader import StreamReader
from mcap_protobuf.decoder import DecoderFactory
from rosbags.highlevel import AnyReader
from rosbags.rosbag2 import Reader
from rosbags.typesys import Stores, get_types_from_msg, get_typestore

from baornn_cli.inputs.config import load_run_config
from baornn_cli.runlog.ros2_export import export_ros2, step_rows, tf_frame
from baornn_cli.runlog.ros2_msgs import MSG, full_text, ros_type
from baornn_cli.runlog.writer import Recorder, StaticScene
from baornn_cli.sim.loop import STOP_POLL, prepare, simulate
from baornn_cli.sim.runner import attachments, record_run, run_metadata, static_scene

JAZZY = get_typestore(Stores.ROS2_JAZZY)
MOVING_SCENE = """\
obstacles:
  - name: ball
    sphere: {radius: 0.05}
    motion:
      type: waypoints
      times: [0, 1]
      points: [[0.0, 0.95, 0.7], [0.0, 0.85, 0.7]]
"""


def log_side(path: Path) -> dict:
    """The run log by the standard stream reader (a torn file too: up to the tear): steps,
    their log times, /tf messages, attachments and the run metadata."""
    out: dict = {"steps": [], "step_ns": [], "tf": [], "attachments": {}, "meta": {}}
    factory, schemas, decoders = DecoderFactory(), {}, {}
    with open(path, "rb") as f:
        try:
            for rec in StreamReader(f, emit_chunks=False).records:
                if isinstance(rec, Schema):
                    schemas[rec.id] = rec
                elif isinstance(rec, Channel):
                    decode = factory.decoder_for(rec.message_encoding, schemas.get(rec.schema_id))
                    decoders[rec.id] = (rec.topic, decode)
                elif isinstance(rec, Message):
                    topic, decode = decoders[rec.channel_id]
                    if topic == "/baornn/step":
                        out["steps"].append(decode(rec.data))
                        out["step_ns"].append(rec.log_time)
                    elif topic == "/tf":
                        out["tf"].append((rec.log_time, decode(rec.data)))
                elif isinstance(rec, Attachment):
                    out["attachments"][rec.name] = rec.data
                elif isinstance(rec, Metadata) and rec.name == "baornn.run":
                    out["meta"] = rec.metadata
        except Exception:  # the tear
            pass
    return out


def bag_messages(bag: Path) -> dict[str, list]:
    """Every message of the bag by topic: (log time, decoded), decoded by rosbags."""
    out: dict[str, list] = {}
    with AnyReader([bag], default_typestore=JAZZY) as reader:
        for con, t, raw in reader.messages():
            out.setdefault(con.topic, []).append((t, reader.deserialize(raw, con.msgtype)))
    return out


def export(log: Path, tmp: Path, **kw) -> tuple[Path, dict[str, list]]:
    bag = tmp / (log.stem + "_bag")
    export_ros2(log, bag, **kw)
    return bag, bag_messages(bag)


@pytest.fixture(scope="module")
def circle(tmp_path_factory: pytest.TempPathFactory):
    tmp = tmp_path_factory.mktemp("circle")
    exp = prepare(load_run_config(None, {"traj": "circle", "duration": 0.5}))
    log = tmp / "circle.mcap"
    record_run(exp, log, command_line=["test"])
    bag, msgs = export(log, tmp)
    return exp, log, bag, msgs


@pytest.fixture(scope="module")
def moving(tmp_path_factory: pytest.TempPathFactory):
    tmp = tmp_path_factory.mktemp("moving")
    scene = write_file(tmp, "ball.yaml", MOVING_SCENE)
    exp = prepare(load_run_config(None, {"traj": "circle", "duration": 0.3, "scene": str(scene)}))
    log = tmp / "moving.mcap"
    record_run(exp, log, command_line=["test"])
    return log, *export(log, tmp)


@pytest.fixture(scope="module")
def interrupted(tmp_path_factory: pytest.TempPathFactory):
    tmp = tmp_path_factory.mktemp("stopped")
    exp = prepare(load_run_config(None, {"traj": "circle", "duration": 1.0}))
    polls = [0]

    def should_stop() -> bool:
        polls[0] += 1
        return polls[0] * STOP_POLL >= 300

    log = tmp / "stopped.mcap"
    assert record_run(exp, log, command_line=["test"], should_stop=should_stop).status == (
        "interrupted"
    )
    return log, *export(log, tmp)


@pytest.fixture(scope="module")
def torn(tmp_path_factory: pytest.TempPathFactory):
    """A real run recorded with a chunk every 64 steps, cut at 60% of its bytes (a SIGKILL)."""
    tmp = tmp_path_factory.mktemp("torn")
    exp = prepare(load_run_config(None, {"traj": "circle", "duration": 0.6}))
    full = tmp / "full.mcap"
    rec = Recorder(full, run_metadata(exp, ["test"]), static_scene(exp), attachments(exp),
                   flush_interval_s=0.0)  # fmt: skip
    simulate(exp, rec)
    rec.close("complete")
    log = tmp / "torn.mcap"
    log.write_bytes(full.read_bytes()[: int(full.stat().st_size * 0.6)])
    return log, *export(log, tmp)


RUNS = ["circle", "moving", "interrupted", "torn"]


def run_of(request: pytest.FixtureRequest, name: str) -> tuple[Path, Path, dict]:
    value = request.getfixturevalue(name)
    return (value[1], value[2], value[3]) if name == "circle" else value


@pytest.mark.parametrize("name", RUNS)
def test_joint_states_are_the_logs_q(request: pytest.FixtureRequest, name: str) -> None:
    """One /joint_states per logged step, stamped with the step's log time, with the logged
    joint names, positions equal to the log's q and velocities its step differences / ts."""
    log, _, msgs = run_of(request, name)
    side = log_side(log)
    js = msgs["/joint_states"]
    q = np.array([list(s.q) for s in side["steps"]])
    assert len(js) == len(q) > 0
    assert [t for t, _ in js] == side["step_ns"]
    for (t, m), ns in zip(js, side["step_ns"], strict=True):
        assert m.header.stamp.sec * 10**9 + m.header.stamp.nanosec == t == ns
    names = [f"joint_{i}" for i in range(1, 8)]
    assert all(list(m.name) == names for _, m in js)
    np.testing.assert_array_equal(np.array([m.position for _, m in js]), q)
    v = np.array([m.velocity for _, m in js])
    np.testing.assert_allclose(v[1:], np.diff(q, axis=0) / 1e-3, rtol=1e-12, atol=1e-12)
    q0 = np.array(json.loads(side["meta"]["q0"]))
    np.testing.assert_allclose(v[0], (q[0] - q0) / 1e-3, rtol=1e-12, atol=1e-12)


@pytest.mark.parametrize("name", RUNS)
def test_every_tf_transform_is_the_logs(request: pytest.FixtureRequest, name: str) -> None:
    """Every Foxglove /tf transform is in the bag at its stamp with its parent, child and values:
    on /tf, or on /tf_static (once, at the first stamp) if it never changes in the log."""
    log, _, msgs = run_of(request, name)
    fox = log_side(log)["tf"]
    assert fox
    static = {}
    for _, m in msgs.get("/tf_static", []):
        for tf in m.transforms:
            static[tf.child_frame_id] = tf
    dynamic = {t: {tf.child_frame_id: tf for tf in m.transforms} for t, m in msgs["/tf"]}
    assert len(dynamic) == len(fox)
    for ns, m in fox:
        for tf in m.transforms:
            got = dynamic[ns].get(tf.child_frame_id) or static[tf.child_frame_id]
            assert got.header.frame_id == tf.parent_frame_id
            r, tr = tf.rotation, tf.translation
            want = [tr.x, tr.y, tr.z, r.x, r.y, r.z, r.w if r.ListFields() else 1.0]
            g = got.transform
            have = [g.translation.x, g.translation.y, g.translation.z,
                    g.rotation.x, g.rotation.y, g.rotation.z, g.rotation.w]  # fmt: skip
            assert have == want
            if tf.child_frame_id in dynamic[ns]:
                assert got.header.stamp.sec * 10**9 + got.header.stamp.nanosec == ns


def test_fixed_frames_go_to_tf_static_and_moving_obstacles_to_tf(moving) -> None:
    """The arm's base never moves: it is on /tf_static only; the ball moves: it is on /tf with
    the links; /tf_static is transient-local (latched), /tf volatile."""
    _, bag, msgs = moving
    static = {tf.child_frame_id for _, m in msgs["/tf_static"] for tf in m.transforms}
    moving_frames = {tf.child_frame_id for _, m in msgs["/tf"] for tf in m.transforms}
    assert "link_0" in static and "link_0" not in moving_frames
    assert {"obstacle/ball", "link_7"} <= moving_frames
    with Reader(bag) as r:
        qos = {c.topic: c.ext.offered_qos_profiles[0].durability.name for c in r.connections}
    assert qos["/tf_static"] == qos["/robot_description"] == "TRANSIENT_LOCAL"
    assert qos["/tf"] == qos["/joint_states"] == "VOLATILE"


def test_robot_description_is_the_urdf(circle) -> None:
    """/robot_description is one std_msgs/String: the URDF file the run used, as given."""
    exp, _, _, msgs = circle
    (msg,) = msgs["/robot_description"]
    assert msg[1].data == Path(exp.robot.urdf_path).read_text()


def test_types_and_counts(circle) -> None:
    """Each topic has its standard type and the count the log implies."""
    _, log, bag, msgs = circle
    side = log_side(log)
    n, frames = len(side["steps"]), len(side["tf"])
    with Reader(bag) as r:
        types = {c.topic: c.msgtype for c in r.connections}
    assert types == {
        "/robot_description": "std_msgs/msg/String",
        "/tf_static": "tf2_msgs/msg/TFMessage",
        "/tf": "tf2_msgs/msg/TFMessage",
        "/baornn/markers": "visualization_msgs/msg/MarkerArray",
        "/joint_states": "sensor_msgs/msg/JointState",
        "/baornn/reference": "geometry_msgs/msg/PointStamped",
        "/baornn/error": "std_msgs/msg/Float64",
        "/baornn/min_distance": "std_msgs/msg/Float64",
        "/baornn/trajectory": "trajectory_msgs/msg/JointTrajectory",
    }
    counts = {k: len(v) for k, v in msgs.items()}
    assert counts["/joint_states"] == counts["/baornn/reference"] == counts["/baornn/error"] == n
    assert counts["/tf"] == frames and counts["/baornn/markers"] == frames + 1
    error = np.array([m.data for _, m in msgs["/baornn/error"]])
    np.testing.assert_array_equal(error, [s.error for s in side["steps"]])
    ref = np.array([[m.point.x, m.point.y, m.point.z] for _, m in msgs["/baornn/reference"]])
    np.testing.assert_array_equal(ref, [list(s.x_ref) for s in side["steps"]])


def test_markers_show_obstacles_path_and_closest_segment(circle) -> None:
    """The first MarkerArray holds the rock (TRIANGLE_LIST in the world), the links (frame-locked
    to their frames) and the reference path (LINE_STRIP); later ones the closest segment."""
    _, _, _, msgs = circle
    first = msgs["/baornn/markers"][0][1].markers
    by_ns = {}
    for m in first:
        by_ns.setdefault(m.ns, []).append(m)
    assert by_ns["obstacle"][0].type == 11 and by_ns["obstacle"][0].header.frame_id == "world"
    assert len(by_ns["obstacle"][0].points) % 3 == 0 and len(by_ns["obstacle"][0].points) > 0
    assert by_ns["reference_path"][0].type == 4 and len(by_ns["reference_path"][0].points) == 1000
    links = by_ns["link"]
    assert len(links) == 8 and all(m.frame_locked and m.type == 11 for m in links)
    assert {m.header.frame_id for m in links} == {f"link_{i}" for i in range(8)}
    segment = msgs["/baornn/markers"][1][1].markers[0]
    assert segment.ns == "closest" and segment.type == 5 and len(segment.points) == 2


def test_trajectory_is_the_executed_path(circle) -> None:
    """/baornn/trajectory: one JointTrajectory, header stamp 0 (start on receipt), a point per
    step with the joint states' positions and velocities, time_from_start the step's t."""
    _, _, _, msgs = circle
    ((_, traj),) = msgs["/baornn/trajectory"]
    js = msgs["/joint_states"]
    assert traj.header.stamp.sec == traj.header.stamp.nanosec == 0
    assert list(traj.joint_names) == list(js[0][1].name) and len(traj.points) == len(js)
    for p, (_, m), k in zip(traj.points, js, range(len(js)), strict=True):
        assert list(p.positions) == list(m.position) and list(p.velocities) == list(m.velocity)
        assert p.time_from_start.sec * 10**9 + p.time_from_start.nanosec == k * 10**6


def test_metadata_yaml_is_what_rosbag2_reads(circle) -> None:
    """metadata.yaml has every field rosbag2's reader needs, rosbags' reader opens it, and its
    values are the bag's: times, counts per topic, types, CDR, QoS equal to the channels'."""
    _, _, bag, msgs = circle
    info = yaml.safe_load((bag / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    assert info["version"] == 8 and info["storage_identifier"] == "mcap"
    stamps = [t for v in msgs.values() for t, _ in v]
    assert info["starting_time"]["nanoseconds_since_epoch"] == min(stamps)
    assert info["duration"]["nanoseconds"] == max(stamps) - min(stamps)
    assert info["message_count"] == len(stamps)
    (mcap_name,) = info["relative_file_paths"]
    assert (bag / mcap_name).is_file() and info["files"][0]["path"] == mcap_name
    assert info["files"][0]["message_count"] == len(stamps)
    with open(bag / mcap_name, "rb") as f:
        summary = make_reader(f).get_summary()
    channels = {c.topic: c for c in summary.channels.values()}
    schemas = summary.schemas
    assert len(info["topics_with_message_count"]) == len(msgs)
    for entry in info["topics_with_message_count"]:
        meta = entry["topic_metadata"]
        assert entry["message_count"] == len(msgs[meta["name"]])
        assert meta["serialization_format"] == "cdr"
        channel = channels[meta["name"]]
        assert meta["offered_qos_profiles"] == channel.metadata["offered_qos_profiles"]
        assert yaml.safe_load(meta["offered_qos_profiles"])[0]["reliability"] == 1
        assert meta["type"] == schemas[channel.schema_id].name
        assert schemas[channel.schema_id].encoding == "ros2msg"
    with Reader(bag) as r:  # rosbags' rosbag2 reader accepts the file as it is
        assert r.message_count == len(stamps)
        assert {c.topic: c.msgcount for c in r.connections} == {k: len(v) for k, v in msgs.items()}


@pytest.mark.parametrize("name", sorted(MSG))
def test_definitions_are_rosbag2s_full_texts(name: str) -> None:
    """Each schema's full text parses (by rosbags) into the very fields of ROS 2 Jazzy's type
    and of every type it uses, as rosbags' Jazzy type store knows them."""
    types = get_types_from_msg(full_text(name), ros_type(name))
    for typ, (consts, fields) in types.items():
        want = JAZZY.fielddefs[typ]
        assert [f[0] for f in fields] == [f[0] for f in want[1]], typ
        assert sorted(c[0] for c in consts) == sorted(c[0] for c in want[0]), typ
    text = full_text(name)
    assert text.startswith(MSG[name]) and text.count("=" * 80 + "\nMSG: ") == len(types) - 1


def test_rate_decimates_the_per_step_topics(circle, tmp_path: Path) -> None:
    """--rate 100 on a 1 kHz run: a joint state every 10 ms of sim time (the step that starts
    each period), the trajectory alike; velocities still the step's own difference."""
    _, log, _, full = circle
    _, msgs = export(log, tmp_path, rate_hz=100.0)
    js = msgs["/joint_states"]
    assert len(js) == len(full["/joint_states"]) // 10 + 1
    t0 = full["/joint_states"][0][0]
    assert [t - t0 for t, _ in js] == [k * 10_000_000 for k in range(len(js))]
    assert len(msgs["/baornn/trajectory"][0][1].points) == len(js) == len(msgs["/baornn/error"])
    np.testing.assert_array_equal(js[3][1].velocity, full["/joint_states"][30][1].velocity)
    assert step_rows(np.arange(5) * 1e-3, None).tolist() == list(range(5))


def test_tracking_error_recomputed_from_the_bag(circle) -> None:
    """Round trip: the robot's FK of the bag's /joint_states positions against the path at the
    stamps' sim times gives back the log's tracking error."""
    exp, _, _, msgs = circle
    js, err = msgs["/joint_states"], msgs["/baornn/error"]
    t0 = js[0][0]
    t = np.array([(t - t0) * 1e-9 for t, _ in js])
    q = np.array([m.position for _, m in js])
    _, x_ee = exp.robot.fk_batch(q)
    e = np.linalg.norm(exp.trajectory.sample(t) - x_ee, axis=1)
    np.testing.assert_allclose(e, [m.data for _, m in err], rtol=0, atol=1e-9)


def test_prefixed_names_and_leading_slashes(tmp_path: Path) -> None:
    """Joint and frame names are exported as logged (``left/joint_1``, ``left/link_1``); a
    leading ``/`` is dropped from tf frame ids (tf2 rejects it), inner ones stay."""
    frames = ("/left/base", "left/link_1")
    meta = {"config": {}, "ts": 0.001, "joint_names": ["left/joint_1"], "q0": [0.0]}
    log = tmp_path / "prefixed.mcap"
    with Recorder(log, meta, StaticScene(frame_names=frames)) as rec:
        for k in range(40):
            q = np.array([0.01 * k])
            tf = np.array([[0, 0, 0, 0, 0, 0, 1], [0.1 * k, 0, 0, 0, 0, 0, 1]], dtype=float)
            rec.write_step(k, k * 1e-3, q, np.zeros(3), [0.0, 0, 0], 0.0, 1.0, np.ones(1), 0.0,
                           True, 0.0, 0.0, 1.0, transforms=tf)  # fmt: skip
    _, msgs = export(log, tmp_path)
    assert list(msgs["/joint_states"][0][1].name) == ["left/joint_1"]
    static = msgs["/tf_static"][0][1].transforms
    assert [tf.child_frame_id for tf in static] == ["left/base"]
    assert {tf.child_frame_id for _, m in msgs["/tf"] for tf in m.transforms} == {"left/link_1"}
    assert tf_frame("/world") == "world" and tf_frame("left/link_1") == "left/link_1"


def test_interrupted_and_torn_runs_export_what_they_hold(interrupted, torn) -> None:
    """An interrupted run exports its steps and says so; a torn one (cut mid-file) exports
    every step before the tear, fewer than it ran, and is marked truncated."""
    for (log, bag, msgs), status in ((interrupted, "interrupted"), (torn, "truncated")):
        info = yaml.safe_load((bag / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
        assert info["custom_data"]["baornn_status"] == status
        assert len(msgs["/joint_states"]) == len(log_side(log)["steps"])
    assert 0 < len(torn[2]["/joint_states"]) < 600
    assert 250 <= len(interrupted[2]["/joint_states"]) < 1000


def test_cli_bad_input_is_one_line_exit_2(circle, tmp_path: Path) -> None:
    """An existing output without --force, a file that is not a baornn log, --rate <= 0, an
    unknown --to, a directory that is not a bag even with --force: one line, exit 2, nothing
    written or removed; --force replaces a bag."""
    from conftest import baornn, one_line_error

    log = circle[1]
    bag = tmp_path / "bag"
    export_ros2(log, bag)
    before = (bag / "metadata.yaml").read_text()
    assert "exists" in one_line_error(baornn("export", str(log), "-o", str(bag)))
    assert (bag / "metadata.yaml").read_text() == before
    text = write_file(tmp_path, "notes.mcap", "not a log")
    out = tmp_path / "out"
    assert "not an MCAP file" in one_line_error(baornn("export", str(text), "-o", str(out)))
    other = tmp_path / "other.mcap"
    with open(other, "wb") as f:  # an MCAP file, but not a baornn log
        from mcap.writer import Writer

        w = Writer(f)
        w.start()
        w.finish()
    assert "not a baornn run log" in one_line_error(baornn("export", str(other), "-o", str(out)))
    for rate in ("0", "-1", "nan"):
        line = one_line_error(baornn("export", str(log), "-o", str(out), "--rate", rate))
        assert "--rate" in line
    assert "--to" in one_line_error(baornn("export", str(log), "-o", str(out), "--to", "ros1"))
    assert not out.exists()
    keep = write_file(tmp_path / "mine", "notes.txt", "mine")  # not a bag: --force keeps it
    line = one_line_error(baornn("export", str(log), "-o", str(keep.parent), "--force"))
    assert "not a rosbag2 bag" in line and keep.read_text() == "mine"
    proc = baornn("export", str(log), "-o", str(bag), "--force", "--rate", "50")
    assert proc.returncode == 0 and "wrote" in proc.stderr
    with Reader(bag) as r:
        assert {c.topic: c.msgcount for c in r.connections}["/joint_states"] == 26  # 0.5 s


def test_an_orientation_reference_gives_pose_stamped(tmp_path: Path) -> None:
    """Steps that carry ``x_ref_quat`` (x, y, z, w) give /baornn/reference as PoseStamped with
    that orientation; without it, PointStamped (the other tests)."""
    import polars as pl

    from baornn_cli.runlog.ros2_bag import BagWriter
    from baornn_cli.runlog.ros2_export import _write_reference

    quat = [[0.0, 0.0, np.sin(0.1 * k), np.cos(0.1 * k)] for k in range(3)]
    steps = pl.DataFrame({"x_ref": [[0.1 * k, 0.2, 0.3] for k in range(3)], "x_ref_quat": quat})
    bag = tmp_path / "oriented"
    bag.mkdir()
    writer = BagWriter(bag, "oriented_0.mcap")
    _write_reference(writer, steps, np.arange(3), [10, 20, 30], "world")
    writer.close()
    msgs = bag_messages(bag)["/baornn/reference"]
    assert [type(m).__name__ for _, m in msgs] == ["geometry_msgs__msg__PoseStamped"] * 3
    o = msgs[2][1].pose.orientation
    assert [o.x, o.y, o.z, o.w] == quat[2] and msgs[2][1].pose.position.x == 0.2
    assert msgs[1][1].header.stamp.nanosec == 20 and msgs[1][1].header.frame_id == "world"
