"""Figure style: sizes, fonts, colours, panel titles and the output checks of ``baornn plot``."""

from __future__ import annotations

from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from baornn_cli.errors import ConfigError, OutputExistsError

if TYPE_CHECKING:
    pass


PANEL_TITLES = (
    "(a) link trajectories, 3-D",
    "(a′) top view (x–y)",
    "(b) end-effector position",
    "(c) joint angles",
    "(d) tracking error",
    "(e) min. link–obstacle distance",
    "(f) peak joint speed / velocity limit",
)
"""Axes titles of the figure, in axes order (tests and users can find panels by them).
Panel (c) reads "(c) joint positions" when the robot has prismatic joints; figures
narrower than :data:`COMPACT_WIDTH_IN` use :data:`SHORT_TITLES`."""
SHORT_TITLES = (
    "(a) 3-D",
    "(a′) top view",
    "(b) position",
    "(c) joints",
    "(d) error",
    "(e) distance",
    "(f) speed",
)
"""Panel titles of compact figures (same letters as :data:`PANEL_TITLES`)."""

FIGSIZE_IN = (18.0, 10.0)
"""Default figure size [in] (1800×1000 px at the default dpi: a screen figure)."""
DPI = 100.0
"""Default resolution at the default size [dots per inch]."""
DPI_WITH_SIZE = 300.0
"""Default resolution when a size is given (print)."""
SIZE_RANGE_IN = ((3.0, 40.0), (2.0, 30.0))
"""Allowed (min, max) figure width and height [in]."""
DPI_RANGE = (50.0, 1200.0)
"""Allowed resolution [dpi]."""
MAX_MEGAPIXELS = 200.0
"""Largest raster allowed (width × height × dpi²) [million pixels]."""
FORMATS = (".png", ".pdf", ".svg")
"""Output formats (by file suffix; matplotlib writes each natively)."""
MIN_FONT_PT = 7.0
"""Smallest font in any figure [pt] (readable in print at the figure's size)."""
COMPACT_WIDTH_IN = 5.0
"""Figures narrower than this [in] are compact: short titles, fewer ticks, one legend
below the panels (and the runs' above), no title (the run parameters go in the caption)."""
COMPACT_HEIGHT_IN = 3.0
"""Figures lower than this [in] are compact too."""
LENGTH_UNIT = "mm"
"""The one length unit of every axis."""
_MM = 1e3  # metres -> LENGTH_UNIT

_RUN_COLORS = ("tab:purple", "tab:olive", "tab:brown", "tab:cyan", "tab:pink", "navy")
"""One colour per run in an overlay: none of the fixed colours (x, y, z blue, orange, green;
the end effector red; the reference, error norm and limits black or grey)."""
_XYZ_COLORS = ("tab:blue", "tab:orange", "tab:green")
_EE_COLOR = "tab:red"
_LIMIT_COLOR = "0.4"  # joint limits: grey dashed
_DMIN_COLOR = "k"  # d_min: black, one dash pattern per distinct value
_DMIN_DASHES: tuple[Any, ...] = ("--", ":", "-.", (0, (6, 2, 1, 2, 1, 2)))
_COLLISION_COLOR = "crimson"


@dataclass(frozen=True, slots=True)
class FigStyle:
    """Sizes of one figure, derived from its physical size.

    Attributes:
        size: Figure width and height [in].
        dpi: Resolution [dots per inch].
        font: Titles and axis labels [pt].
        small: Tick labels, legends [pt] (never below :data:`MIN_FONT_PT`).
        lw: Data line width [pt].
        compact: Short titles and fewer ticks (narrow figures).
    """

    size: tuple[float, float]
    dpi: float
    font: float
    small: float
    lw: float
    compact: bool


def figure_style(size: tuple[float, float] = FIGSIZE_IN, dpi: float = DPI) -> FigStyle:
    """Return the font and line sizes for a figure of ``size`` inches.

    Fonts grow with the size from 7 pt (one paper column, 3.5 in wide) through 8 pt (full
    width, 7.16 in) to 14 pt (the 18×10 in screen default), limited by the height too.
    """
    w, h = float(size[0]), float(size[1])
    font = float(np.clip(min(0.55 * w + 4.0, 1.6 * h + 2.0), MIN_FONT_PT, 14.0))
    small = max(MIN_FONT_PT, font - 1.0)
    return FigStyle(
        size=(w, h),
        dpi=float(dpi),
        font=font,
        small=small,
        lw=float(np.clip(font / 8.0, 0.8, 1.5)),
        compact=w < COMPACT_WIDTH_IN or h < COMPACT_HEIGHT_IN,
    )


@contextmanager
def _rc(st: FigStyle) -> Iterator[None]:
    """Apply the matplotlib settings of style ``st``: fonts, ticks, legends, vector text."""
    import matplotlib

    tick = 2.0 if st.compact else 3.0
    with matplotlib.rc_context(
        {
            "font.size": st.small,
            "axes.titlesize": st.font,
            "axes.labelsize": st.font if not st.compact else st.small,
            "xtick.labelsize": st.small,
            "ytick.labelsize": st.small,
            "legend.fontsize": st.small,
            "legend.title_fontsize": st.small,
            "figure.titlesize": st.font,
            "axes.titlepad": 0.5 * st.font,
            "axes.labelpad": 0.3 * st.font,
            "axes.linewidth": 0.6 * st.lw,
            "grid.linewidth": 0.5 * st.lw,
            "lines.linewidth": st.lw,
            "xtick.major.size": tick,
            "ytick.major.size": tick,
            "xtick.major.pad": 0.3 * st.font,
            "ytick.major.pad": 0.3 * st.font,
            "xtick.major.width": 0.6 * st.lw,
            "ytick.major.width": 0.6 * st.lw,
            "legend.borderpad": 0.3,
            "legend.labelspacing": 0.25,
            "legend.handlelength": 1.2 if st.compact else 1.6,
            "legend.handletextpad": 0.4,
            "legend.columnspacing": 1.0,
            "legend.borderaxespad": 0.3,
            "legend.framealpha": 0.9,
            "pdf.fonttype": 42,  # TrueType in PDFs (journals reject Type 3)
            "svg.fonttype": "none",  # SVG text stays text
        }
    ):
        yield


def parse_size(text: str) -> tuple[float, float]:
    """Parse ``--size W,H`` [in] and check it against :data:`SIZE_RANGE_IN`.

    Raises:
        ConfigError: Not two numbers, or out of range (one line naming ``--size``).
    """
    (wlo, whi), (hlo, hhi) = SIZE_RANGE_IN
    allowed = f"allowed: W,H in inches, {wlo:g} ≤ W ≤ {whi:g}, {hlo:g} ≤ H ≤ {hhi:g}"
    try:
        w, h = (float(v) for v in text.split(","))
    except ValueError:
        raise ConfigError(f"--size: {text!r} is not W,H ({allowed}, e.g. 7.16,4)") from None
    if not (wlo <= w <= whi and hlo <= h <= hhi):  # also rejects nan
        raise ConfigError(f"--size: {text} is out of range ({allowed})")
    return w, h


def check_dpi(dpi: float, size: tuple[float, float]) -> float:
    """Check ``--dpi`` against :data:`DPI_RANGE` and the raster it makes of ``size``.

    The raster may have at most :data:`MAX_MEGAPIXELS` million pixels.

    Raises:
        ConfigError: Out of range (one line naming ``--dpi``).
    """
    lo, hi = DPI_RANGE
    if not lo <= dpi <= hi:
        raise ConfigError(f"--dpi: {dpi:g} is out of range (allowed: {lo:g} to {hi:g})")
    mp = size[0] * size[1] * dpi**2 / 1e6
    if mp > MAX_MEGAPIXELS:
        raise ConfigError(
            f"--dpi: {dpi:g} at {size[0]:g}×{size[1]:g} in is {mp:.0f} megapixels"
            f" (allowed: at most {MAX_MEGAPIXELS:g}; lower --dpi or --size)"
        )
    return float(dpi)


def check_output(out: Path, force: bool) -> Path:
    """Check that ``out`` has a known figure suffix and may be written.

    Raises:
        ConfigError: Unknown suffix (one line naming ``--out`` and :data:`FORMATS`).
        OutputExistsError: ``out`` exists and not ``force``.
    """
    if out.suffix.lower() not in FORMATS:
        shown = repr(out.suffix) if out.suffix else "no suffix"
        allowed = ", ".join(FORMATS)
        raise ConfigError(f"--out: {out}: unknown figure format {shown} (allowed: {allowed})")
    if out.exists() and not force:
        raise OutputExistsError(f"{out}: file exists (allowed: a new path, or use --force)")
    return out


def _title(st: FigStyle, k: int, full: str | None = None) -> str:
    return SHORT_TITLES[k] if st.compact else (full or PANEL_TITLES[k])


def _shades(n: int) -> list[Any]:
    """``n`` colours from base to tip (viridis without its light yellow end)."""
    from matplotlib import colormaps

    cmap = colormaps["viridis"]
    return [cmap(0.85 * k / max(1, n - 1)) for k in range(n)]


def _ticks(ax: Any, st: FigStyle, *axes: str, n: int | None = None) -> None:
    from matplotlib.ticker import MaxNLocator

    n = n or (3 if st.compact else 5)
    for name in axes:
        getattr(ax, f"{name}axis").set_major_locator(MaxNLocator(n, steps=[1, 2, 2.5, 5, 10]))


Legend = tuple[list[Any], list[str]]
"""Legend handles and labels."""
