"""Two arms in one run: composed robots, arm–arm distances, the log, and bad input."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
import trimesh
import yourdfpy
from conftest import baornn, one_line_error
from test_collision import brute_distance

from baornn_cli.geometry.engines import make_engine
from baornn_cli.geometry.self_pairs import pair_bounds
from baornn_cli.inputs.config import load_run_config
from baornn_cli.inputs.resources import default_urdf
from baornn_cli.runlog.reader import read_run
from baornn_cli.sim.loop import prepare
from baornn_cli.sim.runner import record_run

ROOT = Path(__file__).resolve().parents[1]
WORLD = ROOT / "experiments" / "beyond" / "two-iiwa.yaml"
FACING = {"position": [0, 1.1, 0], "rpy": [0, 0, np.pi]}
ROBOTS = [{"name": "left"}, {"name": "right", "base": FACING}]


def run_two(tmp_path: Path, name: str, **values: object) -> Path:
    """Record the two-iiwa world with run-file overrides; return the log."""
    out = tmp_path / f"{name}.mcap"
    record_run(prepare(load_run_config(WORLD, values)), out, command_line=["baornn"])
    return out


def reference_link_hulls() -> dict[str, np.ndarray]:
    """Each iiwa link's collision-mesh vertices in its frame, loaded by trimesh (not ours)."""
    urdf = default_urdf()
    robot = yourdfpy.URDF.load(str(urdf), load_meshes=False, build_scene_graph=False)
    out = {}
    for link in robot.robot.links:
        for c in link.collisions:
            mesh = trimesh.load(urdf.parent / c.geometry.mesh.filename, force="mesh")
            out[link.name] = np.asarray(mesh.vertices, float)
    return out


def reference_arm_distances(q: np.ndarray, pairs: list[tuple[str, str]]) -> np.ndarray:
    """Each pair's hull distance at ``q`` by yourdfpy's FK and a brute-force hull distance."""
    hulls = reference_link_hulls()
    bases = {"left": np.eye(4), "right": np.eye(4)}
    bases["right"][:3, :3] = [[-1, 0, 0], [0, -1, 0], [0, 0, 1]]
    bases["right"][:3, 3] = [0, 1.1, 0]
    world = {}
    for k, name in enumerate(("left", "right")):
        urdf = yourdfpy.URDF.load(str(default_urdf()), load_meshes=False)
        urdf.update_cfg(q[7 * k : 7 * k + 7])
        for link, pts in hulls.items():
            T = bases[name] @ urdf.get_transform(link, urdf.base_link)
            world[f"{name}/{link}"] = pts @ T[:3, :3].T + T[:3, 3]
    return np.array([brute_distance(world[a], world[b]) for a, b in pairs])


def test_logged_arm_distances_equal_reference_hull_distances(tmp_path: Path) -> None:
    """Two iiwas on bases facing each other for 3 s: the logged arm–arm distance of each step
    is the minimum over every link of one arm against every link of the other, computed here
    from the logged q by yourdfpy's FK and a brute-force hull distance, to 1e-9 m; it stays
    above d_min."""
    log = read_run(run_two(tmp_path, "two", duration=3.0))
    s = log.steps
    pairs = [tuple(p) for p in log.meta["arm_pairs"]]
    assert len(pairs) == 8 * 8 - 1  # every link pair but base-base (neither moves)
    arm = s["arm_distance"].to_numpy()
    q = np.stack(s["q"].to_numpy())
    for k in np.unique(np.r_[np.linspace(0, len(arm) - 1, 6).astype(int), arm.argmin()]):
        ref = reference_arm_distances(q[k], pairs)
        assert arm[k] == pytest.approx(ref.min(), abs=1e-9), k
    assert arm.min() > 0.02


def test_lambda0_arms_collide_and_baornn_keeps_them_apart(tmp_path: Path) -> None:
    """Each arm tracking its circle through the other up to their meeting (t = 25 s): with
    Lambda = 0 and no d_min constraint the arms interpenetrate (a negative arm–arm distance);
    BAORNN keeps them, and every link from the rock, beyond d_min."""
    free = read_run(run_two(tmp_path, "free", duration=26.0, **{"lambda": 0.0},
                            dmin_constraint=False)).steps  # fmt: skip
    assert free["arm_distance"].min() < 0.0
    kept = read_run(run_two(tmp_path, "kept", duration=26.0)).steps
    assert kept["arm_distance"].min() > 0.02
    assert kept["min_distance"].min() > 0.02


def approx(expected: object) -> object:
    """Equal to GJK's tolerance (1e-10 m); a penetration depth (EPA's, below 0) to 1e-6 m."""
    return pytest.approx(expected, abs=1e-10 if np.min(expected) > 0 else 1e-6)


def walk(
    robot: object, rng: np.random.Generator, n: int, q0: np.ndarray | None = None
) -> list[np.ndarray]:
    """A random walk inside the limits from ``q0`` (home): steps of a control run's size and
    larger, a jump every 50."""
    q = (robot.home if q0 is None else q0).copy()  # type: ignore[attr-defined]
    out = []
    for step in range(n):
        size = 0.6 if step % 50 == 49 else rng.choice([0.002, 0.01, 0.03])
        q = np.clip(q + rng.normal(0, size, q.size), robot.lower, robot.upper)  # type: ignore[attr-defined]
        out.append(q)
    return out


BETWEEN = """obstacles:
  - {name: ball, sphere: {radius: 0.08}, position: [0.3, 0.55, 0.75]}
  - {name: block, box: {size: [0.2, 0.1, 0.1]}, position: [0.35, 0.55, 0.2]}
"""
MOVING = """obstacles:
  - name: ball
    sphere: {radius: 0.08}
    motion: {type: waypoints, times: [0, 4], points: [[-0.4, 0.55, 0.6], [0.4, 0.55, 0.6]]}
"""


DUAL = ROOT / "experiments" / "beyond" / "dual-arm.yaml"
LEAN = [np.pi / 2, 0.3, 0.0, -0.6, 0.0, 0.6, 0.0]  # an iiwa leaning toward the other


@pytest.mark.parametrize("world", ["two iiwas", "two iiwas, moving ball", "dual-arm URDF"])
def test_culled_minimum_is_the_exhaustive_minimum(tmp_path: Path, world: str) -> None:
    """Along a random walk with jumps, with obstacles between the arms: coal's evaluation
    (near set and bound) gives the minimum over every link–obstacle and arm–arm pair, and its
    arm_distance the minimum over every arm pair, both computed in full by a second engine;
    for two robots and for the arms of one URDF (pairs touching at home left out). The walk
    makes the closest pair change hands (between both kinds, for the two iiwas) and the near
    sets be re-selected, and most queries are settled by the bound alone."""
    moving = "moving" in world
    (tmp_path / "scene.yaml").write_text(MOVING if moving else BETWEEN)
    values: dict[str, object] = {"duration": 0, "scene": str(tmp_path / "scene.yaml")}
    if world == "dual-arm URDF":
        exp = prepare(load_run_config(DUAL, values))
        start = exp.q0
    else:
        exp = prepare(load_run_config(None, {"traj": "circle", "robots": ROBOTS, **values}))
        start = np.array(LEAN + LEAN)
    robot, eng = exp.robot, exp.engine
    full = make_engine("coal", robot, exp.scene)  # every pair, each query: the reference
    rng = np.random.default_rng(3)
    closest, evaluations = set(), 0
    for k, q in enumerate(walk(robot, rng, 400, start)):
        if moving:
            eng.set_time(0.01 * k)
            full.set_time(0.01 * k)
        for trial in (q + 1e-3, q - 1e-3, q):  # the antennae, then the step (as the loop)
            trial = np.clip(trial, robot.lower, robot.upper)
            _, d, link, _ = eng.evaluate(trial)
            evaluations += 1
            links, arms = full.link_distances(trial), full.arm_distances(trial)
            assert d == approx(min(links.min(), arms.min()))
        assert eng.link_distances(q) == approx(links)
        assert eng.arm_distance(q) == approx(arms.min())
        closest.add(("arm", int(arms.argmin())) if arms.min() < links.min() else ("link", link))
    assert len(closest) > 3  # the minimum moved between pairs
    if world != "dual-arm URDF":
        assert {kind for kind, _ in closest} == {"arm", "link"}
    assert 20 < eng.selections < evaluations / 2  # re-selected, and mostly settled by bounds


def test_fcl_arm_minimum_is_the_exhaustive_minimum() -> None:
    """The certified fcl engine's arm–arm minimum is the minimum of its every-pair distances."""
    exp = prepare(load_run_config(None, {"traj": "circle", "robots": ROBOTS, "duration": 0,
                                         "engine": "fcl"}))  # fmt: skip
    eng = exp.engine
    for q in walk(exp.robot, np.random.default_rng(3), 30):
        assert eng.arm_distance(q) == approx(eng.arm_distances(q).min())


def test_pair_bounds_hold_for_arm_pairs() -> None:
    """The rate rows the culling trusts: between random configurations every arm pair's
    distance changes by at most ``R_p · |q - q'|`` (computed in full, every pair)."""
    exp = prepare(load_run_config(None, {"traj": "circle", "robots": ROBOTS, "duration": 0}))
    robot, eng = exp.robot, exp.engine
    R = pair_bounds(robot, eng.arm_pairs)
    rng = np.random.default_rng(5)
    worst = 0.0
    for q in walk(robot, rng, 60):
        q2 = np.clip(q + rng.normal(0, 0.05, q.size), robot.lower, robot.upper)
        change = np.abs(eng.arm_distances(q2) - eng.arm_distances(q))
        bound = R @ np.abs(q2 - q)
        assert np.all(change <= bound + 1e-9)
        worst = max(worst, float((change / np.maximum(bound, 1e-12)).max()))
    assert worst > 0.05  # the bound is not vacuous


def test_composed_robot_names_and_tf_frames(tmp_path: Path) -> None:
    """Joints, links and /tf frames carry each robot's name; the run metadata lists the
    robots with their bases and slices."""
    log = read_run(run_two(tmp_path, "names", duration=0.05))
    meta = log.meta
    assert meta["joint_names"][:2] == ["left/joint_1", "left/joint_2"]
    assert meta["joint_names"][7] == "right/joint_1"
    assert "right/link_7" in meta["link_names"] and "left/flange" in meta["frame_names"]
    assert [r["name"] for r in meta["robots"]] == ["left", "right"]
    assert meta["robots"][1]["joints"] == [7, 14]
    base = [[-1, 0, 0, 0], [0, -1, 0, 1.1], [0, 0, 1, 0], [0, 0, 0, 1]]
    assert np.allclose(meta["robots"][1]["base"], base, atol=1e-12)
    assert len(log.steps["task_error"][0]) == 2


def _yaml(tmp_path: Path, text: str) -> Path:
    path = tmp_path / "run.yaml"
    path.write_text(text)
    return path


RIGHT = "  - name: right\n    base: {position: [0, 1.1, 0], rpy: [0, 0, 3.141592653589793]}\n"


@pytest.mark.parametrize(
    ("body", "expected"),
    [
        ("robots:\n  - name: left\n  - name: left\n", "robots[1].name: duplicate robot name"),
        (
            "robots:\n  - name: left\n"
            + RIGHT
            + "tasks:\n  - {ee_link: right/link_77, traj: circle}\n",
            "tasks[0].ee_link: 'right/link_77' is not a link of the robots (did you mean",
        ),
        (
            "robots:\n  - name: left\n"
            + RIGHT
            + "tasks:\n  - {ee_link: left/link_7, traj: circle}\n"
            "  - {ee_link: left/link_7, traj: rectangle}\n",
            "tasks[1].ee_link: 'left/link_7' already has a task",
        ),
        (
            "robots:\n  - name: left\n  - name: right\n    base: {position: [0.05, 0, 0]}\n",
            "the arms collide at the start: links",
        ),
        (
            "robots:\n  - name: left\n" + RIGHT + "tasks:\n  - {ee_link: left/link_7}\n",
            "tasks[0].traj: missing (required: a trajectory name or file)",
        ),
    ],
    ids=["duplicate-name", "missing-link", "same-link", "overlapping-bases", "no-traj"],
)
def test_bad_two_arm_input_is_one_line_exit_2(tmp_path: Path, body: str, expected: str) -> None:
    """Each bad two-arm input fails before anything is written, with one line naming the
    file and field."""
    run = _yaml(tmp_path, "traj: circle\nduration: 0.1\n" + body)
    line = one_line_error(baornn("run", "--config", str(run), "-o", str(tmp_path / "x.mcap")))
    assert expected in line, line
    assert str(run) in line or "robots" in line
    assert not (tmp_path / "x.mcap").exists()


def test_every_command_works_on_a_two_arm_log(tmp_path: Path) -> None:
    """report (with --group-by), plot and repair read a two-arm log; a sweep runs over a
    two-arm base config."""
    log = run_two(tmp_path, "cmds", duration=0.3)
    rep = baornn("report", str(log), "--format", "json")
    assert rep.returncode == 0, rep.stderr
    row = json.loads(rep.stdout)["runs"][0]
    assert row["arm_distance_min_m"] > 0.02
    assert "task2_error_mean_m" in row
    assert baornn("plot", str(log), "-o", str(tmp_path / "p.png")).returncode == 0
    fixed = baornn("repair", str(log), "-o", str(tmp_path / "r.mcap"))
    assert fixed.returncode == 0, fixed.stderr
    sweep = tmp_path / "sweep.yaml"
    base = {"traj": "circle", "duration": 0.05, "robots": ROBOTS}
    spec = {"name": "two", "out": "sw", "base": base, "grid": {"lambda": [0.005, 0.01]}}
    sweep.write_text(json.dumps(spec))
    done = baornn("sweep", str(sweep), "--workers", "0")
    assert done.returncode == 0, done.stderr
    assert len(list((tmp_path / "sw").glob("*.mcap"))) == 2
    grouped = baornn("report", str(log), str(tmp_path / "r.mcap"), "--group-by", "lambda")
    assert grouped.returncode == 0, grouped.stderr


def test_two_arm_step_fields_decode_as_the_official_parser_reads_them(tmp_path: Path) -> None:
    """The hand-packed fields 20-23 of a two-arm log: the vectorised decoder's columns equal
    the official protobuf parser's fields, message by message (and they are absent from a
    one-robot log, see tests/test_log_golden.py)."""
    from mcap.reader import make_reader

    from baornn_cli.runlog.proto import STEP_TOPIC, step_message_class

    log = run_two(tmp_path, "fields", duration=0.05)
    steps = read_run(log).steps
    cls = step_message_class()
    with open(log, "rb") as f:
        msgs = [
            cls.FromString(m.data)
            for _, ch, m in make_reader(f).iter_messages(topics=[STEP_TOPIC])
            if ch.topic == STEP_TOPIC
        ]
    assert len(msgs) == steps.height
    for k, m in enumerate(msgs):
        assert m.HasField("arm_distance") and steps["arm_distance"][k] == m.arm_distance
        assert steps["task_x_ref"][k].to_list() == list(m.task_x_ref)
        assert steps["task_x_ee"][k].to_list() == list(m.task_x_ee)
        assert steps["task_error"][k].to_list() == list(m.task_error)
        assert list(m.x_ref) == list(m.task_x_ref)[:3]
        assert m.error == pytest.approx(sum(m.task_error), abs=1e-15)


def test_robots_entries_pass_srdf_group_state_to_their_loader(tmp_path: Path) -> None:
    """A robots: entry's srdf, group, state and find_srdf reach its robot's loader: the
    panda's SRDF (found beside its URDF) gives its start state and its disabled pairs, which
    the composed robot keeps under the entry's prefix; find_srdf: false loads it without."""
    from baornn_cli.inputs.robots import as_robots
    from baornn_cli.robot.compose import compose_robots, load_parts

    panda = ROOT / "tests" / "data" / "robots" / "panda"
    entries = as_robots(
        [
            {"name": "a", "urdf": str(panda / "urdf" / "panda.urdf"), "group": "arm",
             "state": "default", "srdf": str(panda / "srdf" / "panda.srdf")},
            {"name": "b", "urdf": str(panda / "urdf" / "panda.urdf"), "find_srdf": False,
             "base": {"position": [0, 1.2, 0]}},
        ],
        "robots",
        None,
    )  # fmt: skip
    (ea, a), (eb, b) = load_parts(entries)
    assert a.srdf is not None and a.srdf["group"] == "arm" and a.srdf["state"] == "default"
    assert b.srdf is None and not b.disabled_pairs
    robot = compose_robots([(ea, a), (eb, b)])
    assert robot.disabled_pairs == {(f"a/{x}", f"a/{y}") for x, y in a.disabled_pairs}
    assert len(robot.disabled_pairs) > 0
    with pytest.raises(Exception, match="find_srdf"):
        as_robots([{"name": "a", "find_srdf": "no"}], "robots", None)


def test_srdf_disabled_pairs_leave_the_arm_pairs_of_one_urdf(tmp_path: Path) -> None:
    """Two hands of one URDF: an arm-arm pair its SRDF disables is not an arm pair, the
    others stay; without the SRDF (find_srdf: false) the pair is one."""
    from baornn_cli.geometry.arm_pairs import arm_pairs
    from baornn_cli.sim.assembly import assemble

    srdf = tmp_path / "dual.srdf"
    srdf.write_text('<robot name="dual_iiwa"><disable_collisions link1="right_link_7" '
                 'link2="left_link_7" reason="Never"/></robot>')  # fmt: skip
    world = ROOT / "experiments" / "beyond" / "dual-arm.yaml"

    def pairs(**values: object) -> set[tuple[str, str]]:
        robot = assemble(load_run_config(world, values)).robot
        names = [g.name for g in robot.collision_links]
        return {(names[a], names[b]) for a, b in arm_pairs(robot)}

    without = pairs(find_srdf=False)
    with_srdf = pairs(srdf=str(srdf))
    assert ("left_link_7", "right_link_7") in without
    assert without - with_srdf == {("left_link_7", "right_link_7")}


def test_task_panels_use_the_error_panels_log_axis_with_its_floor(tmp_path: Path) -> None:
    """Each task's error panel is on panel (d)'s log axis, its norm the logged task error
    floored at 0.01 mm (no symlog sliver that hides the settled errors)."""
    from baornn_cli.analysis.plots import figure_runs
    from baornn_cli.analysis.plots.logaxis import ERROR_FLOOR_MM
    from baornn_cli.runlog.reader import read_run

    log = read_run(run_two(tmp_path, "panels", duration=0.3))
    fig = figure_runs([log], ["two"], size=(7.16, 4.0))
    panels = [ax for ax in fig.axes if ax.get_title().startswith("task ")]
    assert len(panels) == 2
    want = np.array(log.steps["task_error"].to_list()) * 1e3
    for j, ax in enumerate(panels):
        assert ax.get_yscale() == "log"
        (norm,) = [line for line in ax.get_lines() if line.get_label() == r"$\|e\|$"]
        np.testing.assert_allclose(norm.get_ydata(), np.maximum(want[:, j], ERROR_FLOOR_MM))


@pytest.mark.parametrize("engine", ["coal", "fcl"])
def test_self_collision_stays_within_each_arm(engine: str) -> None:
    """With --self-collision on two robots, the self pairs are each arm's own and the arm
    pairs the two arms' (no pair is both), so a link pair across the arms is held to d_min,
    not dself_min; a self pair's distance equals the one a robot alone has."""
    values = {"traj": "circle", "robots": ROBOTS, "duration": 0, "engine": engine,
              "self_collision": True}  # fmt: skip
    exp = prepare(load_run_config(None, values))
    eng, arm = exp.engine, exp.robot.arm_of
    assert eng.self_pairs and eng.arm_pairs
    assert not set(eng.self_pairs) & set(eng.arm_pairs)
    assert all(arm[a] == arm[b] for a, b in eng.self_pairs)
    alone = prepare(load_run_config(None, {"traj": "circle", "duration": 0, "engine": engine,
                                           "self_collision": True})).engine  # fmt: skip
    q = exp.q0
    assert 2 * len(alone.self_pairs) == len(eng.self_pairs)
    assert eng.evaluate(q)[3] == pytest.approx(alone.evaluate(q[:7])[3], abs=1e-10)


def test_run_summary_names_every_task_and_the_arm_arm_minimum(tmp_path: Path) -> None:
    """`baornn run` on two robots: the summary lists each task's end effector and the run's
    arm–arm minimum, the one the log's arm_distance has; a run of one robot shows neither."""
    out = tmp_path / "two.mcap"
    proc = baornn("run", "--config", str(WORLD), "--duration", "0.5", "--out", str(out),
                  env={"COLUMNS": "200"})  # fmt: skip
    assert proc.returncode == 0, proc.stderr
    assert "left/flange, right/flange (one per task)" in proc.stdout
    arm = read_run(out).steps["arm_distance"].to_numpy()
    assert f"arm–arm minimum                 │ {arm.min() * 1e3:.3f} mm" in proc.stdout
    one = baornn("run", "--traj", "circle", "--duration", "0.1",
                 "--out", str(tmp_path / "one.mcap"), env={"COLUMNS": "200"})  # fmt: skip
    assert "arm–arm" not in one.stdout and "one per task" not in one.stdout
