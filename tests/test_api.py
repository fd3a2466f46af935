"""The Python API (``baornn_cli.run``, ``read_steps``, the loaders) and its import cost."""

from __future__ import annotations

import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import polars as pl
import pytest
from conftest import write_file

import baornn_cli
from baornn_cli.errors import ConfigError, OutputExistsError
from baornn_cli.runlog import proto, reader, step_decode
from baornn_cli.runlog.proto import step_message_class


@pytest.fixture(scope="module")
def short(tmp_path_factory: pytest.TempPathFactory) -> baornn_cli.RunOutcome:
    """A 0.3 s circle recorded through the API."""
    out = tmp_path_factory.mktemp("api") / "c.mcap"
    return baornn_cli.run(traj="circle", duration=0.3, lambda_=0.002, seed=3, out=out)


def test_import_loads_no_submodule_and_no_library() -> None:
    """``import baornn_cli`` imports none of its subpackages, numpy, polars or foxglove."""
    code = (
        "import sys, baornn_cli\n"
        "heavy = ('baornn_cli.', 'numpy', 'polars', 'foxglove', 'mcap', 'typer', 'scipy')\n"
        "print(sorted(m for m in sys.modules if m.startswith(heavy)))"
    )
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert proc.stdout.strip() == "[]"


def test_every_exported_name_resolves_to_its_implementation() -> None:
    from baornn_cli import api, errors
    from baornn_cli.inputs import scene, trajectory
    from baornn_cli.robot import loader

    expected = {
        "run": api.run, "read_steps": api.read_steps, "RunOutcome": api.RunOutcome,
        "load_robot": loader.load_robot, "load_scene": scene.load_scene,
        "load_trajectory": trajectory.load_trajectory,
        "BaornnError": errors.BaornnError, "ConfigError": errors.ConfigError,
    }  # fmt: skip
    assert set(baornn_cli.__all__) == {*expected, "__version__"}
    for name, obj in expected.items():
        assert getattr(baornn_cli, name) is obj, name
    assert set(baornn_cli.__all__) <= set(dir(baornn_cli))
    with pytest.raises(AttributeError, match="no_such_name"):
        _ = baornn_cli.no_such_name  # type: ignore[attr-defined]


def test_run_returns_the_log_and_the_summary_recorded_in_it(short: baornn_cli.RunOutcome) -> None:
    assert short.path.is_file() and short.status == "complete"
    assert short.steps == 301 and short.summary["steps"] == 301
    assert short.summary["status"] == "complete"
    log = reader.read_run(short.path)
    assert short.summary == log.result
    assert log.meta["seed"] == 3 and log.meta["config"]["lambda"] == 0.002
    assert short.config.params.Lambda == 0.002 and short.config.duration == 0.3
    assert math.isclose(short.summary["min_distance"], log.steps["min_distance"].min())


def test_read_steps_has_one_column_per_step_field(short: baornn_cli.RunOutcome) -> None:
    """Columns are the ``baornn.Step`` descriptor's fields in order; repeated ones are lists."""
    steps = baornn_cli.read_steps(short.path)
    fields = step_message_class().DESCRIPTOR.fields
    assert steps.columns == [f.name for f in fields]
    for f in fields:
        dtype = steps.schema[f.name]
        assert isinstance(dtype, pl.List) == f.is_repeated, f.name
    assert steps.height == short.steps
    assert steps["step"].to_list() == list(range(short.steps))
    assert steps["t"].dtype == pl.Float64 and steps["accepted"].dtype == pl.Boolean
    q = np.array(steps["q"].to_list())
    assert q.shape == (short.steps, 7) and np.isfinite(q).all()
    x_ee, x_ref = np.array(steps["x_ee"].to_list()), np.array(steps["x_ref"].to_list())
    np.testing.assert_allclose(np.linalg.norm(x_ref - x_ee, axis=1), steps["error"], atol=1e-12)
    assert short.read_steps().equals(steps)


def _payloads(n: int) -> list[bytes]:
    cls = step_message_class()
    return [
        cls(step=k, t=k * 1e-3, q=[0.1 * k, -0.2], x_ref=[1.0, 2.0, 3.0], x_ee=[0.5, 0.0, 0.0],
            error=0.25 * k, min_distance=0.1, link_distances=[0.1, 0.3], objective=1.5,
            accepted=k % 2 == 0, antenna_length=1e-3, step_size=2e-3, compute_us=9.0,
            ).SerializeToString()
        for k in range(n)
    ]  # fmt: skip


def test_fields_the_decoder_does_not_know_are_read_from_the_messages(monkeypatch) -> None:
    """A field that ``decode_steps`` does not return (here: all but two) still becomes its
    column, with the values the vectorised decoder gives."""
    payloads = _payloads(5)
    full = reader.steps_frame(payloads)
    real = step_decode.decode_steps

    def partial(*args: object) -> dict:
        cols = real(*args)  # type: ignore[arg-type]
        return {k: v for k, v in cols.items() if k in ("step", "x_ee")}

    monkeypatch.setattr(reader, "decode_steps", partial)
    generic = reader.steps_frame(payloads)
    assert generic.columns == full.columns
    for name in full.columns:
        if name not in ("self_distance", "orientation_error", "arm_distance"):  # unset: null/NaN
            assert generic[name].to_list() == full[name].to_list(), name


def test_a_field_added_to_the_schema_appears_as_a_column(monkeypatch) -> None:
    """New ``baornn.Step`` fields need no change in the reader (the columns come from the
    descriptor); a message without the field gives null there."""
    D = proto.descriptor_pb2.FieldDescriptorProto
    extra = (("future_gain", 99, D.TYPE_DOUBLE, False), ("future_list", 100, D.TYPE_DOUBLE, True))
    monkeypatch.setattr(proto, "STEP_FIELDS", proto.STEP_FIELDS + extra)
    monkeypatch.setattr(reader, "decode_steps", lambda *a: {})  # only the generic path
    cls = step_message_class()
    payloads = [cls(step=0, future_gain=2.5, future_list=[1.0, 2.0]).SerializeToString(),
                cls(step=1).SerializeToString()]  # fmt: skip
    steps = reader.steps_frame(payloads)
    assert steps.columns[-2:] == ["future_gain", "future_list"]
    assert steps["future_gain"].to_list() == [2.5, None]
    assert steps["future_list"].to_list() == [[1.0, 2.0], []]


def test_overrides_win_over_the_file_and_keep_its_origins(tmp_path: Path) -> None:
    from baornn_cli.api import _config

    run_file = write_file(tmp_path, "run.yaml", "traj: circle\nseed: 4\ndmin: 0.03\n")
    cfg = _config(run_file, {"dmin": 0.01, "lambda_": 0.004})
    assert (cfg.seed, cfg.params.dmin, cfg.params.Lambda) == (4, 0.01, 0.004)
    assert cfg.origin("seed") == f"{run_file}: seed"
    assert cfg.origin("dmin") == "baornn_cli.run(): dmin"
    assert _config({"traj": "rectangle", "seed": 2}, {"seed": 5}).seed == 5
    given = _config(None, {"traj": "circle", "ts": 0.002})
    assert _config(given, {"seed": 1}).ts == 0.002


@pytest.mark.parametrize(
    ("overrides", "needle"),
    [
        ({"traj": "circle", "lamda": 0.1}, "lamda: unknown key"),
        ({"traj": "circle", "dmin": -1.0}, "dmin: -1"),
        ({"duration": 1.0}, "traj: missing"),
    ],
)
def test_bad_overrides_are_config_errors_naming_the_key(overrides: dict, needle: str) -> None:
    with pytest.raises(ConfigError, match=needle) as info:
        baornn_cli.run(**overrides)
    assert "\n" not in str(info.value)


@pytest.mark.parametrize(
    ("overrides", "start"),
    [
        ({"controller": "nope"}, "baornn_cli.run(): controller: unknown 'nope' (allowed: baornn"),
        ({"gains": {"K": 1.0}}, "baornn_cli.run(): gains: K: unknown gain for controller 'baornn'"),
        (
            {"controller": "qp", "gains": {"nope": 1.0}},
            "baornn_cli.run(): gains: nope: unknown gain for controller 'qp' (allowed: K,",
        ),
    ],
)
def test_bad_controller_or_gain_names_the_keyword(overrides: dict, start: str) -> None:
    """Through the Python API too, a bad controller or gain names the keyword that set it,
    not a bare ``controller:`` / ``gains:``; nothing is written."""
    with pytest.raises(ConfigError) as info:
        baornn_cli.run(traj="circle", duration=0.0, **overrides)
    assert str(info.value).startswith(start) and "\n" not in str(info.value)


def test_an_existing_log_needs_force(short: baornn_cli.RunOutcome) -> None:
    with pytest.raises(OutputExistsError):
        baornn_cli.run(traj="circle", duration=0.0, out=short.path)


def test_summary_and_report_agree_on_an_interrupted_run(tmp_path: Path) -> None:
    """Stopped at 2.5 s of a planned 4 s: the run summary and ``baornn report`` take the
    same converged part, and the report's second half starts at half the executed run
    (t >= 1.25 s), not of the planned one."""
    from baornn_cli.analysis.metrics import tracking_metrics
    from baornn_cli.inputs.config import load_run_config
    from baornn_cli.sim.loop import STOP_POLL, prepare
    from baornn_cli.sim.runner import record_run

    exp = prepare(load_run_config(None, {"traj": "circle", "duration": 4.0, "c1": 0.02}))
    polls = [0]

    def should_stop() -> bool:  # polled every STOP_POLL steps
        polls[0] += 1
        return polls[0] * STOP_POLL >= 2500

    out = tmp_path / "stopped.mcap"
    result = record_run(exp, out, command_line=["test"], should_stop=should_stop)
    assert result.status == "interrupted" and 2400 <= result.steps <= 2600
    log = reader.read_run(out)
    assert log.status == "interrupted" and log.steps.height == result.steps
    s, m = result.stats, tracking_metrics(log)
    assert s.converged and m["t_converge_s"] == pytest.approx(s.settle_time, abs=1e-12)
    assert m["settled_error_rms_m"] == pytest.approx(s.steady_rms, rel=1e-9)
    t = exp.times[: result.steps]
    e = log.steps["error"].to_numpy()
    p99 = np.quantile(e[t >= s.settle_time], 0.99)
    assert m["settled_error_p99_m"] == pytest.approx(p99, rel=1e-12) and p99 <= s.steady_max
    late = e[t >= t[-1] / 2]
    assert m["late_error_rms_m"] == pytest.approx(float(np.sqrt(np.mean(late**2))), rel=1e-12)
    assert m["late_error_max_m"] == pytest.approx(float(late.max()), rel=1e-12)


def test_pandas_is_an_optional_extra_named_where_read_steps_is_documented() -> None:
    """read_steps gives a polars DataFrame; .to_pandas() needs pandas and pyarrow, which the
    extra ``baornn[pandas]`` installs; the docstring and the Python API page say so."""
    import tomllib

    root = Path(__file__).resolve().parents[1]
    extras = tomllib.loads((root / "pyproject.toml").read_text())["project"]
    extra = [r.split(">")[0] for r in extras["optional-dependencies"]["pandas"]]
    assert extra == ["pandas", "pyarrow"]
    assert "baornn[pandas]" in (baornn_cli.read_steps.__doc__ or "")
    assert "pip install 'baornn[pandas]'" in (root / "docs" / "api.md").read_text()
