"""The whole figure (``figure_runs``) and the body of ``baornn plot`` (``plot_runs``)."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING

from baornn_cli.analysis.arm_metrics import task_count
from baornn_cli.analysis.plots.legends import (
    _place_legend,
    _strip,
    _suptitle,
)
from baornn_cli.analysis.plots.obstacles import ObstacleShape, read_obstacles
from baornn_cli.analysis.plots.orientation import has_orientation, panel_g
from baornn_cli.analysis.plots.series import (
    overlay_labels,
    run_label,
)
from baornn_cli.analysis.plots.space import (
    _panel_a,
)
from baornn_cli.analysis.plots.style import (
    _RUN_COLORS,
    DPI,
    DPI_WITH_SIZE,
    FIGSIZE_IN,
    FigStyle,
    Legend,
    _rc,
    check_dpi,
    check_output,
    figure_style,
    parse_size,
)
from baornn_cli.analysis.plots.tasks import panel_task
from baornn_cli.analysis.plots.timeplots import (
    _panel_b,
    _panel_c,
    _panel_d,
    _panel_e,
)
from baornn_cli.analysis.plots.velocity import panel_f
from baornn_cli.analysis.steps import RunLogLike

if TYPE_CHECKING:
    from matplotlib.figure import Figure

    from baornn_cli.runlog.frames import RunFrames


def figure_runs(
    logs: Sequence[RunLogLike],
    labels: Sequence[str],
    frames: RunFrames | None = None,
    size: tuple[float, float] = FIGSIZE_IN,
    dpi: float = DPI,
    obstacles: Sequence[ObstacleShape] | None = None,
) -> Figure:
    """Return the Fig. 4/5 figure for ``logs[0]``, overlaying every run in (d) and (e).

    Args:
        logs: Decoded run logs (at least one).
        labels: Legend label of each run.
        frames: Link frames and obstacle of ``logs[0]`` (None: panel (a) shows the
            end-effector path only).
        size: Figure width and height [in]; fonts and lines are sized for it.
        dpi: Resolution [dots per inch].
        obstacles: Obstacles of ``logs[0]`` by name (:func:`.obstacles.read_obstacles`);
            None: those of ``frames``.

    """
    st = figure_style(size, dpi)
    with _rc(st):
        return _figure(logs, labels, frames, st, obstacles)


def _figure(
    logs: Sequence[RunLogLike],
    labels: Sequence[str],
    frames: RunFrames | None,
    st: FigStyle,
    obstacles: Sequence[ObstacleShape] | None = None,
) -> Figure:
    # A bare Figure (no pyplot) renders with Agg and never touches the global backend.
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure
    from matplotlib.layout_engine import ConstrainedLayoutEngine
    from matplotlib.lines import Line2D

    pad = 1.0 / 72 * (4 if st.compact else 3)  # tick labels at the edges stay clear of it
    layout = ConstrainedLayoutEngine(w_pad=pad, h_pad=pad, wspace=0.03, hspace=0.02)
    n_tasks = task_count(logs[0])  # several: rows of error panels, three a row, one per task
    task_rows = -(-n_tasks // 3) if n_tasks > 1 else 0
    size = (st.size[0], st.size[1] * (2 + task_rows) / 2)
    fig = Figure(figsize=size, dpi=st.dpi, layout=layout)
    canvas = FigureCanvasAgg(fig)
    # (f) at the bottom, full width; beside it on the right, for an oriented run, (g): a row
    # more would leave the panels too short for their legends at paper sizes. A compact
    # (column-wide) figure keeps the paper's panels (a)-(e) only: a third row leaves them no
    # height there. Several tasks: their error panels in rows above (f).
    oriented = has_orientation(logs) and not st.compact
    heights = (1.0, 1.0, *(1.0,) * task_rows, *(() if st.compact else (0.5,)))
    grid = fig.add_gridspec(len(heights), 3, height_ratios=heights)
    last = len(heights) - 1
    ax3 = fig.add_subplot(grid[0, 0], projection="3d")
    axes = [ax3] + [fig.add_subplot(grid[(i - 1) // 3, (i - 1) % 3]) for i in range(2, 7)]
    for j in range(n_tasks if n_tasks > 1 else 0):
        panel_task(fig.add_subplot(grid[2 + j // 3, j % 3]), logs[0], j, st)
    if oriented:
        panel_g(fig.add_subplot(grid[last, 2]), logs, st)
    handles, names = _panel_a(ax3, axes[1], logs[0], frames, st, obstacles)
    xyz = _panel_b(axes[2], logs[0], st)
    c_axes, joint_title, joints, joint_order = _panel_c(axes[3], logs[0], st)
    _panel_d(axes[4], logs, st)
    _panel_e(axes[5], logs, st)
    if not st.compact:  # after (c)'s twin axis: the panels keep their index
        axes.append(fig.add_subplot(grid[last, :2] if oriented else grid[last, :]))
        panel_f(axes[6], logs[0], st, joint_order)
    if st.compact:  # no room in the panels: one legend for the figure
        for entries in (
            xyz,
            joints,
            *(a.get_legend_handles_labels() for a in c_axes),
            axes[5].get_legend_handles_labels(),
        ):
            handles += entries[0]
            names += entries[1]
    for a in fig.axes:  # ticks are made at draw time, maybe outside these settings
        a.tick_params(labelsize=st.small)
    runs: Legend = ([], [])
    if len(logs) > 1:
        for k, label in enumerate(labels):
            runs[0].append(Line2D([], [], color=_RUN_COLORS[k % len(_RUN_COLORS)], lw=1.5 * st.lw))
            runs[1].append(label)
    if not st.compact:  # narrow figures leave the parameters to the caption
        title = run_label(logs[0])
        if len(logs) > 1:
            shared = overlay_labels(logs, labels)[1]
            title = f"{shared} — (d), (e): {len(logs)} runs overlaid; (a)–(c): {labels[0]}"
        fig.suptitle(_suptitle(title, st))
    renderer = canvas.get_renderer()
    if st.compact:  # which colour is which run: on top, where a title would be
        _strip(fig, runs, "outside upper center", renderer)
        _strip(fig, (handles, names), "outside lower center", renderer)
    else:
        _strip(fig, (handles + runs[0], names + runs[1]), "outside lower center", renderer)
    if not st.compact:
        fig.draw_without_rendering()  # lay out, then place the panel legends
        _place_legend(axes[2], [axes[2]], renderer)
        rank = {text: k for k, text in enumerate(joint_order)}
        most = 1.25 if len(c_axes) == 1 else None  # a twin axis has its labels on the right
        limits = [hl for a in c_axes for hl in zip(*a.get_legend_handles_labels(), strict=True)
                  if hl[1] not in rank]  # fmt: skip
        fallback = (joints[0] + [h for h, _ in limits], joints[1] + [t for _, t in limits])
        _place_legend(axes[3], c_axes, renderer, joint_title, lambda x: rank.get(x, len(rank)),
                      most, fallback)  # fmt: skip
        fig.draw_without_rendering()  # a legend outside: the layout makes room for it
        _place_legend(axes[4], [axes[4]], renderer)
        _place_legend(axes[5], [axes[5]], renderer)
        _place_legend(axes[6], [axes[6]], renderer)
    return fig


def plot_runs(
    paths: Sequence[Path],
    out: Path | None = None,
    size: tuple[float, float] | None = None,
    dpi: float | None = None,
    force: bool = False,
) -> Path:
    """Read run logs and write their figure (the body of ``baornn plot``).

    Args:
        paths: One or more MCAP run logs; the first one fills panels (a)–(c).
        out: Output file, ``.png``, ``.pdf`` or ``.svg`` (:data:`FORMATS`; the suffix
            picks the format); None writes ``<first run>.png`` next to the first log.
        size: Figure width and height [in]; None: :data:`FIGSIZE_IN`.
        dpi: Resolution; None: :data:`DPI` at the default size, :data:`DPI_WITH_SIZE`
            with a ``size``.
        force: Overwrite an existing ``out``.

    Returns:
        The path written.

    Raises:
        ConfigError: Bad size, dpi or suffix (checked before anything is read).
        OutputExistsError: ``out`` exists and not ``force``.
        RunLogError: A file is not an MCAP run log.

    """
    from baornn_cli.runlog.frames import read_frames
    from baornn_cli.runlog.reader import read_run

    paths = [Path(p) for p in paths]
    out = Path(out) if out is not None else paths[0].with_suffix(".png")
    if size is None:
        size, default_dpi = FIGSIZE_IN, DPI
    else:
        size, default_dpi = parse_size(f"{size[0]},{size[1]}"), DPI_WITH_SIZE
    dpi = check_dpi(default_dpi if dpi is None else float(dpi), size)
    check_output(out, force)
    logs = [read_run(p) for p in paths]
    t0 = logs[0].meta.get("t0_ns")
    frames = read_frames(paths[0], int(t0) if t0 is not None else None)
    obstacles = read_obstacles(paths[0], logs[0].meta)
    labels, _ = overlay_labels(logs, [p.stem for p in paths])
    st = figure_style(size, dpi)
    with _rc(st):
        fig = _figure(logs, labels, frames, st, obstacles)
        out.parent.mkdir(parents=True, exist_ok=True)
        fig.savefig(out, dpi=dpi)
    return out
