"""Paper-style figures (Fig. 4/5 of Khan et al. 2020) from run logs, with matplotlib.

One figure per call, six panels labelled as in the paper: (a) link-origin trajectories in
3-D with the reference path and the obstacles and (a′) their top view (x–y); (b)
end-effector x, y, z against time; (c) joint positions with their limits; (d) tracking
error; (e) minimum link–obstacle distance with ``d_min`` (and each obstacle's distance
when there are several). Obstacles are the ones the run metadata names; a moving one is
drawn at its start (faint) and end (solid) with its path. With several runs, (d) and (e)
overlay all of them (as the paper compares two Lambda values); the other panels show the
first run.

Conventions, the same in every figure: every length is in millimetres (positions, errors,
distances, prismatic joints); revolute joints are in radians (prismatic joints get a
second y axis in mm); data are solid lines (one colour per run in an overlay), limits are
grey or black dashed lines (joint limits, ``d_min``), the reference is a black dashed
line. Fonts are sized for the figure's physical size (at least 7 pt, readable when
printed at that size, e.g. ``--size 3.5,2.6`` for one column of a two-column paper,
``--size 7.16,4`` for the full width); legends are placed where they cover no data.
matplotlib is imported inside the functions and only bare ``Figure`` objects (no pyplot)
are used: nothing opens a display.

Modules: :mod:`.style` (sizes, fonts, colours, titles, option checks), :mod:`.series`
(decimated time series, run labels), :mod:`.obstacles` (the obstacles of a log by name),
:mod:`.space` (panels (a), (a′)), :mod:`.timeplots` (panels (b)–(e)), :mod:`.legends`
(legends that cover no data), :mod:`.figure` (the figure and ``baornn plot``).
"""

from baornn_cli.analysis.plots.figure import figure_runs, plot_runs
from baornn_cli.analysis.plots.series import _arr as _arr
from baornn_cli.analysis.plots.series import envelope, overlay_labels, run_label
from baornn_cli.analysis.plots.style import (
    COMPACT_HEIGHT_IN,
    COMPACT_WIDTH_IN,
    DPI,
    DPI_RANGE,
    DPI_WITH_SIZE,
    FIGSIZE_IN,
    FORMATS,
    LENGTH_UNIT,
    MAX_MEGAPIXELS,
    MIN_FONT_PT,
    PANEL_TITLES,
    SHORT_TITLES,
    SIZE_RANGE_IN,
    FigStyle,
    check_dpi,
    check_output,
    figure_style,
    parse_size,
)
from baornn_cli.analysis.plots.timeplots import joint_types

__all__ = [
    "COMPACT_HEIGHT_IN",
    "COMPACT_WIDTH_IN",
    "DPI",
    "DPI_RANGE",
    "DPI_WITH_SIZE",
    "FIGSIZE_IN",
    "FORMATS",
    "LENGTH_UNIT",
    "MAX_MEGAPIXELS",
    "MIN_FONT_PT",
    "PANEL_TITLES",
    "SHORT_TITLES",
    "SIZE_RANGE_IN",
    "FigStyle",
    "check_dpi",
    "check_output",
    "envelope",
    "figure_runs",
    "figure_style",
    "joint_types",
    "overlay_labels",
    "parse_size",
    "plot_runs",
    "run_label",
]
