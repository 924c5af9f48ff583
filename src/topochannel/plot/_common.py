"""Shared pieces of the pictures: styles, figure creation on an Agg canvas, checked saving."""

from __future__ import annotations

import math
import numbers
import os
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from ..config import is_whole_number
from ..errors import TopochannelError

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.patches import Circle
    from numpy.typing import ArrayLike

__all__ = ["PlotError", "METHOD_STYLES", "KIND_COLOURS", "new_figure", "save_figure", "check_output", "set_view",
           "method_style", "FIGURE_FORMATS"]

FIGURE_FORMATS = ("png", "svg", "pdf")

# The paper's convention for the three methods.
METHOD_STYLES = {
    "channel-sequence": {"color": "tab:red", "linestyle": "-", "label": "ours (channel sequence)"},
    "timed-astar": {"color": "tab:green", "linestyle": ":", "label": "Timed A*"},
    "astar": {"color": "tab:blue", "linestyle": "--", "label": "A*"},
}
KIND_COLOURS = {"static": "0.3", "dynamic": "tab:orange", "virtual": "tab:purple"}
TRANSMITTED_COLOUR = "tab:cyan"


class PlotError(TopochannelError, ValueError):
    """A picture cannot be made: bad input data, an output path that cannot be written, a missing encoder."""


MIN_DPI, MAX_DPI = 20, 2000  # dots per inch: below, fonts have no pixel; above, a text's raster fills memory


def method_style(method: str) -> dict:
    """Line style (color, linestyle, label) of a method; an unknown method gets black solid under its own name.

    Parameters
    ----------
    method : str
        A method name (``"channel-sequence"``, ``"timed-astar"``, ``"astar"``) or any other label.

    Returns
    -------
    dict
        ``color``, ``linestyle`` and ``label``: keyword arguments of a matplotlib line; a copy, free to change.
    """
    return dict(METHOD_STYLES.get(method, {"color": "black", "linestyle": "-", "label": method}))


def disc(center: ArrayLike, radius: float, view: ArrayLike, **style) -> Circle:
    """A matplotlib ``Circle`` patch of ``radius`` m at ``center``, its radius cut to what the ``view`` (xmin, ymin,
    xmax, ymax) can show: a disc that covers the whole view by far is drawn as one that covers it still (Agg's
    renderer hangs on a circle of 1e15 m and more). The centre may move by up to the view's size and stay covered.

    Parameters
    ----------
    center : (2,) array_like, m
    radius : float, m
    view : (4,) array_like, m
        The part of the plane shown: (xmin, ymin, xmax, ymax).
    **style
        Keyword arguments of :class:`matplotlib.patches.Circle` (colours, zorder, gid, label, ...).

    Returns
    -------
    matplotlib.patches.Circle
        Not yet added to any axes; its radius is ``min(radius, distance from center to the view's centre + twice
        the view's diagonal)``.
    """
    from matplotlib.patches import Circle

    x0, y0, x1, y1 = (float(v) for v in view)
    size = float(np.hypot(x1 - x0, y1 - y0))
    off = float(np.hypot(center[0] - 0.5 * (x0 + x1), center[1] - 0.5 * (y0 + y1)))
    return Circle(center, min(float(radius), off + 2.0 * size), **style)


def set_view(ax: Axes, x0: float, y0: float, x1: float, y1: float) -> None:
    """Show the box (x0, y0)-(x1, y1) m on ``ax``, at equal scale on both axes.

    Parameters
    ----------
    ax : matplotlib.axes.Axes
    x0, y0, x1, y1 : float, m
        The box's corners, ``x0 < x1`` and ``y0 < y1``.

    Raises
    ------
    PlotError
        For a box whose sides are not finite and > 0 (an area of +-1e308 m spans more than a float holds, and
        matplotlib's own arithmetic on it overflows).
    """
    w, h = float(x1) - float(x0), float(y1) - float(y0)  # Python floats: inf past the largest, no warning
    if not (math.isfinite(w) and math.isfinite(h) and w > 0 and h > 0 and math.isfinite(w / h)):
        raise PlotError(f"the view ({x0:g}, {y0:g}) to ({x1:g}, {y1:g}) m cannot be drawn: its sides must be "
                        "finite and > 0")
    ax.set_xlim(x0, x1)
    ax.set_ylim(y0, y1)
    ax.set_aspect("equal", adjustable="box")


def new_figure(size_px: tuple[int, int] = (900, 500), dpi: float = 100.0) -> Figure:
    """A figure of ``size_px`` (width, height) pixels at ``dpi``, on an Agg canvas, with constrained layout.

    The saved image has exactly that many pixels (no tight bounding box).

    Parameters
    ----------
    size_px : (int, int)
        Width and height in pixels, whole numbers (numpy's too), each from 16 to 10 000.
    dpi : float
        Dots per inch, from :data:`MIN_DPI` to :data:`MAX_DPI`: it scales the fonts and lines, not the pixel size.

    Returns
    -------
    matplotlib.figure.Figure
        Without axes.

    Raises
    ------
    PlotError
        For a size or a dpi that is not numbers, or out of range.
    """
    try:
        w, h = size_px
    except (TypeError, ValueError):
        w = h = None
    if not (is_whole_number(w) and is_whole_number(h)):  # 100.5 was cut to 100, True read as 1
        raise PlotError(f"size must be two whole numbers of pixels (width, height), got {size_px!r}")
    w, h = int(w), int(h)
    if isinstance(dpi, (bool, np.bool_)) or not isinstance(dpi, numbers.Real):  # inf and NaN: out of range below
        raise PlotError(f"dpi must be a number, got {dpi!r}")
    if w < 16 or h < 16 or w > 10_000 or h > 10_000:
        raise PlotError(f"size must be between 16x16 and 10000x10000 pixels, got {w}x{h}")
    if not (MIN_DPI <= dpi <= MAX_DPI):
        raise PlotError(f"dpi must be between {MIN_DPI} and {MAX_DPI}, got {dpi}")
    fig = Figure(figsize=(w / dpi, h / dpi), dpi=dpi, layout="constrained")
    FigureCanvasAgg(fig)
    return fig


def check_output(path: str | os.PathLike, formats: tuple[str, ...]) -> Path:
    """Check that ``path`` has one of ``formats`` as extension and lies in an existing, writable directory.

    Parameters
    ----------
    path : path
    formats : tuple of str
        Extensions without the dot, lower case (``("png", "svg", "pdf")``); ``path``'s is compared in lower case.

    Returns
    -------
    Path
        ``path`` as a :class:`~pathlib.Path`; nothing is written.

    Raises
    ------
    PlotError
        Naming the path and what is wrong with it: another extension, a directory that does not exist, is a file or
        cannot be written, or a path that is a directory.
    """
    if not isinstance(path, (str, os.PathLike)):
        raise PlotError(f"the output must be a path (str or os.PathLike), got {type(path).__name__}")
    if str(path).endswith(("/", os.sep)):  # Path() drops the slash: "x.png/" would be written as x.png
        raise PlotError(f"{path}: names a directory (ends with a slash), not a file")
    path = Path(path)
    ext = path.suffix.lower().lstrip(".")
    if ext not in formats:
        raise PlotError(f"{path}: unknown picture format {ext or '(none)'!r}; use one of: "
                        + ", ".join("." + f for f in formats))
    parent = path.parent if str(path.parent) else Path(".")
    if not parent.is_dir():
        raise PlotError(f"{path}: {parent} is not a directory" if parent.exists() else
                        f"{path}: directory {parent} does not exist")
    if not os.access(parent, os.W_OK | os.X_OK):
        raise PlotError(f"{path}: directory {parent} is not writable")
    if path.is_dir():
        raise PlotError(f"{path}: is a directory")
    return path


def save_figure(fig: Figure, path: str | os.PathLike) -> Path:
    """Write ``fig`` to ``path`` (.png, .svg or .pdf) at the figure's own size and dpi; returns the path.

    Parameters
    ----------
    fig : matplotlib.figure.Figure
    path : path
        The format is the extension's.

    Returns
    -------
    Path
        ``path`` as a :class:`~pathlib.Path`.

    Raises
    ------
    PlotError
        For a ``fig`` that is no Figure, an unknown format or a path that cannot be written.
    """
    if not isinstance(fig, Figure):
        raise PlotError(f"fig must be a matplotlib Figure, got {type(fig).__name__}")
    path = check_output(path, FIGURE_FORMATS)
    try:
        fig.savefig(path, dpi=fig.dpi)
    except OSError as exc:
        raise PlotError(f"{path}: cannot write ({exc.strerror or exc})") from None
    return path
