"""Bar chart of a benchmark: the paper's four metrics per method, the paper's values beside ours."""

from __future__ import annotations

from pathlib import Path

from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

__all__ = ["bench_chart"]

PANELS = (("completion_rate", "task completion (%)", 100.0), ("mean_time_to_complete_s", "time to complete (s)", 1.0),
          ("planning_success_rate", "planning success (%)", 100.0), ("collision_rate", "collision (%)", 100.0))


def bench_chart(methods: dict, path: str | Path, paper: dict | None = None, paper_name: str = "paper") -> Path:
    """Write a PNG with one panel per paper metric and one pair of bars (ours, the paper's) per method.

    Parameters
    ----------
    methods : dict
        ``{method: {metric: value}}`` as :func:`topochannel.sim.summarize` gives; rates as fractions, times in s.
        A metric that is missing or None is drawn as NaN (no bar).
    path : path
    paper : dict, optional
        Reference values in the same shape; drawn hatched beside ours.
    paper_name : str
        Legend label of the reference values.

    Returns
    -------
    Path
        ``path``, written at 110 dpi (matplotlib takes the format from the extension: PNG for ``.png``).

    Raises
    ------
    OSError
        Where the file cannot be written.
    ValueError
        From matplotlib, for an extension it has no format of.
    """
    names = list(methods)
    fig = Figure(figsize=(4 * len(PANELS), 3.6))
    FigureCanvasAgg(fig)  # no pyplot: the process's backend and figure list stay as they are
    axes = fig.subplots(1, len(PANELS))
    width = 0.38
    for ax, (key, label, scale) in zip(axes, PANELS):
        xs = range(len(names))
        ours = [_val(methods[m].get(key)) * scale for m in names]
        bars = ax.bar([x - width / 2 for x in xs], ours, width, label="ours", color="tab:blue")
        ax.bar_label(bars, fmt="%.1f", fontsize=7)
        if paper:
            ref = [_val(paper.get(m, {}).get(key)) * scale for m in names]
            bars = ax.bar([x + width / 2 for x in xs], ref, width, label=paper_name, color="white",
                          edgecolor="tab:gray", hatch="//")
            ax.bar_label(bars, fmt="%.1f", fontsize=7)
        ax.set_xticks(list(xs), names, rotation=15, fontsize=8)
        ax.set_title(label, fontsize=10)
        if key.endswith("_rate"):
            ax.set_ylim(0, 110)
    axes[0].legend(fontsize=8, loc="lower left")
    fig.tight_layout()
    path = Path(path)
    fig.savefig(path, dpi=110)
    return path


def _val(v) -> float:
    return float("nan") if v is None else float(v)
