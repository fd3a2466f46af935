"""The README's bring-your-own-robot walk-through works as written."""

from __future__ import annotations

import re
import shutil
import subprocess
import sys
from pathlib import Path

from conftest import baornn

ROOT = Path(__file__).resolve().parents[1]
DATA = ROOT / "tests" / "data"


def _walkthrough() -> tuple[dict[str, str], list[list[str]]]:
    """The section's files (by the name in their first comment) and its commands."""
    text = (ROOT / "README.md").read_text()
    section = text.split("<!-- walkthrough:start")[1].split("<!-- walkthrough:end -->")[0]
    blocks = re.findall(r"((?:\n {4}.*)+)", section)
    files, commands = {}, []
    for block in blocks:
        lines = [line[4:] for line in block.strip("\n").split("\n")]
        name = re.match(r"# (\S+): ", lines[0])
        if name:
            files[name.group(1)] = "\n".join(lines) + "\n"
        else:
            commands += [line.split()[1:] for line in lines if line.startswith("baornn ")]
    return files, commands


def test_readme_walkthrough_runs_as_written(tmp_path: Path) -> None:
    """Each command of the walk-through exits 0 in a directory holding its files; the arm
    gets its hand as end effector, 7 joints, converges, and the PDF is written."""
    files, commands = _walkthrough()
    assert set(files) == {"table.yaml", "circle.yaml"} and len(commands) == 4
    shutil.copy(DATA / "panda_like.urdf", tmp_path / "arm.urdf")
    shutil.copytree(DATA / "mypkg", tmp_path / "mypkg")
    for name, text in files.items():
        (tmp_path / name).write_text(text)
    outputs = []
    for argv in commands:
        proc = baornn(*argv, cwd=tmp_path)
        assert proc.returncode == 0, (argv, proc.stderr)
        outputs.append(proc.stdout)
    inspect, run, report, _ = outputs
    assert "panda_hand_tcp" in inspect and "panda_leftfinger" in inspect
    assert "7: panda_joint1" in run and "converged (3 mm)" in run and "at t = " in run
    assert "arm" in report
    assert (tmp_path / "runs" / "arm.pdf").read_bytes().startswith(b"%PDF")


def _python_api_example() -> str:
    """The README's "Python API" example, as written."""
    text = (ROOT / "README.md").read_text()
    block = text.split("<!-- python-api:start")[1].split("<!-- python-api:end -->")[0]
    lines = block.split("\n")[1:]  # after the marker's own line
    return "\n".join(line[4:] for line in lines) + "\n"


def test_readme_python_api_example_runs_as_written(tmp_path: Path) -> None:
    """The example runs in a fresh interpreter, and its first line prints what its comment
    says: the status, the step count and the log path."""
    code = _python_api_example()
    assert "baornn.run(" in code and "baornn.read_steps(" in code
    proc = subprocess.run([sys.executable, "-c", code], cwd=tmp_path, capture_output=True,
                          text=True, timeout=300, check=False)  # fmt: skip
    assert proc.returncode == 0, proc.stderr
    first = code.split("print(result.status, result.steps, result.path)  # ")[1].split("\n")[0]
    assert proc.stdout.splitlines()[0] == first
    assert (tmp_path / "runs" / "api.mcap").is_file()
    assert "min_distance" in proc.stdout
    assert proc.stdout.splitlines()[-1].startswith("7 flange 50.0 [")  # joints, ee, path [s]
