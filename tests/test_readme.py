"""The README is a short front door whose every command runs as written and every link resolves.

Commands are the lines of its code blocks that start with ``baornn`` or ``make``, and its
inline code spans that do. A ``baornn`` line runs as written, in order (exit 0), as at the
root of a checkout: in a fresh directory that links the repository's input folders
(``trajectories/``, ``sweeps/``, ...), so what the commands write stays out of the checkout.
Keep them to seconds; a long one belongs on a page or in a ``make`` target. A bare
``baornn COMMAND`` span names a command (``baornn COMMAND --help``, exit 0). A ``make``
target is too slow to run here (``make paper``, ``make test`` itself), so its dry run
(``make -n``) must succeed: the target exists and its prerequisites can be made.
"""

from __future__ import annotations

import re
import shlex
import subprocess
from pathlib import Path

from test_cli import baornn

ROOT = Path(__file__).resolve().parents[1]
README = (ROOT / "README.md").read_text(encoding="utf-8")
MAX_LINES = 220  # "~200": the front door stays short; reference text goes to docs/
INPUTS = ("trajectories", "meshes", "sweeps", "experiments", "examples", "tests")


def _block_lines(text: str) -> list[str]:
    """The lines of the Markdown's indented code blocks, unindented (lists indent by 2)."""
    return [line[4:] for line in text.split("\n") if line.startswith("    ")]


def _commands(text: str) -> tuple[list[list[str]], list[list[str]]]:
    """The ``baornn`` and ``make`` command lines of the code blocks, as argument lists."""
    argvs = [shlex.split(line, comments=True) for line in _block_lines(text)]
    return [a for a in argvs if a[:1] == ["baornn"]], [a for a in argvs if a[:1] == ["make"]]


def _spans(text: str) -> list[str]:
    """The inline code spans outside code blocks that start with ``baornn`` or ``make``."""
    prose = "\n".join(line for line in text.split("\n") if not line.startswith("    "))
    spans = re.findall(r"`([^`\n]+)`", prose)
    return [s for s in spans if re.match(r"(baornn|make) ", s)]


def test_the_readme_is_short_and_keeps_the_set_up_commands() -> None:
    """At most ~200 lines, with the two set-up commands of a fresh machine as written."""
    assert len(README.splitlines()) <= MAX_LINES
    assert "    make demo  " in README and "    make test  " in README


def test_the_parsers_find_the_commands() -> None:
    """The tour's commands and the set-up targets are found (the tests below are not empty)."""
    runs, makes = _commands(README)
    assert ["baornn", "report", "runs/tour.mcap", "--format", "markdown"] in runs
    assert ["make", "demo"] in makes and ["make", "paper"] in makes
    assert "baornn run --help" in _spans(README)
    sample = "text\n\n    baornn run --x 1   # c\n    make a\n\n`make b` and `baornn plot`"
    assert _commands(sample) == ([["baornn", "run", "--x", "1"]], [["make", "a"]])
    assert _spans(sample) == ["make b", "baornn plot"]


def test_every_baornn_command_of_the_readme_runs_as_written(tmp_path: Path) -> None:
    """Each ``baornn`` line of the code blocks exits 0, in order, in one fresh directory that
    sees the input folders; inline spans with arguments run as written, bare command names
    have a ``--help``."""
    for name in INPUTS:
        (tmp_path / name).symlink_to(ROOT / name, target_is_directory=True)
    runs, _ = _commands(README)
    spans = [shlex.split(s) for s in _spans(README) if s.startswith("baornn ")]
    for argv in runs + [s for s in spans if len(s) > 2]:
        proc = baornn(*argv[1:], cwd=tmp_path, timeout=300)
        assert proc.returncode == 0, (argv, proc.stderr)
    for argv in [s for s in spans if len(s) == 2]:
        assert baornn(argv[1], "--help").returncode == 0, argv
    assert (tmp_path / "runs" / "tour.png").read_bytes().startswith(b"\x89PNG")


def test_every_make_target_of_the_readme_exists() -> None:
    """Each ``make`` line and span names a target whose dry run succeeds."""
    _, makes = _commands(README)
    spans = [shlex.split(s) for s in _spans(README) if s.startswith("make ")]
    for argv in makes + spans:
        proc = subprocess.run([*argv[:1], "-n", *argv[1:]], cwd=ROOT, capture_output=True,
                              text=True, timeout=60, check=False)  # fmt: skip
        assert proc.returncode == 0, (argv, proc.stderr)


def _anchors(page: Path) -> set[str]:
    """The heading anchors of a Markdown page, slugified as the site's table of contents does."""
    headings = re.findall(r"^#+ (.+)$", page.read_text(encoding="utf-8"), re.M)
    slugs = {re.sub(r"[^\w\s-]", "", h.replace("`", "")).strip().lower() for h in headings}
    return {re.sub(r"[-\s]+", "-", s) for s in slugs}


def test_every_link_of_the_readme_resolves() -> None:
    """Every relative link and image of the README names a file of the repository, and a
    ``#anchor`` a heading of that page; every page it links to is in the site's navigation."""
    links = re.findall(r"\]\(([^)\s]+)\)", README)
    assert len(links) > 20
    for link in links:
        assert not re.match(r"[a-z]+:", link), link  # no links outside the repository
        path, _, anchor = link.partition("#")
        assert (ROOT / path).is_file(), link
        if anchor:
            assert anchor in _anchors(ROOT / path), link
    nav = (ROOT / "mkdocs.yml").read_text(encoding="utf-8")
    for link in links:
        page = link.partition("#")[0]
        if page.startswith("docs/") and page.endswith(".md"):
            assert f": {page.removeprefix('docs/')}\n" in nav, page
