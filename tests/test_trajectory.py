"""Trajectories: exact sampling, file formats, validation, reach checks.

Tests of inputs/trajectory.py, trajectory_files.py and reach.py.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from conftest import write_file

from baornn_cli.errors import InputError, TrajectoryError
from baornn_cli.inputs.reach import check_reach
from baornn_cli.inputs.resources import builtin_trajectories
from baornn_cli.inputs.trajectory import circle, load_trajectory, rectangle, waypoints

SHOULDER = np.array([0.0, 0.0, 0.36])
REACH = 0.946
PAPER_CORNERS = np.array([[0.2, 0.6, 0.8], [-0.1, 0.6, 0.8], [-0.1, 0.6, 0.2], [0.2, 0.6, 0.2]])


def error_of(path: Path) -> str:
    with pytest.raises(TrajectoryError) as info:
        load_trajectory(path)
    msg = str(info.value)
    assert "\n" not in msg
    assert isinstance(info.value, InputError) and info.value.exit_code == 2
    return msg


# --- shipped files --------------------------------------------------------------------------


def test_builtin_circle_is_the_papers_circle_sampled_exactly() -> None:
    """The shipped circle has centre [0,0.6,0.5], r=0.2, T=50 s in the x-z plane, eq. 26 exactly."""
    tr = load_trajectory("circle")
    assert (tr.kind, tr.duration, tr.name) == ("circle", 50.0, "circle")
    t = np.random.default_rng(0).uniform(0, 50, 1000)
    x = tr.sample(t)
    c = np.array([0.0, 0.6, 0.5])
    np.testing.assert_allclose(np.linalg.norm(x - c, axis=1), 0.2, rtol=0, atol=1e-12)
    np.testing.assert_array_equal(x[:, 1], 0.6)
    phi = 2 * np.pi * t / 50
    expected = c + 0.2 * np.stack([np.cos(phi), np.zeros_like(phi), np.sin(phi)], axis=1)
    np.testing.assert_allclose(x, expected, rtol=0, atol=1e-12)
    np.testing.assert_allclose(tr.sample(0.0), tr.sample(50.0), atol=1e-12)  # one period
    np.testing.assert_allclose(tr.x_ref(12.5), [0.0, 0.6, 0.7], atol=1e-12)


def test_builtin_rectangle_visits_the_papers_corners_at_constant_speed() -> None:
    """The rectangle starts at corner 1, reaches each corner at its arc-length time, const speed."""
    tr = load_trajectory("rectangle")
    assert (tr.kind, tr.duration) == ("rectangle", 50.0)
    # Sides 0.3, 0.6, 0.3, 0.6 m: perimeter 1.8 m in 50 s.
    times = np.array([0.0, 0.3, 0.9, 1.2, 1.8]) / 1.8 * 50
    np.testing.assert_allclose(
        tr.sample(times), np.vstack([PAPER_CORNERS, PAPER_CORNERS[:1]]), atol=1e-12
    )
    t = np.linspace(0, 50, 5001)
    speed = np.linalg.norm(np.diff(tr.sample(t), axis=0), axis=1) / np.diff(t)
    # Chords across a corner are shorter; every other step has exactly the perimeter speed.
    assert np.median(speed) == pytest.approx(1.8 / 50, rel=1e-9)
    assert np.sum(~np.isclose(speed, 1.8 / 50, rtol=1e-9)) <= 3
    np.testing.assert_allclose(np.linalg.norm(tr.velocity(t), axis=1), 1.8 / 50, rtol=1e-12)


def test_every_shipped_trajectory_loads_and_is_reachable() -> None:
    """All files in trajectories/ load by name, stay in y∈[0.5,0.7], z∈[0.2,0.8] and in reach."""
    names = builtin_trajectories()
    assert {"circle", "rectangle", "figure8", "zigzag"} <= set(names)
    for name in names:
        tr = load_trajectory(name)
        x = tr.sample(np.linspace(0, tr.duration, 2001))
        assert np.all((x[:, 1] >= 0.5 - 1e-9) & (x[:, 1] <= 0.7 + 1e-9)), name
        assert np.all((x[:, 2] >= 0.2 - 1e-9) & (x[:, 2] <= 0.8 + 1e-9)), name
        check_reach(tr, SHOULDER, REACH, name)


def test_unknown_builtin_name_lists_the_names() -> None:
    """An unknown built-in name is a one-line TrajectoryError listing the shipped names."""
    with pytest.raises(TrajectoryError, match=r"nope: unknown built-in.*circle.*rectangle"):
        load_trajectory("nope")


# --- sampling semantics -----------------------------------------------------------------------


def test_circle_phase_axes_and_velocity() -> None:
    """Non-unit axes are normalised, phase shifts the start, velocity is the exact derivative."""
    tr = circle([0, 0.6, 0.5], [2, 0, 0], [0, 0, 3], 0.1, 10.0, phase=np.pi / 2)
    np.testing.assert_allclose(tr.sample(0.0), [0, 0.6, 0.6], atol=1e-12)
    t = np.linspace(0.1, 9.9, 50)
    h = 1e-6
    fd = (tr.sample(t + h) - tr.sample(t - h)) / (2 * h)
    np.testing.assert_allclose(tr.velocity(t), fd, atol=1e-8)
    np.testing.assert_allclose(np.linalg.norm(tr.velocity(t), axis=1), 0.1 * 2 * np.pi / 10)


def test_sample_clips_time_and_velocity_is_zero_outside() -> None:
    """Outside [0, T] the reference holds its end points and its velocity is zero."""
    tr = load_trajectory("circle")
    np.testing.assert_array_equal(tr.sample(np.array([-1.0, 60.0])), tr.sample(np.array([0, 50.0])))
    np.testing.assert_array_equal(tr.velocity(np.array([-1.0, 60.0])), 0.0)
    assert tr.sample(np.zeros((2, 5))).shape == (2, 5, 3)


def test_linear_waypoints_pass_through_points_and_interpolate_linearly() -> None:
    """Linear waypoints hit every point at its time and are straight in between."""
    times = np.array([1.0, 2.0, 4.0])
    pts = np.array([[0, 0.6, 0.5], [0.1, 0.6, 0.5], [0.1, 0.6, 0.7]])
    tr = waypoints(times, pts, duration=5.0)
    np.testing.assert_allclose(tr.sample(times), pts, atol=1e-15)
    np.testing.assert_allclose(tr.sample(3.0), [0.1, 0.6, 0.6])
    np.testing.assert_allclose(tr.sample(0.5), pts[0])  # holds before the first time
    np.testing.assert_allclose(tr.sample(4.5), pts[-1])  # and after the last
    np.testing.assert_allclose(tr.velocity(3.0), [0, 0, 0.1])
    np.testing.assert_allclose(tr.velocity(np.array([0.5, 4.5])), 0.0)


def test_single_waypoint_is_a_fixed_reference() -> None:
    """One waypoint plus a duration gives a constant reference (the Theorem 1 test case)."""
    tr = waypoints([0.0], [[0.1, 0.6, 0.5]], duration=2.0)
    x = tr.sample(np.linspace(0, 2, 7))
    np.testing.assert_array_equal(x, np.tile([0.1, 0.6, 0.5], (7, 1)))
    np.testing.assert_array_equal(tr.velocity(np.linspace(0, 2, 7)), 0.0)


@pytest.mark.parametrize("boundary", ["natural", "clamped"])
def test_cubic_waypoints_pass_through_points_with_spline_velocity(boundary: str) -> None:
    """Cubic waypoints hit every point; velocity is the spline derivative (0 at ends if clamped)."""
    times = np.array([0.0, 1.0, 2.5, 4.0])
    pts = np.array([[0, 0.6, 0.5], [0.1, 0.62, 0.55], [0.05, 0.6, 0.7], [0.0, 0.58, 0.6]])
    tr = waypoints(times, pts, interpolation="cubic", boundary=boundary)
    np.testing.assert_allclose(tr.sample(times), pts, atol=1e-14)
    t = np.linspace(0.1, 3.9, 40)
    h = 1e-6
    fd = (tr.sample(t + h) - tr.sample(t - h)) / (2 * h)
    np.testing.assert_allclose(tr.velocity(t), fd, atol=1e-7)
    if boundary == "clamped":
        np.testing.assert_allclose(tr.velocity(np.array([0.0, 4.0])), 0.0, atol=1e-14)


def test_figure8_is_a_smooth_closed_loop() -> None:
    """The shipped figure-eight (periodic cubic) ends where it starts with the same velocity."""
    tr = load_trajectory("figure8")
    np.testing.assert_allclose(tr.sample(0.0), tr.sample(tr.duration), atol=1e-12)
    np.testing.assert_allclose(tr.velocity(0.0), tr.velocity(tr.duration), atol=1e-12)


# --- file formats -----------------------------------------------------------------------------


def test_csv_and_yaml_with_file_and_inline_are_the_same_path(tmp_path: Path) -> None:
    """A bare CSV, a YAML pointing at it (relative path) and the inline YAML sample identically."""
    (tmp_path / "sub").mkdir()
    csv = write_file(
        tmp_path / "sub", "p.csv", "t,x,y,z\n0,0,0.6,0.5\n2,0.1,0.6,0.5\n5,0.1,0.6,0.7\n\n"
    )
    via_file = write_file(tmp_path, "f.yaml", "type: waypoints\nfile: sub/p.csv\n")
    inline = write_file(
        tmp_path,
        "i.yaml",
        "type: waypoints\ntimes: [0, 2, 5]\n"
        "points: [[0, 0.6, 0.5], [0.1, 0.6, 0.5], [0.1, 0.6, 0.7]]\n",
    )
    t = np.linspace(0, 5, 101)
    a, b, c = (load_trajectory(p) for p in (csv, via_file, inline))
    np.testing.assert_array_equal(a.sample(t), b.sample(t))
    np.testing.assert_array_equal(a.sample(t), c.sample(t))
    assert (a.name, b.name, a.duration) == ("p", "f", 5.0)


def test_yaml_accepts_exponent_floats_and_a_name(tmp_path: Path) -> None:
    """``5e1`` is read as the number 50 (YAML 1.2), and ``name`` sets the display name."""
    p = write_file(
        tmp_path,
        "c.yaml",
        "type: circle\nname: small\ncenter: [0, 0.6, 0.5]\n"
        "axis_a: [1, 0, 0]\naxis_b: [0, 0, 1]\nradius: 1e-1\nduration: 5e1\n",
    )
    tr = load_trajectory(p)
    assert (tr.name, tr.duration) == ("small", 50.0)


RECT = "type: rectangle\ncorners: [[0.2,0.6,0.8],[-0.1,0.6,0.8],[-0.1,0.6,0.2],[0.2,0.6,0.2]]\n"
CIRC = "type: circle\ncenter: [0, 0.6, 0.5]\naxis_a: [1, 0, 0]\naxis_b: [0, 0, 1]\n"


@pytest.mark.parametrize(
    ("text", "field", "fragment"),
    [
        ("", "", "empty file"),
        ("- 1\n- 2\n", "", "expected a mapping"),
        ("type: square\n", "type", "allowed: rectangle, circle, waypoints"),
        ("corners: []\n", "type", "missing"),
        (RECT, "duration", "missing"),
        (RECT + "duration: 50\ncolor: red\n", "color", "unknown key (allowed: type"),
        (RECT + "duration: fast\n", "duration", "expected a number"),
        (RECT + "duration: true\n", "duration", "expected a number"),
        (RECT + "duration: .nan\n", "duration", "non-finite"),
        (RECT + "duration: 0\n", "duration", "(allowed: > 0)"),
        (RECT + "duration: -5\n", "duration", "(allowed: > 0)"),
        (
            "type: rectangle\ncorners: [[0,0.6,0.8],[0.1,0.6,0.8]]\nduration: 5\n",
            "corners",
            "allowed: 4",
        ),
        (
            "type: rectangle\ncorners: [[0,0.6,0.8],[0.1,0.6,0.8],[0,0.6,0.2],[0.1,0.6,0.2]]\n"
            "duration: 5\n",
            "corners",
            "not a rectangle",
        ),
        (
            "type: rectangle\ncorners: [[0,0.6],[0.1,0.6,0.8],[0,0.6,0.2],[0.1,0.6,0.2]]\n"
            "duration: 5\n",
            "corners[0]",
            "list of 3 numbers",
        ),
        (CIRC + "radius: 0\nduration: 5\n", "radius", "(allowed: > 0)"),
        (CIRC + "radius: -0.1\nduration: 5\n", "radius", "(allowed: > 0)"),
        (
            CIRC.replace("[0, 0, 1]", "[0, 0, 0]") + "radius: 0.1\nduration: 5\n",
            "axis_b",
            "zero-length",
        ),
        (
            CIRC.replace("[0, 0, 1]", "[1, 0, 1]") + "radius: 0.1\nduration: 5\n",
            "axis_b",
            "not perpendicular",
        ),
        (CIRC + "radius: 0.1\nduration: 5\nphase: x\n", "phase", "expected a number"),
        ("type: waypoints\n", "times", "missing"),
        ("type: waypoints\ntimes: [0, 1]\npoints: [[0,0.6,0.5]]\n", "points", "one point per time"),
        ("type: waypoints\ntimes: []\npoints: []\n", "points", "at least 1"),
        (
            "type: waypoints\ninterpolation: cubic\ntimes: [0]\npoints: [[0,0.6,0.5]]\n"
            "duration: 3\n",
            "points",
            "at least 2 for cubic",
        ),
        (
            "type: waypoints\ntimes: [0, 1, 1]\npoints: [[0,0.6,0.5],[0,0.6,0.5],[0,0.6,0.5]]\n",
            "times[2]",
            "strictly increasing",
        ),
        (
            "type: waypoints\ntimes: [0, 2, 1]\npoints: [[0,0.6,0.5],[0,0.6,0.5],[0,0.6,0.5]]\n",
            "times[2]",
            "strictly increasing",
        ),
        (
            "type: waypoints\ntimes: [-1, 2]\npoints: [[0,0.6,0.5],[0,0.6,0.5]]\n",
            "times",
            "times ≥ 0",
        ),
        ("type: waypoints\ntimes: [0]\npoints: [[0,0.6,0.5]]\n", "duration", "(allowed: > 0)"),
        (
            "type: waypoints\ntimes: [0, 2]\npoints: [[0,0.6,0.5],[0,0.6,0.5]]\nduration: 1\n",
            "duration",
            "≥ the last waypoint time",
        ),
        (
            "type: waypoints\ntimes: [0, 2]\npoints: [[0,0.6,0.5],[0,0.6,0.5]]\n"
            "interpolation: spline\n",
            "interpolation",
            "allowed: linear, cubic",
        ),
        (
            "type: waypoints\ntimes: [0, 2]\npoints: [[0,0.6,0.5],[0,0.6,0.5]]\n"
            "interpolation: cubic\nboundary: free\n",
            "boundary",
            "allowed: natural, clamped",
        ),
        (
            "type: waypoints\ntimes: [0, 2]\npoints: [[0,0.6,0.5],[0,0.6,0.7]]\n"
            "interpolation: cubic\nboundary: periodic\n",
            "points",
            "periodic",
        ),
        ("type: waypoints\nfile: missing.csv\n", "file", "not found"),
        ("type: waypoints\nfile: x.csv\ntimes: [0]\n", "times", "not allowed together with file"),
    ],
)
def test_bad_yaml_gives_one_line_naming_file_and_field(
    tmp_path: Path, text: str, field: str, fragment: str
) -> None:
    """Every malformed YAML trajectory gives one InputError line: '<file>: <field>: ...'."""
    path = write_file(tmp_path, "bad.yaml", text)
    msg = error_of(path)
    assert msg.startswith(f"{path}: {field}"), msg
    assert fragment in msg, msg


@pytest.mark.parametrize(
    ("text", "line", "fragment"),
    [
        ("", 1, "empty file"),
        ("time,x,y,z\n0,0,0.6,0.5\n", 1, "header 'time,x,y,z' (allowed: t,x,y,z)"),
        ("t,x,y\n0,0,0.6\n", 1, "allowed: t,x,y,z"),
        ("t,x,y,z\n", 2, "no samples"),
        ("t,x,y,z\n0,0,0.6,0.5\n\n1,0,0.6,0.5\n", 3, "blank line"),
        ("t,x,y,z\n0,0,0.6,0.5\n1,0,,0.5\n", 3, "y: blank cell"),
        ("t,x,y,z\n0,0,0.6,0.5\n1,0,abc,0.5\n", 3, "y: not a number 'abc'"),
        ("t,x,y,z\n0,0,0.6,inf\n", 2, "z: non-finite"),
        ("t,x,y,z\n0,0,0.6,0.5,7\n", 2, "5 cells"),
        ("t,x,y,z\n0,0,0.6,0.5\n0,0,0.6,0.5\n", 3, "t: 0 after 0"),
    ],
)
def test_bad_csv_gives_one_line_with_line_number(
    tmp_path: Path, text: str, line: int, fragment: str
) -> None:
    """A malformed CSV names the file and the line number (and column where there is one)."""
    path = write_file(tmp_path, "bad.csv", text)
    msg = error_of(path)
    assert msg.startswith(f"{path}: line {line}: "), msg
    assert fragment in msg, msg


def test_bad_csv_behind_yaml_names_the_csv(tmp_path: Path) -> None:
    """An error in a CSV referenced by a YAML file names the CSV file and its line."""
    csv = write_file(tmp_path, "p.csv", "t,x,y,z\n0,0,0.6,0.5\n1,0,0.6,nope\n")
    msg = error_of(write_file(tmp_path, "w.yaml", "type: waypoints\nfile: p.csv\n"))
    assert msg.startswith(f"{csv}: line 3: z: not a number"), msg


def test_unknown_suffix_and_missing_file(tmp_path: Path) -> None:
    """A .txt file and a path that does not exist are one-line TrajectoryErrors."""
    assert "unknown file type" in error_of(write_file(tmp_path, "p.txt", "t,x,y,z\n"))
    assert "file not found" in error_of(tmp_path / "absent.yaml")


# --- reach ------------------------------------------------------------------------------------


def test_check_reach_names_the_first_offending_time_and_point() -> None:
    """A path leaving the reach sphere fails with the first time and point beyond the reach."""
    tr = waypoints([0.0, 10.0], [[0.0, 0.6, 0.5], [0.0, 1.6, 0.36]], name="out")
    # |x - shoulder| = 1.0 m first exceeds 0.9 m at y = 0.9 m, i.e. t = 9 s along the line.
    # (at t=0 the distance is sqrt(0.36 + 0.0196) = 0.616 m, growing monotonically)
    y = np.linspace(0, 1, 100001)
    d = np.hypot(0.6 + y, 0.14 * (1 - y))
    t_first = 10 * y[np.argmax(d > 0.9)]
    with pytest.raises(TrajectoryError) as info:
        check_reach(tr, SHOULDER, 0.9, "my.yaml")
    msg = str(info.value)
    assert msg.startswith("my.yaml: path point [") and "\n" not in msg
    t_msg = float(msg.split("at t = ")[1].split(" s")[0])
    assert t_msg == pytest.approx(t_first, abs=2e-3)
    assert "(allowed: ≤ 0.900 m" in msg


def test_check_reach_sees_a_corner_between_samples() -> None:
    """A single waypoint corner outside reach is found exactly, however short its excursion."""
    tr = waypoints(
        [0.0, 10.0 + 1e-4, 10.0 + 2e-4, 20.0],
        [[0, 0.6, 0.5], [0, 0.6, 0.5], [0, 0.6, 1.5], [0, 0.6, 0.5]],
    )
    with pytest.raises(TrajectoryError, match=r"at t = 10\.000 s"):
        check_reach(tr, SHOULDER, REACH)


def test_check_reach_passes_inside_and_uses_the_source_name_by_default() -> None:
    """A reachable path passes; an unreachable one without a source label names its origin."""
    check_reach(load_trajectory("circle"), SHOULDER, REACH)
    tr = rectangle(PAPER_CORNERS, 50.0)
    first = r"^rectangle: path point \[0\.200, 0\.600, 0\.800\] at t = 0\.000 s"
    with pytest.raises(TrajectoryError, match=first):
        check_reach(tr, SHOULDER, 0.5)


def test_reach_error_names_the_path_point_not_the_circle_center() -> None:
    """A circle whose start (centre + radius along axis_a, t = 0) is out of reach: the message
    names that point of the path and its time, not the ``center`` field (the centre is in
    reach: 1.0 m from a shoulder at the origin, the start point 1.1 m, the reach 1.05 m)."""
    tr = circle(np.array([1.0, 0, 0.35]), np.array([1.0, 0, 0]), np.array([0, 0, 1.0]), 0.1, 10)
    with pytest.raises(TrajectoryError) as info:
        check_reach(tr, np.array([0.0, 0, 0.35]), 1.05, "c.yaml")
    msg = str(info.value)
    assert msg.startswith("c.yaml: path point [1.100, 0.000, 0.350] at t = 0.000 s is 1.100 m")
    assert "center" not in msg
