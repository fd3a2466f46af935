"""Figures and the /tf + scene reader, on logs written by the real Recorder."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from synthetic_run import write_run

from baornn_cli import plots
from baornn_cli.errors import RunLogError
from baornn_cli.runlog import read_run
from baornn_cli.runlog_frames import read_frames


@pytest.fixture(scope="module")
def runs(tmp_path_factory: pytest.TempPathFactory) -> tuple[list[Path], dict]:
    d = tmp_path_factory.mktemp("runs")
    a = write_run(d / "lam-big.mcap", n=2000, lam=0.005, flush_interval_s=0.0)
    write_run(d / "lam-small.mcap", n=2000, lam=0.0005, seed=1)
    write_run(d / "no-tf.mcap", n=500, frames=False)
    return [d / "lam-big.mcap", d / "lam-small.mcap", d / "no-tf.mcap"], a


def test_read_frames_matches_fk(runs: tuple[list[Path], dict]) -> None:
    """/tf gives every link frame at 50 Hz of sim time, at the poses the run wrote; the
    obstacle comes back as its 12 world-frame triangles."""
    paths, a = runs
    log = read_run(paths[0])
    fr = read_frames(paths[0], log.meta["t0_ns"])
    assert fr.frame_names == tuple(a["robot"].frame_names)
    np.testing.assert_allclose(fr.times, np.arange(len(fr.times)) * 0.02, atol=1e-9)
    assert len(fr.times) == 100
    k = np.rint(fr.times / 1e-3).astype(int)
    np.testing.assert_allclose(fr.positions, a["poses"][k, :, :3, 3], atol=1e-12)
    assert fr.obstacle_triangles.shape == (12, 3, 3)
    assert set(fr.obstacle_names) == {"obstacle/box"}
    v = fr.obstacle_triangles.reshape(-1, 3)
    np.testing.assert_allclose(v.min(axis=0), a["box"].min(axis=0))
    np.testing.assert_allclose(v.max(axis=0), a["box"].max(axis=0))


def test_read_frames_torn_and_missing(runs: tuple[list[Path], dict], tmp_path: Path) -> None:
    """A torn file yields the frames before the tear; a log without /tf yields none; a
    non-MCAP file is a RunLogError."""
    paths, _ = runs
    data = paths[0].read_bytes()
    cut = tmp_path / "cut.mcap"
    cut.write_bytes(data[: len(data) // 2 + 7])
    fr = read_frames(cut)
    assert fr.positions.shape[1:] == (9, 3) and 0 < len(fr.times) < 100
    none = read_frames(paths[2])
    assert none.positions.shape[0] == 0 and none.times.shape == (0,)
    bad = tmp_path / "x.mcap"
    bad.write_bytes(b"not an mcap file")
    with pytest.raises(RunLogError):
        read_frames(bad)


def _titles(fig: object) -> list[str]:
    return [ax.get_title() for ax in fig.axes]  # type: ignore[attr-defined]


def test_single_run_figure_has_paper_panels(runs: tuple[list[Path], dict], tmp_path: Path) -> None:
    """One run: a 1800×1000 PNG with the six Fig. 4/5 panels, labelled axes with units,
    and a title naming the run's parameters."""
    from matplotlib.image import imread

    paths, _ = runs
    out = plots.plot_runs([paths[0]], tmp_path / "fig" / "one.png")
    assert out == tmp_path / "fig" / "one.png" and out.stat().st_size > 50_000
    assert imread(out).shape[:2] == (1000, 1800)
    log = read_run(paths[0])
    fig = plots.figure_runs([log], ["lam-big"], read_frames(paths[0], log.meta["t0_ns"]))
    assert _titles(fig) == list(plots.PANEL_TITLES)
    for ax in fig.axes:
        assert "[" in ax.get_xlabel() and "[" in ax.get_ylabel()
    assert "Λ=0.005" in fig.get_suptitle() and "d_min=20 mm" in fig.get_suptitle()
    e_ax = fig.axes[5]
    assert any("d_min" in t.get_text() for t in e_ax.get_legend().get_texts())
    c_ax = fig.axes[3]
    assert "limits not" not in c_ax.get_title()


def test_overlay_names_what_differs(runs: tuple[list[Path], dict], tmp_path: Path) -> None:
    """Two runs: (d) and (e) hold one curve per run, labelled by the parameters that
    differ (Lambda, seed); the default output is next to the first log."""
    paths, _ = runs
    logs = [read_run(p) for p in paths[:2]]
    labels, shared = plots.overlay_labels(logs, ["big", "small"])
    assert labels == ["big: Λ=0.005, seed 0", "small: Λ=0.0005, seed 1"]
    assert "Λ" not in shared and "d_min=20 mm" in shared
    fig = plots.figure_runs(logs, labels)
    legend_d = [t.get_text() for t in fig.axes[4].get_legend().get_texts()]
    legend_e = [t.get_text() for t in fig.axes[5].get_legend().get_texts()]
    assert all(any(lab in t for t in legend_d) for lab in labels)
    assert set(labels) <= set(legend_e)
    out = plots.plot_runs(paths[:2])
    assert out == paths[0].with_suffix(".png") and out.exists()


def test_no_tf_falls_back_to_end_effector(runs: tuple[list[Path], dict], tmp_path: Path) -> None:
    """Without /tf panel (a) draws the end-effector path and says so; no joint limits in
    the metadata are noted in panel (c)'s title instead of failing."""
    paths, _ = runs
    log = read_run(paths[2])
    fig = plots.figure_runs([log], ["no-tf"], read_frames(paths[2]))
    texts = [t.get_text() for t in fig.axes[0].texts]
    assert any("end-effector path only" in t for t in texts)
    meta = {k: v for k, v in log.meta.items() if k not in ("joint_lower", "joint_upper")}
    stripped = type(log)(log.path, meta, log.result, log.status, log.steps)
    fig2 = plots.figure_runs([stripped], ["x"])
    assert "limits not in the log" in fig2.axes[3].get_title()
    out = tmp_path / "no-tf.png"
    fig2.savefig(out)
    assert out.stat().st_size > 10_000


def test_envelope_keeps_extremes() -> None:
    """Decimating a long series keeps its one-step minimum and maximum and time order."""
    t = np.arange(100_000) * 1e-3
    y = np.sin(t)
    y[12_345], y[77_777] = -5.0, 7.0
    te, ye = plots.envelope(t, y, bins=1000)
    assert len(te) == 2000 and np.all(np.diff(te) >= 0)
    assert ye.min() == -5.0 and ye.max() == 7.0
    short = np.arange(10.0)
    assert plots.envelope(short, short)[1] is short
