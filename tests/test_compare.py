"""Controller comparison table: grouping over seeds and the numbers it shows."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from synthetic_run import write_run

from baornn_cli.analysis.compare import comparison_markdown, comparison_table, write_comparison


@pytest.fixture(scope="module")
def runs(tmp_path_factory) -> tuple[list[Path], list[dict]]:
    d = tmp_path_factory.mktemp("cmp")
    paths, data = [], []
    for seed in (0, 1):
        p = d / f"synthetic-seed{seed}.mcap"
        data.append(write_run(p, n=1500, seed=seed, frames=False))
        paths.append(p)
    return paths, data


def test_seeds_of_one_configuration_form_one_row(runs):
    """Two seeds of the same (trajectory, controller) give one row with runs = 2 and their mean."""
    paths, data = runs
    table = comparison_table(paths)
    assert table.height == 1 and table["runs"][0] == 2
    mins = [d["ld"].min() for d in data]
    assert table["min_distance_m_mean"][0] == pytest.approx(np.mean(mins))
    assert table["collision_steps_mean"][0] == pytest.approx(30)  # 20 + 10 steps in contact
    # the error profile settles at the first time exp decay + ripple stays within 3 mm
    t, e = data[0]["t"], data[0]["error"]
    last_bad = np.nonzero(e > 0.003)[0][-1]
    assert table["t_converge_s_mean"][0] == pytest.approx(t[last_bad + 1], abs=1e-9)


def test_markdown_has_a_row_per_configuration(runs, tmp_path):
    """The Markdown table has the header, a separator and one row; the file is written."""
    paths, _ = runs
    md = comparison_markdown(comparison_table(paths))
    lines = md.strip().splitlines()
    assert len(lines) == 3 and lines[2].startswith("| synthetic | baornn | 2 |")
    out = tmp_path / "COMPARE.md"
    write_comparison(paths, out)
    assert "RMS error after convergence" in out.read_text()
