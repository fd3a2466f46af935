"""The documentation's generated tables, each a block between two markers in a page of ``docs/``.

A generated block reads ``<!-- NAME:start (...) -->``, the table, ``<!-- NAME:end -->``.
``python -m baornn_cli.cli.doc_tables`` rewrites every block from the code (``make
docs-tables``); ``--check`` only names the blocks that differ (exit 1). The tests check the
same, so a table never drifts from the code it describes:

- ``run-options`` in ``docs/options.md``: every ``baornn run`` option with its run-file key,
  help and default, from the same click parameters ``baornn run --help`` prints;
- ``json-keys`` in ``docs/reports.md``: the report's keys, from
  :data:`~baornn_cli.analysis.report_keys.JSON_KEYS`.
"""

from __future__ import annotations

import html
import sys
from collections.abc import Callable
from pathlib import Path

__all__ = ["BLOCKS", "options_markdown", "regenerate"]


def options_markdown() -> str:
    """The ``baornn run`` options as a Markdown table, in ``--help``'s order and words."""
    import typer
    import typer.main

    from baornn_cli.cli.app import app
    from baornn_cli.inputs.run_options import RUN_OPTIONS

    key_of_flag = {opt.flags[0]: opt.key for opt in RUN_OPTIONS}
    run = typer.main.get_command(app).commands["run"]  # type: ignore[attr-defined]
    ctx = typer.Context(run, info_name="run")
    rows = ["| option | run-file key | meaning [default] |", "|---|---|---|"]
    for param in run.params:
        record = param.get_help_record(ctx) if param.param_type_name == "option" else None
        if record is None:  # the context and hidden parameters
            continue
        flags, help_text = record[0], " ".join(record[1].split())
        key = next((key_of_flag[f] for f in param.opts if f in key_of_flag), "")
        # Escaped for Markdown tables: <traj> is text, and | a cell border (in code too on GitHub).
        code = html.escape(flags).replace("|", "&#124;")
        cells = [
            f"<code>{code}</code>",
            f"`{key}`" if key else "",
            html.escape(help_text, quote=False).replace("|", "\\|"),
        ]
        rows.append("| " + " | ".join(cells) + " |")
    return "\n".join(rows) + "\n"


def _json_keys() -> str:
    from baornn_cli.analysis.report_keys import json_keys_markdown

    return json_keys_markdown()


BLOCKS: dict[str, tuple[str, Callable[[], str]]] = {
    "run-options": ("docs/options.md", options_markdown),
    "json-keys": ("docs/reports.md", _json_keys),
}
"""Each generated block: its marker name -> (the page, relative to the repository; generator)."""


def _replace(text: str, name: str, table: str) -> str:
    """``text`` with the block ``name`` holding ``table`` (ValueError if a marker is missing)."""
    start = text.index(f"<!-- {name}:start")
    body = text.index("\n", start) + 1
    end = text.index(f"<!-- {name}:end -->", body)
    return text[:body] + table.strip("\n") + "\n" + text[end:]


def regenerate(root: Path, check: bool = False) -> list[str]:
    """Rewrite (or with ``check``, only compare) every generated block under ``root``.

    Returns:
        The names of the blocks that differed from their generator.
    """
    stale = []
    for name, (page, generate) in BLOCKS.items():
        path = root / page
        text = path.read_text(encoding="utf-8")
        new = _replace(text, name, generate())
        if new != text:
            stale.append(name)
            if not check:
                path.write_text(new, encoding="utf-8")
    return stale


if __name__ == "__main__":
    ROOT = Path(__file__).resolve().parents[2]
    check = "--check" in sys.argv[1:]
    stale = regenerate(ROOT, check=check)
    for name in stale:
        page = BLOCKS[name][0]
        print(f"{page}: {name} {'differs from the code' if check else 'rewritten'}")
    sys.exit(1 if check and stale else 0)
