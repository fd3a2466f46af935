"""Runs in worlds beyond the paper: a moving obstacle, two obstacles, self-collision.

Every logged distance is checked against independent numbers: the obstacle's analytic pose
at ``t_k`` and our numpy FK with the pure-python GJK of :mod:`baornn_cli.geometry.convex`
(neither coal nor pinocchio), read back with the standard ``mcap`` reader and the
``mcap_protobuf`` decoder (not our reader).
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest
from conftest import StubState, write_file
from mcap.reader import make_reader
from mcap_protobuf.decoder import DecoderFactory

from baornn_cli.analysis.metrics import obstacle_table
from baornn_cli.analysis.plots import figure_runs, plot_runs
from baornn_cli.analysis.plots.obstacles import read_obstacles
from baornn_cli.analysis.report import render_report
from baornn_cli.control.baornn import Baornn, BaornnGains
from baornn_cli.geometry.convex import gjk_distance
from baornn_cli.inputs.config import load_run_config
from baornn_cli.runlog.reader import read_run
from baornn_cli.sim.inspection import inspect_model
from baornn_cli.sim.loop import prepare
from baornn_cli.sim.runner import record_run

DATA = Path(__file__).parent / "data"
Q0 = [0.0, 0.6, 0.0, -1.2, 0.0, 0.9, 0.0]  # a bent arm; its end effector is held there
EE0 = [0.68137, 0.0, 0.50220]
RADIUS = 0.05
# The ball walks (t in [0.5, 6.5] s) from 8 cm beside link 5 to where it would touch the
# resting arm (it ends 7 mm from it), at 13 µm per control step.
TIMES, START, END = (0.5, 6.5), (0.42, 0.20, 0.68), (0.42, 0.12, 0.68)
DMIN = 0.08

BALL_SCENE = f"""obstacles:
  - name: ball
    sphere: {{radius: {RADIUS}}}
    motion:
      type: waypoints
      times: [{TIMES[0]}, {TIMES[1]}]
      points: [{list(START)}, {list(END)}]
"""
HOLD = f"type: waypoints\ntimes: [0.0, 10.0]\npoints: [{EE0}, {EE0}]\n"


def ball_center(t: float) -> np.ndarray:
    """The ball's analytic position at time t: linear between the waypoints, held outside."""
    s = min(max((t - TIMES[0]) / (TIMES[1] - TIMES[0]), 0.0), 1.0)
    return (1 - s) * np.array(START) + s * np.array(END)


def run(tmp: Path, name: str, **values: object) -> Path:
    exp = prepare(load_run_config(None, {"traj": "circle", **values}))
    out = tmp / f"{name}.mcap"
    record_run(exp, out, command_line=["test"])
    return out


def steps_of(path: Path) -> list:
    """Every /baornn/step message, decoded by mcap_protobuf from the file's own schema."""
    with open(path, "rb") as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        return [m for *_, m in reader.iter_decoded_messages(topics=["/baornn/step"])]


def meta_of(path: Path) -> dict:
    """Metadata ``baornn.run``, JSON values decoded by the file's own ``json_keys`` list."""
    with open(path, "rb") as f:
        for rec in make_reader(f).iter_metadata():
            if rec.name == "baornn.run":
                keys = set(json.loads(rec.metadata["json_keys"]))
                return {k: json.loads(v) if k in keys else v for k, v in rec.metadata.items()}
    raise AssertionError("no baornn.run metadata")


def link_hulls_world(robot, q: np.ndarray) -> list[np.ndarray]:
    """World vertices of each collision link's hull by our numpy FK (not pinocchio)."""
    P = robot.chain.fk(np.asarray(q, float))
    out = []
    for link, f in zip(robot.collision_links, robot.collision_frames, strict=True):
        T = P[f]
        out.append(link.hull @ T[:3, :3].T + T[:3, 3])
    return out


@pytest.fixture(scope="module")
def ball_run(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, object]:
    tmp = tmp_path_factory.mktemp("ball")
    scene = write_file(tmp, "ball.yaml", BALL_SCENE)
    traj = write_file(tmp, "hold.yaml", HOLD)
    values = {"traj": str(traj), "scene": str(scene), "duration": 7.0, "q0": Q0, "dmin": DMIN}
    exp = prepare(load_run_config(None, values))
    out = tmp / "ball.mcap"
    record_run(exp, out, command_line=["test"])
    return out, exp


# --- The controller: an infeasible resting state gives way ----------------------------------


class _WalledObjective:
    """g = ||q[:3] - x_ref|| + 0.01; q[0] > 0.5 is infeasible (an obstacle arrived there)."""

    moving = True
    lower, upper = -np.ones(4), np.ones(4)

    def state(self, q: np.ndarray) -> StubState:
        return StubState(q.copy(), q[:3].copy(), 0.01, bool(q[0] <= 0.5))

    @staticmethod
    def tracking(state: StubState, x_ref) -> float:
        return float(np.linalg.norm(np.asarray(x_ref) - state.x_ee))

    def value(self, state: StubState, x_ref) -> float:
        return self.tracking(state, x_ref) + state.penalty


def test_an_infeasible_resting_state_takes_a_worse_feasible_candidate() -> None:
    """At the optimum but infeasible, every move is worse: BAORNN still leaves (with the
    first feasible candidate), then never accepts a worse one again."""
    obj = _WalledObjective()
    q = np.array([0.5005, 0.0, 0.0, 0.0])
    x_ref = q[:3].copy()  # tracking is 0 here: every candidate raises g
    ctrl = Baornn(obj, BaornnGains(c1=0.05, c2=2.0), np.random.default_rng(0))  # type: ignore[arg-type]
    g_before = obj.value(obj.state(q), x_ref)
    moves = []
    for _ in range(50):
        out = ctrl.step(q, x_ref, np.zeros(3))
        if out.accepted:
            # "worse" from the test's own objective at the new q, not the controller's value
            worse = obj.value(obj.state(out.q), x_ref) > obj.value(obj.state(q), x_ref)
            moves.append((obj.state(q).feasible, worse))
        q = out.q
    assert obj.state(q).feasible and q[0] <= 0.5
    assert moves[0] == (False, True)  # left the infeasible state by a worse step
    assert all(not worse for feasible, worse in moves if feasible)
    assert obj.value(obj.state(q), x_ref) > g_before


def test_a_ball_walks_into_the_resting_arm_and_the_arm_gives_way(ball_run) -> None:
    """Where the ball ends, the resting arm would be 7 mm from it (< d_min = 80 mm); the run
    keeps min_distance at d_min to within the ball's travel over a few steps."""
    path, exp = ball_run
    exp.engine.set_time(TIMES[1])
    assert exp.engine.link_distances(np.array(Q0)).min() < 0.01
    d = np.array([s.min_distance for s in steps_of(path)])
    assert d.min() > DMIN - 5e-4
    assert d[0] > DMIN + 1e-3 and np.isclose(d.min(), DMIN, atol=5e-4)  # it did press


def test_moving_ball_distances_equal_the_analytic_pose(ball_run) -> None:
    """obstacle_distances[0] and min_distance at step k are the GJK distance from the link
    hulls (numpy FK of the logged q) to the ball's analytic centre at t_k, minus its radius;
    /tf carries frame obstacle/ball at that centre and the ball's entity is locked to it."""
    path, exp = ball_run
    steps = steps_of(path)
    assert meta_of(path)["obstacle_names"] == ["ball"]
    assert meta_of(path)["moving_obstacles"] == ["ball"]
    for k in [*range(0, len(steps), 350), len(steps) - 1]:
        s = steps[k]
        c = ball_center(s.t)[None, :]
        want = min(gjk_distance(h, c)[0] for h in link_hulls_world(exp.robot, s.q)) - RADIUS
        assert len(s.obstacle_distances) == 1
        assert s.obstacle_distances[0] == pytest.approx(want, abs=1e-7), k
        assert s.min_distance == pytest.approx(want, abs=1e-7)
        assert s.self_distance == math.inf  # self-collision off
    with open(path, "rb") as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        tf = list(reader.iter_decoded_messages(topics=["/tf"]))
        f.seek(0)
        scene = list(make_reader(f, decoder_factories=[DecoderFactory()]).iter_decoded_messages(
            topics=["/baornn/scene"]))  # fmt: skip
    assert len(tf) == 351  # 50 Hz over 7 s, with the links
    for _, _, msg, m in tf[::25]:
        frames = {x.child_frame_id: x for x in m.transforms}
        p = frames["obstacle/ball"].translation
        t = (msg.log_time - tf[0][2].log_time) * 1e-9
        assert np.allclose([p.x, p.y, p.z], ball_center(t), atol=1e-12)
        assert "link_7" in frames
    ent = {e.id: e for e in scene[0][3].entities}["obstacle/ball"]
    assert ent.frame_id == "obstacle/ball" and ent.frame_locked
    local = np.array([(p.x, p.y, p.z) for p in ent.triangles[0].points])
    assert np.abs(np.linalg.norm(local, axis=1).max() - RADIUS) < 0.01  # centred in its frame


def test_same_seed_same_q_in_a_moving_world(ball_run, tmp_path: Path) -> None:
    path, exp = ball_run
    again = tmp_path / "again.mcap"
    record_run(exp, again, command_line=["test"])
    a, b = read_run(path).steps["q"].to_list(), read_run(again).steps["q"].to_list()
    assert a == b


def test_plot_draws_the_ball_at_start_and_end(ball_run, tmp_path: Path) -> None:
    """The plot finds the ball by its metadata name and places it at its first and last
    /tf pose (the analytic start and end)."""
    path, _ = ball_run
    shapes = read_obstacles(path, read_run(path).meta)
    assert shapes is not None and [s.name for s in shapes] == ["ball"]
    ball = shapes[0]
    assert ball.end is not None
    assert np.allclose(ball.start.reshape(-1, 3).mean(axis=0), START, atol=2e-3)
    assert np.allclose(ball.end.reshape(-1, 3).mean(axis=0), END, atol=2e-3)
    out = plot_runs([path], tmp_path / "ball.png")
    assert out.stat().st_size > 10_000


def test_inspect_places_a_moving_obstacle_at_time_t(ball_run) -> None:
    """inspect --t: the ball's pose is its analytic pose at t; obstacle_distances is its
    distance to the arm (GJK on our FK); the hull is keyed by the obstacle's name."""
    _, exp = ball_run
    cfg = exp.config
    info = inspect_model(None, cfg.scene, q=Q0, geometry=True, t=3.0)
    pose = np.array(info["obstacles"][0]["pose"])
    assert np.allclose(pose[:3, 3], ball_center(3.0), atol=1e-12)
    c = ball_center(3.0)[None, :]
    want = min(gjk_distance(h, c)[0] for h in link_hulls_world(exp.robot, Q0)) - RADIUS
    assert info["obstacle_distances"]["ball"] == pytest.approx(want, abs=1e-7)
    assert info["min_distance"] == pytest.approx(want, abs=1e-7)
    assert list(info["obstacle_hulls"]) == ["ball"]
    assert info["self_pairs"] == [] and info["self_distances"] == {}


# --- Two obstacles: the report's per-obstacle table -----------------------------------------


@pytest.fixture(scope="module")
def two_run(tmp_path_factory: pytest.TempPathFactory) -> Path:
    tmp = tmp_path_factory.mktemp("two")
    return run(tmp, "two", scene=str(DATA / "two_obstacles.yaml"), duration=2.0)


def test_report_obstacle_table_matches_a_brute_force_pass(two_run: Path) -> None:
    """Per obstacle: the smallest logged distance, its first time and the link whose logged
    distance equals it, by a plain loop over the independently decoded steps."""
    steps, meta = steps_of(two_run), meta_of(two_run)
    names, links = meta["obstacle_names"], meta["link_names"]
    assert names == ["block", "ball"]
    doc = json.loads(render_report([two_run], "json"))
    got = doc["runs"][0]["obstacle_min_distance"]
    assert [g["obstacle"] for g in got] == names
    for o, g in enumerate(got):
        best, when, link = math.inf, None, None
        for s in steps:
            if s.obstacle_distances[o] < best:
                best, when = s.obstacle_distances[o], s.t
                hits = [j for j, d in enumerate(s.link_distances) if d == best]
                link = links[hits[0]] if hits else None
        assert g == {"obstacle": names[o], "min_distance_m": best, "t_s": when, "link": link}
    # every step's min_distance is the smaller obstacle's, and each link's min over both
    for s in steps[::97]:
        assert s.min_distance == min(s.obstacle_distances) == min(s.link_distances)
    assert doc["runs"][0]["self_min_distance_m"] is None  # self-collision off
    text = render_report([two_run], "table")
    assert "Per-obstacle minimum distance" in text and "min distance block" in text


def test_plot_shows_each_obstacle_distance(two_run: Path) -> None:
    log = read_run(two_run)
    shapes = read_obstacles(two_run, log.meta)
    assert shapes is not None and [s.name for s in shapes] == ["block", "ball"]
    assert all(s.end is None for s in shapes)  # static: drawn once
    fig = figure_runs([log], ["two"], obstacles=shapes)
    panel_e = fig.axes[5]
    labels = [line.get_label() for line in panel_e.get_lines()]
    assert "to block" in labels and "to ball" in labels
    assert obstacle_table([log], ["two"]).height == 2


# --- Self-collision --------------------------------------------------------------------------


def test_logged_self_distance_is_the_pairwise_hull_minimum(tmp_path: Path) -> None:
    """With --self-collision the logged self_distance is the minimum over the metadata's
    self pairs of the GJK distance between the two link hulls (numpy FK of the logged q);
    the report's self_min_distance_m is its minimum over the run."""
    path = run(tmp_path, "self", duration=0.6, self_collision=True)
    steps, meta = steps_of(path), meta_of(path)
    exp = prepare(load_run_config(None, {"traj": "circle"}))
    index = {link.name: i for i, link in enumerate(exp.robot.collision_links)}
    pairs = [(index[a], index[b]) for a, b in meta["self_pairs"]]
    assert meta["self_collision"] is True and len(pairs) >= 15
    for s in steps[::150]:
        hulls = link_hulls_world(exp.robot, s.q)
        want = min(gjk_distance(hulls[a], hulls[b])[0] for a, b in pairs)
        assert s.self_distance == pytest.approx(want, abs=1e-7)
    doc = json.loads(render_report([path], "json"))
    assert doc["runs"][0]["self_min_distance_m"] == min(s.self_distance for s in steps)
    info = inspect_model(None, None, self_collision=True)
    assert info["self_pairs"] == meta["self_pairs"]
    assert set(info["self_distances"]) == {f"{a}|{b}" for a, b in meta["self_pairs"]}


def test_a_log_from_before_the_new_fields_decodes() -> None:
    """Steps without obstacle_distances / self_distance (older logs) decode with an empty
    list and NaN, through the reader's table too; the metrics then report nothing."""
    from baornn_cli.runlog.proto import step_message_class
    from baornn_cli.runlog.reader import steps_frame
    from baornn_cli.runlog.step_decode import decode_steps

    cls = step_message_class()
    old = [
        cls(step=k, t=k * 1e-3, q=[0.1] * 7, x_ref=[0.0] * 3, x_ee=[0.0] * 3,
            link_distances=[0.2] * 8, min_distance=0.2).SerializeToString()
        for k in range(3)
    ]  # fmt: skip
    cols = decode_steps(old, 7, 8, 0)
    assert cols["obstacle_distances"].shape == (3, 0)
    assert np.isnan(cols["self_distance"]).all()
    frame = steps_frame(old)
    assert frame["obstacle_distances"].to_list() == [[], [], []]


def test_a_start_closer_than_dself_min_is_refused() -> None:
    """With --self-collision a start pose whose self pair is within dself_min fails before
    the run, naming the option, the two links and the clearance."""
    from baornn_cli.errors import InfeasibleError

    with pytest.raises(InfeasibleError, match=r"dself.min.*0\.05 m.*links 'link_5' and 'link_7'"):
        prepare(load_run_config(None, {"traj": "circle", "self_collision": True,
                                       "dself_min": 0.05, "q0": [0.0] * 7}))  # fmt: skip
