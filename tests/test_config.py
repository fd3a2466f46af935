"""Tests for config.py: defaults, ranges, run YAML + command-line precedence, paths."""

from __future__ import annotations

import dataclasses
import json
from pathlib import Path

import pytest
from conftest import write_file

from baornn_cli.control.registry import check_controller
from baornn_cli.errors import ConfigError, InputError
from baornn_cli.inputs.config import (
    RUN_KEYS,
    ControllerParams,
    RunConfig,
    load_run_config,
    run_command,
)
from baornn_cli.inputs.run_options import RUN_OPTIONS


def config_error(path: Path | None, overrides: dict[str, object]) -> str:
    with pytest.raises(ConfigError) as info:
        load_run_config(path, overrides)
    assert isinstance(info.value, InputError) and info.value.exit_code == 2
    msg = str(info.value)
    assert "\n" not in msg
    return msg


def test_defaults_are_the_papers_and_ours() -> None:
    """Defaults: Ts 1 ms, c1 0.002, c2 2, beta 1, dmin 0.02 with the constraint on, Lambda 0.005."""
    cfg = load_run_config(None, {"traj": "circle"})
    p = cfg.params
    assert (cfg.ts, p.c1, p.c2, p.beta, p.dmin, p.Lambda) == (0.001, 0.002, 2.0, 1.0, 0.02, 0.005)
    assert p.dmin_constraint and p.iterations == 1 and not p.antenna_from_tracking
    assert (cfg.seed, cfg.controller, cfg.q0, cfg.duration, cfg.out) == (
        0,
        "baornn",
        None,
        None,
        None,
    )
    assert (cfg.urdf, cfg.scene, cfg.ee_link, cfg.package_paths) == (None, None, None, ())
    assert cfg.gains == {}


def test_configs_are_frozen_and_slotted() -> None:
    """RunConfig and ControllerParams are immutable and have no __dict__."""
    cfg = RunConfig("circle")
    with pytest.raises(dataclasses.FrozenInstanceError):
        cfg.ts = 0.01  # type: ignore[misc]
    assert not hasattr(cfg, "__dict__") and not hasattr(cfg.params, "__dict__")


@pytest.mark.parametrize(
    ("field", "value", "allowed"),
    [
        ("Lambda", -0.1, "Lambda ≥ 0"),
        ("beta", 0.0, "beta > 0"),
        ("dmin", -0.01, "dmin ≥ 0"),
        ("c1", 0.0, "c1 > 0"),
        ("c2", 0.0, "0 < c2 ≤ 10"),
        ("c2", 10.5, "0 < c2 ≤ 10"),
        ("iterations", 0, "integer ≥ 1"),
        ("iterations", 2.0, "expected an integer"),
        ("dmin_constraint", "yes", "expected true or false"),
        ("Lambda", float("nan"), "non-finite"),
        ("beta", "1", "expected a number"),
    ],
)
def test_controller_params_range_errors_name_the_field(
    field: str, value: object, allowed: str
) -> None:
    """An out-of-range or mistyped parameter raises ConfigError naming the field and its range."""
    with pytest.raises(ConfigError) as info:
        ControllerParams(**{field: value})  # type: ignore[arg-type]
    assert str(info.value).startswith(f"ControllerParams: {field}: ")
    assert allowed in str(info.value)


def test_boundary_values_are_accepted_and_ints_become_floats() -> None:
    """Lambda = 0, dmin = 0 and c2 = 10 are allowed; integer inputs are stored as floats."""
    p = ControllerParams(Lambda=0, dmin=0, c2=10, beta=2)
    assert (p.Lambda, p.dmin, p.c2, p.beta) == (0.0, 0.0, 10.0, 2.0)
    assert isinstance(p.Lambda, float)
    assert RunConfig("circle", q0=(0, 1, 2)).q0 == (0.0, 1.0, 2.0)


@pytest.mark.parametrize(
    ("kwargs", "field", "allowed"),
    [
        ({"ts": 0.0}, "ts", "ts > 0"),
        ({"seed": -1}, "seed", "integer ≥ 0"),
        ({"duration": -2.0}, "duration", "duration ≥ 0"),
        ({"controller": " "}, "controller", "expected a controller name"),
        ({"traj": ""}, "traj", "trajectory name or file path"),
        ({"q0": ()}, "q0", "non-empty"),
        ({"q0": (0.0, float("inf"))}, "q0", "finite"),
    ],
)
def test_run_config_range_errors_name_the_field(
    kwargs: dict[str, object], field: str, allowed: str
) -> None:
    """RunConfig rejects bad ts, seed, duration, controller, traj and q0, naming the field."""
    args: dict[str, object] = {"traj": "circle", **kwargs}
    with pytest.raises(ConfigError) as info:
        RunConfig(**args)  # type: ignore[arg-type]
    assert str(info.value).startswith(f"RunConfig: {field}: ") and allowed in str(info.value)


def test_yaml_values_then_overrides_win(tmp_path: Path) -> None:
    """Run-file values replace defaults; non-None overrides replace run-file values."""
    path = write_file(
        tmp_path,
        "run.yaml",
        "traj: rectangle\nlambda: 0.002\nseed: 7\nc2: 3\nts: 1e-3\n"
        "dmin_constraint: false\nq0: [0, 0.5, 0, 0, 0, 0, 0]\n",
    )
    cfg = load_run_config(path, {"seed": 9, "dmin": None, "c1": 0.004, "package_paths": []})
    assert (cfg.traj, cfg.params.Lambda, cfg.seed, cfg.params.c2) == ("rectangle", 0.002, 9, 3.0)
    assert (cfg.params.c1, cfg.params.dmin, cfg.ts) == (0.004, 0.02, 0.001)
    assert not cfg.params.dmin_constraint
    assert cfg.q0 == (0.0, 0.5, 0.0, 0.0, 0.0, 0.0, 0.0)
    assert load_run_config(path, {"traj": "circle"}).traj == "circle"


def test_relative_paths_in_a_run_file_are_relative_to_it(tmp_path: Path) -> None:
    """urdf/scene/out/package_paths/traj paths resolve against the run file; built-in names stay."""
    (tmp_path / "exp").mkdir()
    path = write_file(
        tmp_path / "exp",
        "run.yaml",
        "traj: paths/p.csv\nurdf: ../robots/r.urdf\nscene: s.yaml\n"
        "out: runs/x.mcap\npackage_paths: [pkgs, /abs/pkgs]\n",
    )
    cfg = load_run_config(path, {})
    base = tmp_path / "exp"
    assert cfg.traj == str(base / "paths/p.csv")
    assert cfg.urdf == base / "../robots/r.urdf"
    assert (cfg.scene, cfg.out) == (base / "s.yaml", base / "runs/x.mcap")
    assert cfg.package_paths == (base / "pkgs", Path("/abs/pkgs"))
    assert load_run_config(write_file(tmp_path, "run.yaml", "traj: circle\n"), {}).traj == "circle"
    # Command-line paths are taken as given (relative to the current directory).
    cli = load_run_config(path, {"urdf": Path("mine.urdf"), "traj": "local.yaml"})
    assert (cli.urdf, cli.traj) == (Path("mine.urdf"), "local.yaml")


def test_q0_accepts_a_comma_separated_string() -> None:
    """q0 given as "0,0.5,..." (as typed on the command line) is parsed into floats."""
    assert load_run_config(None, {"traj": "circle", "q0": "0, 0.5,1"}).q0 == (0.0, 0.5, 1.0)


@pytest.mark.parametrize(
    ("text", "key", "fragment"),
    [
        ("traj: circle\nlamda: 0.1\n", "lamda", "unknown key (allowed: traj,"),
        ("traj: circle\nlambda: big\n", "lambda", "expected a number, got string 'big'"),
        ("traj: circle\nseed: 1.5\n", "seed", "expected an integer"),
        ("traj: circle\ndmin_constraint: maybe\n", "dmin_constraint", "expected true or false"),
        ("traj: circle\nurdf: 3\n", "urdf", "expected a string"),
        ("traj: circle\nq0: 5\n", "q0", "expected a list of joint values"),
        ("traj: circle\nlambda: -1\n", "lambda", "Lambda ≥ 0"),
        ("traj: circle\nc2: 20\n", "c2", "0 < c2 ≤ 10"),
        ("traj: circle\nts: 0\n", "ts", "ts > 0"),
        ("lambda: 0.1\n", "traj", "missing"),
        ("traj: circle\nts: null\n", "ts", "expected a number"),
    ],
)
def test_bad_run_file_names_file_key_and_expectation(
    tmp_path: Path, text: str, key: str, fragment: str
) -> None:
    """Unknown keys, wrong types and out-of-range values in a run file name the file and key."""
    path = write_file(tmp_path, "run.yaml", text)
    msg = config_error(path, {})
    assert msg.startswith(f"{path}: {key}: "), msg
    assert fragment in msg, msg


def test_bad_override_is_labelled_as_a_flag(tmp_path: Path) -> None:
    """A bad command-line value is reported as 'command line: --flag-name: ...'."""
    path = write_file(tmp_path, "run.yaml", "traj: circle\n")
    assert config_error(path, {"lambda": -1.0}).startswith("command line: --lambda: ")
    assert config_error(path, {"ee_link": ""}).startswith("command line: --ee-link: empty")
    assert config_error(None, {}).startswith("command line: --traj: missing")


def test_malformed_or_non_mapping_run_file(tmp_path: Path) -> None:
    """Invalid YAML names its line and column; a list instead of a mapping is rejected."""
    msg = config_error(write_file(tmp_path, "run.yaml", "traj: circle\n\tx: 1\n"), {})
    assert (
        msg
        == f"{tmp_path / 'run.yaml'}:2:1: invalid YAML: tab character (allowed: indent with spaces)"
    )
    assert "expected a mapping" in config_error(write_file(tmp_path, "run.yaml", "- traj\n"), {})


BROKEN_YAML = "obstacles:\n  - 1\n  b: 2\n"  # a mapping key inside a list: line 3, column 3


def test_every_yaml_reader_says_file_line_column(tmp_path: Path) -> None:
    """Run files, scene files, trajectories and sweeps that are not YAML all give one line
    'file:line:column: invalid YAML: problem (context)', with no PyYAML '<unicode string>'."""
    from baornn_cli.errors import SceneError, TrajectoryError
    from baornn_cli.inputs.scene import load_scene
    from baornn_cli.inputs.trajectory import load_trajectory
    from baornn_cli.sweep.spec import load_sweep

    readers = {
        "run.yaml": (ConfigError, lambda p: load_run_config(p, {})),
        "scene.yaml": (SceneError, load_scene),
        "path.yaml": (TrajectoryError, lambda p: load_trajectory(str(p))),
        "sweep.yaml": (ConfigError, load_sweep),
    }
    for name, (error, read) in readers.items():
        path = write_file(tmp_path, name, BROKEN_YAML)
        with pytest.raises(error) as info:
            read(path)
        msg = str(info.value)
        assert msg == (
            f"{path}:3:3: invalid YAML: expected <block end>, but found '?' "
            "(while parsing a block collection that started at line 2, column 3)"
        ), msg


def test_config_remembers_where_each_value_was_set(tmp_path: Path) -> None:
    """origin(key) names the flag or the run-file key a value came from (for messages about
    values that are allowed but look wrong); a default is just the key."""
    path = write_file(tmp_path, "run.yaml", "traj: circle\ndmin: 20\n")
    cfg = load_run_config(path, {"ts": 1.0, "gains": ["K=1"], "package_paths": [Path("p")]})
    assert cfg.origin("dmin") == f"{path}: dmin"
    assert cfg.origin("ts") == "command line: --ts"
    assert cfg.origin("gains") == "command line: --gain"
    assert cfg.origin("package_paths") == "command line: --package-path"
    assert cfg.origin("c1") == "c1"
    assert RunConfig.from_dict(cfg.to_dict()) == cfg  # origins are not part of the value


def test_to_dict_is_json_and_round_trips(tmp_path: Path) -> None:
    """to_dict() is JSON-able with run-file keys; from_dict(to_dict()) is the same config."""
    cfg = load_run_config(
        write_file(
            tmp_path,
            "run.yaml",
            "traj: figure8\nurdf: r.urdf\npackage_paths: [p]\nq0: [0.1, 0.2]\nduration: 2\n",
        ),
        {"lambda": 0},
    )
    d = json.loads(json.dumps(cfg.to_dict()))
    assert set(d) == set(RUN_KEYS)
    assert d["lambda"] == 0.0 and d["urdf"] == str(tmp_path / "r.urdf")
    assert RunConfig.from_dict(d) == cfg


def test_gains_from_yaml_and_command_line(tmp_path):
    """Controller gains come from a `gains:` mapping in YAML or NAME=VALUE flags, flags winning."""
    run = tmp_path / "run.yaml"
    run.write_text("traj: circle\ncontroller: jmpi\ngains: {K: 10, damping: 0.01}\n")
    cfg = load_run_config(run, {"gains": ["K=20"]})
    assert cfg.gains == {"K": 20.0}
    cfg = load_run_config(run, {})
    assert cfg.gains == {"K": 10.0, "damping": 0.01}
    assert RunConfig.from_dict(cfg.to_dict()) == cfg
    with pytest.raises(ConfigError, match=r"--gain: expected NAME=VALUE"):
        load_run_config(None, {"traj": "circle", "gains": ["K20"]})


@pytest.mark.parametrize(
    ("text", "key", "fragment"),
    [
        ("traj: circle\ncontroller: rmp\n", "controller", "unknown 'rmp' (allowed: baornn,"),
        ("traj: circle\ncontroller: nowhere.py:C\n", "controller", "no such file"),
        ("traj: circle\ngains: {K: 1}\n", "gains", "K: unknown gain for controller 'baornn'"),
        (
            "traj: circle\ncontroller: qp\ngains: {limit_gain: 2}\n",
            "gains",
            "limit_gain: 2.0 out of range",
        ),
    ],
)
def test_bad_controller_or_gain_in_a_run_file_names_file_and_key(
    tmp_path: Path, text: str, key: str, fragment: str
) -> None:
    """The controller and its gains are checked by the registry, naming the run file's key."""
    path = write_file(tmp_path, "run.yaml", text)
    with pytest.raises(ConfigError) as info:
        check_controller(load_run_config(path, {}))
    assert str(info.value).startswith(f"{path}: {key}: "), info.value
    assert fragment in str(info.value)


def test_bad_gain_flag_is_labelled_as_the_flag() -> None:
    """A gain given with --gain is reported as 'command line: --gain: NAME: ...'."""
    cfg = load_run_config(None, {"traj": "circle", "controller": "jmpi", "gains": ["Kp=1"]})
    with pytest.raises(ConfigError, match=r"^command line: --gain: Kp: unknown gain for "):
        check_controller(cfg)


def test_plugin_file_in_a_run_file_is_relative_to_it(tmp_path: Path) -> None:
    """controller: FILE.py:CLASS resolves FILE against the run file; names stay as given."""
    path = write_file(tmp_path, "run.yaml", "traj: circle\ncontroller: ctl/mine.py:Mine\n")
    assert load_run_config(path, {}).controller == f"{tmp_path / 'ctl/mine.py'}:Mine"
    cfg = load_run_config(path, {"controller": "pkg.mod:Mine"})
    assert cfg.controller == "pkg.mod:Mine"


def test_self_collision_keys() -> None:
    """self_collision (bool) and dself_min (m, ≥ 0) are run keys with flags of their own."""
    cfg = load_run_config(None, {"traj": "circle", "self_collision": True, "dself_min": 0.01})
    assert (cfg.self_collision, cfg.dself_min) == (True, 0.01)
    assert (RunConfig("circle").self_collision, RunConfig("circle").dself_min) == (False, 0.005)
    msg = config_error(None, {"traj": "circle", "dself_min": -0.001})
    assert msg.startswith("command line: --dself-min: ") and "dself_min ≥ 0" in msg


def test_every_config_field_has_one_run_option() -> None:
    """The run-option table covers every RunConfig and ControllerParams field exactly once."""
    fields = [f.name for f in dataclasses.fields(RunConfig) if f.name not in ("params", "origins")]
    fields += [f.name for f in dataclasses.fields(ControllerParams)]
    assert sorted(o.field for o in RUN_OPTIONS) == sorted(fields)
    assert [o.key for o in RUN_OPTIONS] == list(RUN_KEYS)


def test_run_command_makes_the_same_config(tmp_path: Path) -> None:
    """run_command(cfg) lists the non-default flags; parsing them back gives cfg again."""
    from baornn_cli.cli.app import app

    cfg = load_run_config(
        None,
        {
            "traj": "circle",
            "lambda": 0.0125,
            "dmin_constraint": False,
            "controller": "jmpi",
            "gains": ["K=20"],
            "q0": "0,0.5,0,-1,0,1,0",
            "package_paths": [Path("p1"), Path("p2")],
            "out": tmp_path / "x.mcap",
            "self_collision": True,
        },
    )
    argv = run_command(cfg)
    assert argv[:4] == ["baornn", "run", "--traj", "circle"] and "--seed" not in argv
    import typer.main

    command = typer.main.get_command(app).commands["run"]  # type: ignore[attr-defined]
    ctx = command.make_context("run", argv[2:])
    keys = {o.key: o for o in RUN_OPTIONS}
    given = {
        k: ctx.params[k + "_" if k == "lambda" else k]
        for k in keys
        if ctx.get_parameter_source(k + "_" if k == "lambda" else k).name == "COMMANDLINE"
    }
    assert load_run_config(None, given) == cfg
