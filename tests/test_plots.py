"""Figures and the /tf + scene reader, on logs written by the real Recorder."""

from __future__ import annotations

import dataclasses
import subprocess
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from conftest import baornn, one_line_error
from matplotlib.colors import to_hex, to_rgb
from synthetic_run import write_run

from baornn_cli.analysis import plots
from baornn_cli.errors import ConfigError, OutputExistsError, RunLogError
from baornn_cli.runlog.frames import read_frames
from baornn_cli.runlog.reader import read_run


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


def _legend(owner: Any) -> list[str]:
    """The texts of the legend of an axes, or of every legend of a figure."""
    legends = owner.legends if hasattr(owner, "legends") else [owner.get_legend()]
    return [t.get_text() for leg in legends if leg is not None for t in leg.get_texts()]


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
    assert any("min" in t and "20 mm" in t for t in _legend(e_ax))
    c_ax = fig.axes[3]
    assert "limits not" not in c_ax.get_title()


def test_overlay_names_what_differs(runs: tuple[list[Path], dict], tmp_path: Path) -> None:
    """Two runs: (d) and (e) hold one curve per run in the run's colour, and the figure
    legend labels each colour by the parameters that differ (Lambda, seed); the default
    output is next to the first log."""
    paths, _ = runs
    logs = [read_run(p) for p in paths[:2]]
    labels, shared = plots.overlay_labels(logs, ["big", "small"])
    assert labels == ["big: Λ=0.005, seed 0", "small: Λ=0.0005, seed 1"]
    assert "Λ" not in shared and "d_min=20 mm" in shared
    fig = plots.figure_runs(logs, labels)
    assert set(labels) <= set(_legend(fig))
    handles = {
        t.get_text(): h
        for leg in fig.legends
        for t, h in zip(leg.get_texts(), leg.legend_handles, strict=True)
    }
    colors = [to_hex(handles[lab].get_color()) for lab in labels]
    assert len(set(colors)) == 2
    for ax in (fig.axes[4], fig.axes[5]):
        drawn = {to_hex(line.get_color()) for line in ax.get_lines() if len(line.get_xdata()) > 2}
        assert set(colors) <= drawn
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


PAPER_FULL = (7.16, 4.0)  # two-column paper, full width [in]
PAPER_COLUMN = (3.5, 2.6)  # one column


def _figure(paths: list[Path], **kw: Any) -> Any:
    logs = [read_run(p) for p in paths]
    frames = read_frames(paths[0], logs[0].meta["t0_ns"])
    labels, _ = plots.overlay_labels(logs, [p.stem for p in paths])
    return plots.figure_runs(logs, labels, frames, **kw)


def _is_grey(color: Any) -> bool:
    r, g, b = to_rgb(color)
    return max(r, g, b) - min(r, g, b) < 1e-6


@pytest.mark.parametrize("size", [plots.FIGSIZE_IN, PAPER_FULL, PAPER_COLUMN])
def test_panel_labels_are_distinct(runs: tuple[list[Path], dict], size: tuple) -> None:
    """Every panel has its own label: the 3-D view is (a), its top view (a′), then (b)–(e)
    as in the paper, at every size (compact figures shorten the text, not the letter)."""
    paths, _ = runs
    titles = _titles(_figure(paths[:1], size=size))
    assert len(set(titles)) == 6
    assert [t.split(" ")[0] for t in titles] == ["(a)", "(a′)", "(b)", "(c)", "(d)", "(e)"]


@pytest.fixture(scope="module")
def mixed_run(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A real run of tests/data/mixed.urdf (revolute j1, prismatic j2, continuous j3)."""
    from conftest import short_experiment

    from baornn_cli.sim.runner import record_run

    data = Path(__file__).parent / "data"
    out = tmp_path_factory.mktemp("mixed") / "mixed.mcap"
    exp = short_experiment(urdf=data / "mixed.urdf", scene=data / "empty_scene.yaml")
    record_run(exp, out, command_line=["test"])
    return out


def test_prismatic_joint_on_its_own_axis_in_mm(mixed_run: Path) -> None:
    """Panel (c) of a robot with a prismatic joint: the log records the joint types; the
    revolute/continuous joints are on an axis in rad, the prismatic joint on a second axis
    in mm (its curve = q·1000), and no axis holding it is labelled in rad. A log without
    joint types says "rad or m" instead of guessing."""
    log = read_run(mixed_run)
    assert log.meta["joint_types"] == ["revolute", "prismatic", "continuous"]
    fig = plots.figure_runs([log], ["mixed"])
    c_ax, twin = fig.axes[3], fig.axes[6]
    assert c_ax.get_title() == "(c) joint positions"
    assert c_ax.get_ylabel().endswith("[rad]") and "prismatic" not in c_ax.get_ylabel()
    assert twin.get_ylabel() == "prismatic [mm]"
    q = np.array(log.steps["q"].to_list())  # the reader's rows, not the plotting code's
    (j2,) = [line for line in twin.get_lines() if line.get_label().startswith("j2")]
    np.testing.assert_allclose(j2.get_ydata(), q[:, 1] * 1e3)
    assert not any(line.get_label().startswith("j2") for line in c_ax.get_lines())
    legend = _legend(c_ax)
    assert "j2 [mm]" in legend
    assert any(x.startswith("limits [mm]") for x in legend)
    assert any(x.startswith("limits [rad]") for x in legend)
    old = dataclasses.replace(log, meta={k: v for k, v in log.meta.items() if k != "joint_types"})
    assert plots.figure_runs([old], ["old"]).axes[3].get_ylabel() == "joint position [rad or m]"


def test_one_length_unit_mm(runs: tuple[list[Path], dict]) -> None:
    """Every length in the figure is in mm: the 3-D and top views, positions, errors and
    distances (axis labels say [mm], never [m]; the data are scaled by 1000); the only
    other units are s and rad."""
    import re

    paths, a = runs
    for fig in (_figure(paths[:1]), _figure(paths[:2], size=PAPER_COLUMN)):
        labels = [ax.get_xlabel() for ax in fig.axes] + [ax.get_ylabel() for ax in fig.axes]
        labels += [ax.get_zlabel() for ax in fig.axes if hasattr(ax, "get_zlabel")]
        units = {u for text in labels for u in re.findall(r"\[([^\]]*)\]", text)}
        assert units == {"mm", "s", "rad"}, units
    # expected: the arrays the synthetic run's messages were built from, in mm
    fig = _figure(paths[:1])
    (dist,) = [line for line in fig.axes[5].get_lines() if line.get_label() == "min distance"]
    np.testing.assert_allclose(dist.get_ydata(), a["ld"].min(axis=1) * 1e3)
    z = max(fig.axes[2].get_lines(), key=lambda line: line.get_label() == "z")
    np.testing.assert_allclose(z.get_ydata(), a["x_ee"][:, 2] * 1e3)
    e = max(fig.axes[4].get_lines(), key=lambda line: line.get_label() == r"$\|e\|$")
    np.testing.assert_allclose(e.get_ydata(), np.maximum(a["error"] * 1e3, 0.01))  # log floor


def test_limit_lines_are_black_or_grey_runs_are_coloured(runs: tuple[list[Path], dict]) -> None:
    """In an overlay of runs with different d_min, each d_min is a black/grey line with its
    own dash pattern and label, never a run's colour; joint limits are grey dashed; every
    run's curve is solid in its own colour, none black or grey."""
    paths, _ = runs
    a, b = read_run(paths[0]), read_run(paths[1])
    b = dataclasses.replace(b, meta={**b.meta, "config": {**b.meta["config"], "dmin": 0.002}})
    fig = plots.figure_runs([a, b], ["a", "b"])
    e_ax = fig.axes[5]
    flat = [line for line in e_ax.get_lines() if len(line.get_ydata()) == 2]
    dmin = [line for line in flat if line.get_ydata()[0] in (20.0, 2.0)]
    assert len(dmin) == 2 and all(_is_grey(line.get_color()) for line in dmin)
    assert {line.get_linestyle() for line in dmin} == {"--", ":"}
    assert {"20 mm", "2 mm"} <= {t.split("= ")[-1] for t in _legend(e_ax)}
    curves = [
        line
        for ax in fig.axes[4:6]
        for line in ax.get_lines()
        if len(line.get_ydata()) > 2 and line.get_linestyle() != "None"  # not the markers
    ]
    assert len(curves) == 4 and all(line.get_linestyle() == "-" for line in curves)
    assert not any(_is_grey(line.get_color()) for line in curves)
    assert len({to_hex(line.get_color()) for line in curves}) == 2
    c_ax = fig.axes[3]
    limits = [line for line in c_ax.get_lines() if len(line.get_ydata()) == 2]
    assert limits and all(_is_grey(x.get_color()) and x.get_linestyle() == "--" for x in limits)
    joints = [line for line in c_ax.get_lines() if len(line.get_ydata()) > 2]
    assert len(joints) == 7 and not any(_is_grey(line.get_color()) for line in joints)


@pytest.mark.parametrize(
    ("size", "dpi", "pixels"),
    [
        (PAPER_FULL, 300.0, (1200, 2148)),
        (PAPER_COLUMN, None, (780, 1050)),
        (None, 150.0, (1500, 2700)),
    ],
)
def test_size_and_dpi_set_pixels_and_fonts_stay_readable(
    runs: tuple[list[Path], dict], tmp_path: Path, size: Any, dpi: Any, pixels: tuple
) -> None:
    """--size W,H [in] and --dpi give a W·dpi × H·dpi image (300 dpi by default with a
    size; 18×10 in without), and every text of the figure is at least 7 pt at that size,
    even drawn later outside the module's style settings."""
    from matplotlib.image import imread
    from matplotlib.text import Text

    paths, _ = runs
    out = plots.plot_runs(paths[:2], tmp_path / "f.png", size=size, dpi=dpi)
    assert imread(out).shape[:2] == pixels
    fig = _figure(paths[:2], size=size or plots.FIGSIZE_IN)
    fig.draw_without_rendering()
    texts = [t for t in fig.findobj(Text) if t.get_visible() and t.get_text().strip()]
    assert len(texts) > 40
    assert min(t.get_fontsize() for t in texts) >= plots.MIN_FONT_PT


@pytest.mark.parametrize("size", [plots.FIGSIZE_IN, PAPER_FULL])
def test_panel_legends_cover_no_data(runs: tuple[list[Path], dict], size: tuple) -> None:
    """No panel legend lies over a data point of its panel: the y range leaves room
    above the data under the legend (compact figures have one legend outside)."""
    paths, _ = runs
    for fig in (_figure(paths[:1], size=size), _figure(paths[:2], size=size)):
        fig.draw_without_rendering()
        renderer = fig.canvas.get_renderer()
        placed = 0
        for ax in fig.axes[2:6]:
            leg = ax.get_legend()
            if leg is None:
                continue
            placed += 1
            box = leg.get_window_extent(renderer)
            for line in ax.get_lines():
                xy = line.get_transform().transform(np.asarray(line.get_xydata(), float))
                inside = (
                    (xy[:, 0] > box.x0)
                    & (xy[:, 0] < box.x1)
                    & (xy[:, 1] > box.y0)
                    & (xy[:, 1] < box.y1)
                )
                assert not inside.any(), (ax.get_title(), line.get_label())
        assert placed >= 2


@pytest.mark.parametrize("text", ["abc", "7", "7,4,3", "1,2", "7,nan", "7,-4", "100,4", "7,inf"])
def test_bad_size_is_a_one_line_error(text: str) -> None:
    """A --size that is not two numbers in range is an error naming --size and the
    allowed range."""
    with pytest.raises(ConfigError, match=r"^--size: .*\(allowed: W,H in inches, 3 ≤ W ≤ 40"):
        plots.parse_size(text)


def _cli(*args: str) -> subprocess.CompletedProcess:
    return baornn("plot", *args)


def test_cli_bad_size_dpi_and_suffix(runs: tuple[list[Path], dict], tmp_path: Path) -> None:
    """`baornn plot` with a bad --size, --dpi or output suffix exits 2 with one line
    naming the option and what is allowed, and writes nothing."""
    paths, _ = runs
    out = tmp_path / "f.png"
    line = one_line_error(_cli(str(paths[0]), "-o", str(out), "--size", "2,1"))
    assert line.startswith("error: --size: 2,1 is out of range") and "3 ≤ W ≤ 40" in line
    line = one_line_error(_cli(str(paths[0]), "-o", str(out), "--dpi", "5000"))
    assert "--dpi: 5000 is out of range (allowed: 50 to 1200)" in line
    line = one_line_error(_cli(str(paths[0]), "-o", str(tmp_path / "f.jpg")))
    assert "--out" in line and "'.jpg'" in line and ".png, .pdf, .svg" in line
    assert list(tmp_path.iterdir()) == []


def test_pdf_and_svg_outputs(runs: tuple[list[Path], dict], tmp_path: Path) -> None:
    """A .pdf or .svg output is written in that format (matplotlib picks it from the
    suffix; fonts embedded as TrueType, SVG text kept as text); other suffixes are refused
    before anything is written."""
    paths, _ = runs
    pdf = plots.plot_runs(paths[:2], tmp_path / "f.pdf", size=PAPER_FULL)
    assert pdf.read_bytes()[:5] == b"%PDF-" and b"/Type3" not in pdf.read_bytes()
    svg = plots.plot_runs(paths[:1], tmp_path / "f.SVG", size=PAPER_COLUMN)
    text = svg.read_text()
    assert "<svg" in text and "(a′) top view" in text
    with pytest.raises(ConfigError, match=r"^--out: .*'\.tiff' \(allowed: \.png, \.pdf, \.svg\)"):
        plots.plot_runs(paths[:1], tmp_path / "f.tiff")
    assert not (tmp_path / "f.tiff").exists()


def test_existing_output_needs_force(runs: tuple[list[Path], dict], tmp_path: Path) -> None:
    """Like `run`, `plot` does not overwrite an existing file without --force: exit 2, one
    line naming the file and saying "use --force", the file untouched; --force
    overwrites it."""
    paths, _ = runs
    out = tmp_path / "f.png"
    out.write_bytes(b"keep")
    with pytest.raises(OutputExistsError, match="use --force"):
        plots.plot_runs(paths[:1], out)
    line = one_line_error(_cli(str(paths[0]), "-o", str(out)))
    assert str(out) in line and "use --force" in line
    assert out.read_bytes() == b"keep"
    proc = _cli(str(paths[0]), "-o", str(out), "--force", "--size", "3.5,2.6", "--dpi", "100")
    assert proc.returncode == 0, proc.stderr
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


@dataclasses.dataclass
class _Log:
    """A stand-in run log: the step columns the panels read, and metadata."""

    steps: Any
    meta: dict
    result: Any = None
    status: str = "complete"


def _ur5_like_log(settled_mm: float, seed: int) -> _Log:
    """Six joints within ±1.6 rad and limits at ±2π (a UR5's); an error falling from 400 mm
    to noise of ``settled_mm`` RMS after t = 2 s."""
    import polars as pl

    rng = np.random.default_rng(seed)
    t = np.arange(4001) * 1e-3
    q = np.stack([1.6 * np.sin(t / 4 + j) * (j + 1) / 6 for j in range(6)], axis=1)
    e = np.where(t < 2, 400 * np.exp(-3 * t), np.abs(rng.normal(0, settled_mm, t.size)))
    names = ["shoulder_pan_joint", "shoulder_lift_joint", "elbow_joint"]
    names += ["wrist_1_joint", "wrist_2_joint", "wrist_3_joint"]
    meta = {"joint_names": names, "joint_types": ["revolute"] * 6,
            "joint_lower": [-2 * np.pi] * 6, "joint_upper": [2 * np.pi] * 6}  # fmt: skip
    x = np.zeros((t.size, 3))
    steps = pl.DataFrame({"t": t, "q": q.tolist(), "error": e / 1e3,
                          "x_ref": x.tolist(), "x_ee": x.tolist()})  # fmt: skip
    return _Log(steps, meta)


def test_joint_panel_keeps_to_the_data_and_far_limits_are_named() -> None:
    """Joints within ±1.6 rad and limits at ±2π: the y range is the data's with 5 % margins
    (the limits are far: more than half the data's range away), the legend says the limits
    are off the axis, and the common ``_joint`` suffix goes to the legend title."""
    from matplotlib.figure import Figure

    log = _ur5_like_log(1.0, 0)
    ax = Figure().add_subplot()
    st = plots.figure_style((7.16, 4.0), 300.0)
    _, title, _, labels = plots.timeplots._panel_c(ax, log, st)
    q = np.array(log.steps["q"].to_list())
    span = q.max() - q.min()
    lo, hi = ax.get_ylim()
    assert lo == pytest.approx(q.min() - 0.05 * span) and hi == pytest.approx(q.max() + 0.05 * span)
    assert title == "joint" and labels[0] == "shoulder_pan" and labels[5] == "wrist_3"
    assert "joint limits (off the axis)" in ax.get_legend_handles_labels()[1]
    # a limit near the data (within half its range) is kept on the axis
    assert plots.timeplots.joint_ylim(q, [-2.0, 2 * np.pi], 1.0)[0] < -2.0


def test_error_panel_tells_settled_errors_apart_on_a_log_axis() -> None:
    """Two runs settling at 1.1 mm and 0.23 mm RMS: panel (d) is a log axis whose floor is
    0.01 mm and whose range spans both, so the two settled bands are a decade of the axis
    apart from each other in height (on the old symlog axis both lay in its bottom sliver)."""
    from matplotlib.figure import Figure

    logs = [_ur5_like_log(1.1, 1), _ur5_like_log(0.23, 2)]
    ax = Figure().add_subplot()
    plots.timeplots._panel_d(ax, logs, plots.figure_style((7.16, 4.0), 300.0))
    assert ax.get_yscale() == "log"
    lo, hi = ax.get_ylim()
    assert lo == pytest.approx(0.01) and hi == pytest.approx(1.5 * 400)
    to_axes = ax.transLimits.transform  # data -> axes fraction (log applied first)
    y = [ax.transScale.transform([[0, v]])[0, 1] for v in (0.23, 1.1)]
    h = [to_axes([[0, v]])[0, 1] for v in y]
    assert h[1] - h[0] > 0.1  # 0.23 vs 1.1 mm: more than a tenth of the panel apart
    assert 0.25 < h[0] < h[1] < 0.6  # and well above the floor and below the approach
