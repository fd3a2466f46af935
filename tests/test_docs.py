"""The documentation site's sources: generated tables current, every page in the navigation,
and the offline check of a built site able to fail.

The strict build itself (``make docs``: a broken link, a missing or an omitted page fails it)
runs in CI after ``make test``; these tests need no docs dependencies.
"""

from __future__ import annotations

import importlib.util
import re
import shutil
from pathlib import Path

import yaml

from baornn_cli.cli.doc_tables import BLOCKS, options_markdown, regenerate
from baornn_cli.inputs.config import RUN_KEYS
from baornn_cli.inputs.run_options import RUN_OPTIONS

ROOT = Path(__file__).resolve().parents[1]
DOCS = ROOT / "docs"


def _check_site():
    spec = importlib.util.spec_from_file_location("check_site", ROOT / "scripts" / "check_site.py")
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_generated_tables_are_current() -> None:
    """Every generated block of docs/ equals what its generator makes now (else: make
    docs-tables)."""
    assert regenerate(ROOT, check=True) == []


def test_a_stale_table_is_found_and_rewritten(tmp_path: Path) -> None:
    """A block that differs from the code is named by the check and rewritten by regenerate;
    the text around it stays."""
    for page, _ in BLOCKS.values():
        (tmp_path / page).parent.mkdir(parents=True, exist_ok=True)
        shutil.copy(ROOT / page, tmp_path / page)
    options = tmp_path / "docs" / "options.md"
    before = options.read_text()
    options.write_text(before.replace("<code>--seed N</code>", "<code>--seed S</code>"))
    assert regenerate(tmp_path, check=True) == ["run-options"]
    assert regenerate(tmp_path) == ["run-options"]
    assert options.read_text() == before and regenerate(tmp_path, check=True) == []


def test_the_options_table_has_every_run_option_and_its_key() -> None:
    """One row per run option, in the table's order, with its run-file key, then --config,
    --force and --quiet; defaults as --help shows them."""
    rows = [line for line in options_markdown().splitlines() if line.startswith("| <code>-")]
    keys = [re.findall(r"`([^`]+)`", row.split(" | ")[1]) for row in rows]
    assert [k[0] for k in keys if k] == list(RUN_KEYS) == [o.key for o in RUN_OPTIONS]
    flags = [row.split("<code>")[1].split("</code>")[0] for row in rows]
    assert flags[-3:] == ["--config FILE", "--force", "-q, --quiet"]
    lam = next(row for row in rows if row.startswith("| <code>--lambda L</code> |"))
    assert lam.endswith("[default: 0.005] |")
    assert "| <code>--engine coal&#124;fcl</code> |" in options_markdown()  # | is no border


def test_every_page_is_in_the_navigation_and_every_nav_entry_is_a_page() -> None:
    """docs/*.md and the pages of mkdocs.yml's nav are the same set (the strict build also
    refuses both kinds of mismatch)."""

    def pages(node) -> list[str]:
        if isinstance(node, str):
            return [node]
        if isinstance(node, dict):
            return [p for v in node.values() for p in pages(v)]
        return [p for v in node for p in pages(v)]

    config = yaml.safe_load((ROOT / "mkdocs.yml").read_text())
    nav = pages(config["nav"])
    assert len(nav) == len(set(nav))
    assert sorted(nav) == sorted(p.name for p in DOCS.glob("*.md"))
    assert config["theme"]["font"] is False  # no web fonts fetched when a page is viewed


def test_docs_pages_link_only_inside_the_repository() -> None:
    """No page links or loads anything by an absolute URL."""
    for page in DOCS.glob("*.md"):
        links = re.findall(r"\]\(([^)\s]+)\)", page.read_text())
        assert [link for link in links if re.match(r"[a-z]+:|//", link)] == [], page.name


def test_the_site_check_finds_what_a_browser_would_fetch(tmp_path: Path) -> None:
    """Scripts, style sheets, fonts and images from outside the site are found, and a Mermaid
    diagram (its script comes from a CDN); local files and clicked links pass."""
    check = _check_site()
    outside = (
        '<script src="https://cdn.example/x.js"></script>'
        "<link rel=stylesheet href='//fonts.example/css?family=Roboto'>"
        '<img alt="" src="http://img.example/a.png">'
        "<style>@font-face{src:url(https://fonts.example/r.woff2)}</style>"
        '<style>@import "https://x.example/y.css";</style>'
        '<div class="mermaid">graph LR</div>'
    )
    assert len(check.external_references(outside)) == 6
    local = (
        '<script src="assets/javascripts/bundle.js"></script><link href="assets/a.css" '
        'rel="stylesheet"><img src="circle.png"><a href="https://example.org/">a link</a>'
        "<style>.x{background:url(data:image/svg+xml;base64,AA==)}</style>"
    )
    assert check.external_references(local) == []
    (tmp_path / "index.html").write_text(local)
    (tmp_path / "assets").mkdir()
    (tmp_path / "assets" / "a.css").write_text("@import url('https://x.example/f.css');")
    assert check.check_site(tmp_path) == ["assets/a.css: https://x.example/f.css"]


def test_sphinx_roles_of_the_docstrings_render_as_plain_code() -> None:
    """``:class:`~a.b.C``` rendered by mkdocstrings reads ``C``, ``:func:`run``` reads ``run``;
    other code is left alone."""
    spec = importlib.util.spec_from_file_location("hooks", ROOT / "scripts" / "mkdocs_hooks.py")
    assert spec is not None and spec.loader is not None
    hooks = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(hooks)
    html = (
        "a :class:<code>~baornn_cli.api.RunOutcome</code>, :func:<code>run</code> <code>x:y</code>"
    )
    assert hooks.plain_roles(html) == "a <code>RunOutcome</code>, <code>run</code> <code>x:y</code>"
