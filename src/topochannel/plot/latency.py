"""Planning latency per cycle, per method."""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np
from matplotlib.axes import Axes
from matplotlib.figure import Figure

from ._common import PlotError, method_style, new_figure

__all__ = ["plot_latency"]


def plot_latency(latencies: Mapping[str, np.ndarray], ax: Axes | None = None, *,
                 size_px: tuple[int, int] = (800, 400), dpi: float = 100.0, log: bool = True,
                 title: str | None = "Planning latency per cycle") -> Figure:
    """Latency of each planning cycle, one line per method in its style, with p50 and p99 in the legend.

    Parameters
    ----------
    latencies : mapping of method name to (C,) array_like, s
        Latency of each cycle, in seconds (drawn in ms). Cycles are numbered from 0 in the given order.
    ax : matplotlib Axes, optional
        Draw into these axes; default a new figure of ``size_px`` pixels at ``dpi``.
    size_px : (int, int)
        Width and height of a new figure in pixels (not used with ``ax``).
    dpi : float
        Dots per inch of a new figure (not used with ``ax``).
    log : bool
        Logarithmic latency axis (only where every latency is > 0).
    title : str or None
        None or "" for none.

    Returns
    -------
    Figure
        One :class:`~matplotlib.lines.Line2D` per method, gid ``latency-METHOD``, y data in ms. ``ax``'s figure
        where ``ax`` is given.

    Raises
    ------
    PlotError
        For ``latencies`` that is no mapping, no methods, an empty series, or a latency that is not a number,
        negative or not finite (naming method and cycle); for a new figure, a size or dpi out of range.
    """
    if not isinstance(latencies, Mapping):
        raise PlotError(f"latencies must be a mapping of method names to latencies, got {type(latencies).__name__}")
    if not latencies:
        raise PlotError("latencies: give at least one method")
    series = {}
    for m, values in latencies.items():
        try:
            v = np.asarray(values, dtype=float).reshape(-1)
        except (TypeError, ValueError) as exc:
            raise PlotError(f"latencies[{m!r}]: cannot be read as numbers ({exc})") from None
        if len(v) == 0:
            raise PlotError(f"latencies[{m!r}]: no cycles")
        bad = np.flatnonzero(~np.isfinite(v) | (v < 0))
        if len(bad):
            raise PlotError(f"latencies[{m!r}][{bad[0]}]: must be a finite time >= 0 s, got {v[bad[0]]}")
        series[m] = v * 1e3
    if ax is None:
        fig = new_figure(size_px, dpi)
        ax = fig.add_subplot()
    else:
        fig = ax.figure
    for m, ms in series.items():
        st = method_style(m)
        p50, p99 = np.percentile(ms, [50, 99])
        st["label"] = f"{st['label']}: p50 {p50:.2f} ms, p99 {p99:.2f} ms"
        ax.plot(np.arange(len(ms)), ms, linewidth=1.2, gid=f"latency-{m}", **st)
    if log and all(np.all(ms > 0) for ms in series.values()):
        ax.set_yscale("log")
    ax.set_xlabel("planning cycle")
    ax.set_ylabel("latency [ms]")
    if title:
        ax.set_title(title, fontsize=10)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    return fig
