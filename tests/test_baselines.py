"""Baseline controllers (jmpi, jmpi-nullspace, qp) on the paper's circle and the default scene."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from conftest import MemorySink, write_file

from baornn_cli.control.gains import gain_names
from baornn_cli.control.qp import QpGains
from baornn_cli.control.registry import (
    CONTROLLER_NAMES,
    GAIN_NAMES,
    build_controller,
    check_gains,
    resolve,
)
from baornn_cli.control.velocity import witness
from baornn_cli.errors import ConfigError
from baornn_cli.inputs.config import RunConfig
from baornn_cli.sim.loop import Experiment, prepare, simulate

BASELINES = ("jmpi", "jmpi-nullspace", "qp")
FAR_SCENE = """obstacles:
  - name: far
    box: {size: [0.2, 0.2, 0.2]}
    position: [0.0, -1.5, 0.3]
"""


def _run(exp: Experiment, name: str, gains: dict[str, float] | None = None) -> MemorySink:
    sink = MemorySink()
    result = simulate(exp, sink, build_controller(name, exp, exp.objective(), gains or {}))
    assert result.status == "complete"
    return sink


def _within_limits(exp: Experiment, sink: MemorySink) -> bool:
    Q = sink.column("q")
    lower, upper = exp.robot.lower, exp.robot.upper
    return bool(((lower <= Q) & (upper >= Q)).all())


@pytest.fixture(scope="module")
def far_circle(tmp_path_factory: pytest.TempPathFactory) -> Experiment:
    scene = write_file(tmp_path_factory.mktemp("scene"), "far.yaml", FAR_SCENE)
    return prepare(RunConfig(traj="circle", scene=scene, ts=0.002, duration=4.0))


@pytest.mark.parametrize("name", BASELINES)
def test_tracks_circle_without_obstacle(far_circle: Experiment, name: str) -> None:
    """From home, each baseline tracks the circle to ≤ 1 mm RMS after 3 s, inside the limits."""
    sink = _run(far_circle, name)
    t, e = sink.column("t"), sink.column("error")
    assert e[0] > 0.5  # it really starts far away (home, arm straight up)
    settled = e[t >= 3.0]
    assert np.sqrt(np.mean(settled**2)) <= 1e-3
    assert settled.max() <= 2e-3
    assert _within_limits(far_circle, sink)
    assert sink.column("min_distance").min() > 0.15  # the obstacle really is out of the way


@pytest.fixture(scope="module")
def default_rectangle() -> Experiment:
    return prepare(RunConfig(traj="rectangle", ts=0.01, duration=22.0))


def test_jmpi_collides_with_the_default_obstacle(default_rectangle: Experiment) -> None:
    """Without avoidance (the paper's "traditional" method) a link hits the obstacle by 20 s
    on the rectangle (first contact at 17.8 s at Ts = 10 ms)."""
    sink = _run(default_rectangle, "jmpi")
    d, t = sink.column("min_distance"), sink.column("t")
    assert d[t <= 20.0].min() <= 0.0
    assert sink.column("error")[t >= 3.0].max() < 1e-3  # it collides while tracking well


@pytest.mark.parametrize("name", ["jmpi-nullspace", "qp"])
def test_avoiding_baselines_keep_dmin(default_rectangle: Experiment, name: str) -> None:
    """Through the stretch where jmpi collides, min_distance stays ≥ dmin and tracking holds."""
    sink = _run(default_rectangle, name)
    d, t = sink.column("min_distance"), sink.column("t")
    assert d.min() >= default_rectangle.config.params.dmin
    assert sink.column("error")[t >= 3.0].max() < 2e-3
    assert _within_limits(default_rectangle, sink)


def test_damper_normal_gives_the_distance_rate(default_rectangle: Experiment) -> None:
    """The witness normal and Jacobian predict the distance change of a small joint step."""
    exp = default_rectangle
    obj = exp.objective()
    rng = np.random.default_rng(0)
    q = exp.q0 + np.array([0.3, 0.6, 0.4, -0.9, 0.1, 0.6, 0.0])  # a link near the obstacle
    state = obj.state(q)
    link = int(np.argmin(obj.engine.link_distances(q)))
    w = witness(obj, state, link)
    assert w is not None and w.distance > 0
    for _ in range(5):
        dq = rng.normal(size=7) * 1e-5
        d_next = obj.engine.link_distances(q + dq)[link]
        np.testing.assert_allclose(d_next - w.distance, w.normal @ w.jacobian @ dq, atol=2e-8)


def test_gains_unknown_name_lists_the_allowed_ones(default_rectangle: Experiment) -> None:
    """An unknown gain name is a one-line ConfigError naming the controller's gains."""
    with pytest.raises(
        ConfigError,
        match=r"gains: Kp: unknown gain for controller 'qp' "
        r"\(allowed: K, rho, limit_gain, xi, d_influence, margin\)",
    ):
        build_controller("qp", default_rectangle, default_rectangle.objective(), {"Kp": 1.0})
    with pytest.raises(ConfigError, match="allowed: none"):
        check_gains("baornn", {"K": 1.0})


def test_gains_out_of_range_and_overrides(default_rectangle: Experiment) -> None:
    """Gains override their defaults by name; out-of-range values are rejected."""
    c = build_controller("qp", default_rectangle, default_rectangle.objective(), {"xi": 0.5})
    assert c.gains == QpGains(xi=0.5)  # type: ignore[attr-defined]
    with pytest.raises(ConfigError, match=r"gains: limit_gain: 2.0 out of range"):
        build_controller("qp", default_rectangle, default_rectangle.objective(), {"limit_gain": 2})


def test_registry_names() -> None:
    """Every registered controller has a gains entry; baselines name their gains dataclass."""
    assert set(GAIN_NAMES) == set(CONTROLLER_NAMES)
    assert GAIN_NAMES["qp"] == gain_names(QpGains)


def test_every_controller_builds_with_its_name(default_rectangle: Experiment) -> None:
    """build_controller returns a controller whose name is the one asked for."""
    for name in CONTROLLER_NAMES:
        c = build_controller(name, default_rectangle, default_rectangle.objective(), {})
        assert c.name == name


def test_unknown_controller_is_a_config_error(
    tmp_path: Path, default_rectangle: Experiment
) -> None:
    """An unknown controller name is a ConfigError listing the allowed names."""
    with pytest.raises(ConfigError, match="allowed: baornn, jmpi, jmpi-nullspace, qp"):
        build_controller("pid", default_rectangle, default_rectangle.objective(), {})


@pytest.mark.parametrize("controller", ["qp", "jmpi", "jmpi-nullspace"])
def test_a_baseline_row_has_no_lambda_c1_c2_or_theorem1_count(controller: str) -> None:
    """A baseline ignores --lambda, --c1, --c2: its report parameters are null there (the
    recorded config still holds them), and BAORNN's Theorem 1 count (objective increases)
    is null for it; a BAORNN run keeps all of them, and d_min, Ts and seed stay for all."""
    import polars as pl

    from baornn_cli.analysis.per_run import objective_increases
    from baornn_cli.runlog.runparams import run_params

    cfg = {"controller": controller, "lambda": 0.005, "c1": 0.002, "c2": 2.0, "dmin": 0.02,
           "ts": 0.001, "seed": 3, "traj": "circle"}  # fmt: skip
    p = run_params({"config": cfg})
    assert p["Lambda"] is None and p["c1"] is None and p["c2"] is None
    assert (p["d_min"], p["Ts"], p["seed"]) == (0.02, 0.001, 3)
    assert resolve(controller).unused == {"Lambda", "c1", "c2"}
    steps = pl.DataFrame({"error": [0.1, 0.2, 0.05], "min_distance": [0.1, 0.1, 0.1]})

    class Log:
        def __init__(self, meta: dict) -> None:
            self.meta, self.steps = meta, steps

    assert objective_increases(Log({"config": cfg})) is None  # type: ignore[arg-type]
    baornn = {"config": {**cfg, "controller": "baornn"}}
    assert run_params(baornn)["Lambda"] == 0.005 and resolve("baornn").unused == set()
    assert objective_increases(Log(baornn)) == 1  # type: ignore[arg-type]  # 0.15 -> 0.25
