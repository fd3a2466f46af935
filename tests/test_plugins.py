"""Controller plugins: ``--controller MODULE:CLASS`` / ``FILE.py:CLASS`` and entry points."""

from __future__ import annotations

import re
import subprocess
from pathlib import Path

import pytest
import yaml
from conftest import baornn as run_baornn
from conftest import one_line_error, write_file

from baornn_cli.control import plugins
from baornn_cli.control.registry import CONTROLLERS, resolve
from baornn_cli.errors import ConfigError
from baornn_cli.runlog.reader import read_run

ROOT = Path(__file__).resolve().parents[1]
EXAMPLE = "examples/greedy_baornn.py:GreedyBaornn"

GOOD = '''
from dataclasses import dataclass
from baornn_cli.control.base import StepOutput

@dataclass(frozen=True)
class StillGains:
    hold: float = 1.0

class Still:
    """Never moves."""
    name = "still"
    gains = StillGains

    @classmethod
    def from_setup(cls, setup):
        c = cls()
        c.objective, c.hold = setup.objective, setup.gains.hold
        return c

    def step(self, q, x_ref, xdot_ref):
        return StepOutput(q, False, 0.0, 0.0, 0.0)
'''


def baornn(*args: str, cwd: Path = ROOT) -> subprocess.CompletedProcess:
    return run_baornn(*args, cwd=cwd)  # from the checkout: the README's relative paths


def test_readme_command_runs_the_example_and_report_reads_its_log(tmp_path: Path) -> None:
    """The README's 'Writing a controller' command runs the example; the log records the
    plugin as the controller, so `baornn report` names it; the same seed gives a run
    different from BAORNN's (the plugin, not the default, ran)."""
    readme = (ROOT / "README.md").read_text()
    section = readme.split("## Writing a controller", 1)[1].split("\n## ", 1)[0]
    command = f"baornn run --traj circle --controller {EXAMPLE}"
    assert command in section
    out, ref = tmp_path / "greedy.mcap", tmp_path / "baornn.mcap"
    short = ["--duration", "0.2", "--quiet"]
    proc = baornn(*command.split()[1:], *short, "--out", str(out))
    assert proc.returncode == 0, proc.stderr
    assert baornn("run", "--traj", "circle", *short, "--out", str(ref)).returncode == 0
    log = read_run(out)
    assert log.status == "complete" and log.meta["config"]["controller"] == EXAMPLE
    greedy_q = log.steps["q"].to_list()
    assert greedy_q != read_run(ref).steps["q"].to_list()
    assert greedy_q[-1] != greedy_q[0]  # it moved
    report = baornn("report", str(out), "--format", "csv")
    assert report.returncode == 0, report.stderr
    assert EXAMPLE in report.stdout


@pytest.mark.parametrize(
    ("files", "spec", "fragment"),
    [
        ({}, "missing.py:C", "missing.py: no such file"),
        ({"p.py": GOOD}, "p.py:Nope", "no class 'Nope' in p.py (controller classes there: Still)"),
        ({"p.py": GOOD + "\nX = 3\n"}, "p.py:X", "p.py:X: not a class"),
        ({"p.py": GOOD + "\nclass Y:\n    pass\n"}, "p.py:Y", "without step() and from_setup()"),
        ({"p.py": "import not_a_module_xyz\n"}, "p.py:C", "import failed: ModuleNotFoundError"),
        ({"p.py": "def broken(:\n"}, "p.py:C", "import failed: SyntaxError"),
        ({}, "not_a_module_xyz:C", "no module named 'not_a_module_xyz'"),
        ({}, "pid", "unknown 'pid' (allowed: baornn, jmpi, jmpi-nullspace, qp"),
    ],
)
def test_bad_controller_is_one_line_naming_the_option(
    tmp_path: Path, files: dict[str, str], spec: str, fragment: str
) -> None:
    """Each bad --controller is one line, exit 2, starting with the option, before any step."""
    for name, text in files.items():
        write_file(tmp_path, name, text)
    out = tmp_path / "x.mcap"
    line = one_line_error(
        baornn("run", "--traj", "circle", "--controller", spec, "--out", str(out), cwd=tmp_path)
    )
    assert line.startswith("error: command line: --controller: "), line
    assert fragment in line, line
    assert not out.exists()


def test_plugin_gains_are_checked_and_named(tmp_path: Path) -> None:
    """A plugin's gains dataclass is what --gain accepts; a bad gain names --gain."""
    write_file(tmp_path, "p.py", GOOD)
    args = ["run", "--traj", "circle", "--controller", "p.py:Still", "--duration", "0", "-q"]
    line = one_line_error(baornn(*args, "--gain", "K=1", "--out", "a.mcap", cwd=tmp_path))
    assert line.startswith("error: command line: --gain: K: unknown gain for controller")
    assert "(allowed: hold)" in line
    proc = baornn(*args, "--gain", "hold=2", "--out", "b.mcap", cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr


def test_importable_module_and_entry_point(tmp_path: Path, monkeypatch) -> None:
    """MODULE:CLASS imports a module on the path; an installed package's entry point in
    group baornn.controllers makes its name a --controller value like the built-ins."""
    write_file(tmp_path, "stillmod.py", GOOD)
    dist = tmp_path / "still_plugin-1.0.dist-info"
    dist.mkdir()
    (dist / "METADATA").write_text("Metadata-Version: 2.1\nName: still-plugin\nVersion: 1.0\n")
    (dist / "entry_points.txt").write_text(
        f"[{plugins.ENTRY_POINT_GROUP}]\nstill = stillmod:Still\n"
    )
    monkeypatch.syspath_prepend(str(tmp_path))
    assert resolve("stillmod:Still").gain_names == ("hold",)
    entry = resolve("still")
    assert entry.summary == "Never moves." and entry.gain_names == ("hold",)
    assert plugins.installed() == {"still": "stillmod:Still"}
    with pytest.raises(ConfigError, match=r"installed plugins \(still\)"):
        resolve("stil")
    assert "still" not in CONTROLLERS  # the table lists the built-ins only


def test_sweep_runs_a_plugin(tmp_path: Path) -> None:
    """A sweep may vary the controller over a built-in and a plugin file (relative to the
    sweep file); the plugin's runs are named by its class."""
    write_file(tmp_path, "still.py", GOOD)
    doc = {
        "out": "out",
        "base": {"traj": "circle", "duration": 0.05},
        "grid": {"controller": ["baornn", "still.py:Still"]},
    }
    sweep = write_file(tmp_path, "s.yaml", yaml.safe_dump(doc))
    proc = baornn("sweep", str(sweep), "--workers", "0", "--quiet", cwd=ROOT)
    assert proc.returncode == 0, proc.stderr
    names = sorted(p.name for p in (tmp_path / "out").glob("*.mcap"))
    assert names == [
        "circle-Still-lambda0.005-dmin0.02-seed0.mcap",
        "circle-baornn-lambda0.005-dmin0.02-seed0.mcap",
    ]
    log = read_run(tmp_path / "out" / names[0])
    assert log.meta["config"]["controller"] == f"{tmp_path / 'still.py'}:Still"
    assert log.steps["accepted"].sum() == 0  # Still never moves
    argv = log.meta["command_line"]
    assert argv[:2] == ["baornn", "run"] and "--run" not in argv
    assert re.search(r"--controller \S+still\.py:Still", " ".join(argv))


def test_a_plugin_declares_the_baornn_parameters_it_reads(tmp_path: Path) -> None:
    """A plugin class with ``uses = ("Lambda",)`` ignores c1 and c2 (a sweep over c1 runs it
    once); one without ``uses`` is taken to read all three."""
    from baornn_cli.control.registry import resolve

    write_file(tmp_path, "p.py", GOOD + "\nclass Lam(Still):\n    uses = ('Lambda',)\n")
    assert resolve(f"{tmp_path / 'p.py'}:Lam").unused == {"c1", "c2"}
    assert resolve(f"{tmp_path / 'p.py'}:Still").unused == set()
