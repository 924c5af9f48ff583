"""Closed-loop animations: several methods driving the same scenario, overlaid, written as GIF or MP4.

The renderer reads a sequence of :class:`Frame` objects, one per simulation step: the time, and per method the
ego's position, the plan of that cycle (or None) and whether the ego collides, plus the scenario itself for the
objects' states. :func:`closed_loop_frames` makes them with the closed-loop simulator
(:func:`topochannel.sim.simulate`), whose observer hands over each cycle's plan.
"""

from __future__ import annotations

import math
import os
from collections.abc import Sequence
from contextlib import contextmanager
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
from matplotlib import animation as mpl_animation
from matplotlib.axes import Axes
from matplotlib.lines import Line2D
from matplotlib.patches import Polygon
from tqdm.auto import tqdm

from ..config import METHODS, PlannerConfig, check_methods, is_finite_number, is_whole_number
from ..errors import InvalidConfigError
from ..planner import Plan
from ..scenario import Scenario
from ..sim import SimConfig, footprint_gaps, simulate
from ._common import PlotError, check_output, disc, method_style, new_figure, set_view
from .plan_figure import draw_mesh, draw_path, draw_segments

if TYPE_CHECKING:
    from numpy.typing import ArrayLike

__all__ = ["Frame", "MethodState", "closed_loop_frames", "colliding_objects", "draw_frame", "render_animation",
           "frame_rate", "check_animation_output", "ANIMATION_FORMATS", "MAX_STEPS"]

ANIMATION_FORMATS = ("gif", "mp4")
MAX_STEPS = 100_000  # simulation steps of one run at most
MIN_FPS, MAX_FPS = 1 / 600, 1000.0  # frames per second: a GIF holds a frame's time in centiseconds, to 655 s
OBJECT_COLOUR = "0.6"  # grey of the objects
COLLISION_COLOUR = "red"  # outline of an object the ego collides with


@dataclass(frozen=True)
class MethodState:
    """One method's ego in one frame.

    Attributes
    ----------
    position : (2,) ndarray, m
        The ego's centre at the frame's time.
    plan : Plan or None
        The plan made at this time (None: no plan, see ``note``).
    collision : bool
        Whether the ego's disc overlaps an object's footprint at this time.
    colliding : tuple of int
        Indices into ``scenario.objects`` of the objects it overlaps (outlined in red); may be empty even when
        ``collision`` is set, if the source does not say which.
    reached : bool
        Whether the ego has arrived at the goal (it no longer plans).
    note : str
        Why there is no plan, when ``plan`` is None and the ego has not arrived.
    """

    position: np.ndarray
    plan: Plan | None
    collision: bool
    colliding: tuple[int, ...] = ()
    reached: bool = False
    note: str = ""


@dataclass(frozen=True)
class Frame:
    """The world at time ``t`` s of a closed-loop run: one :class:`MethodState` per method, in drawing order."""

    t: float
    methods: dict[str, MethodState] = field(default_factory=dict)


def colliding_objects(scenario: Scenario, t: float, position: ArrayLike,
                      radius: float | None = None) -> tuple[int, ...]:
    """Indices of the scenario's objects whose footprint (disc or box) the ego's disc overlaps at ``t`` s.

    Boundaries do not count. ``radius`` defaults to the scenario's ego radius (m). The same test as the
    simulator's (:func:`topochannel.sim.footprint_gaps`).

    Parameters
    ----------
    scenario : Scenario
    t : float, s
    position : (2,) array_like, m
        The ego's centre.
    radius : float, m, optional

    Returns
    -------
    tuple of int
        Indices into ``scenario.objects``, increasing, of the objects present at ``t`` whose gap is negative.

    Raises
    ------
    InvalidSceneError
        As :func:`topochannel.sim.footprint_gaps`: for a time that is not a finite real number, where the scenario
        has objects.
    """
    r = scenario.radius if radius is None else float(radius)
    return tuple(int(i) for i in np.flatnonzero(footprint_gaps(scenario, t, np.asarray(position, float), r) < 0))


def closed_loop_frames(scenario: Scenario, methods: Sequence[str] | str = METHODS,
                       config: PlannerConfig | None = None, duration: float | None = None,
                       progress: bool = False, sim: SimConfig | None = None) -> list[Frame]:
    """Run every method in closed loop on ``scenario`` with the simulator and return one :class:`Frame` per step.

    Each method runs through :func:`topochannel.sim.simulate` (so the pictures show the benchmark's runs), which
    hands every cycle's plan to the frames. The run ends at ``duration`` s (default the scenario's time limit) or
    when every ego has arrived (within ``sim.goal_tolerance``).

    Parameters
    ----------
    scenario : Scenario
    methods : sequence of str, or str
        Methods of :data:`topochannel.config.METHODS`, each once, or their names comma-separated; the frames hold
        them in this order.
    config : PlannerConfig, optional
        The planners' configuration; default ``PlannerConfig()``.
    duration : float, s, optional
        Time simulated; default the scenario's time limit.
    progress : bool
        Show a progress bar over the methods on stderr.
    sim : SimConfig, optional
        The closed loop's configuration; its ``max_cycles`` is replaced by ``ceil(duration / dt)``.

    Returns
    -------
    list of Frame
        Frames at t = 0, dt, 2 dt, ...; at most ``ceil(duration / dt) + 1``. An ego that has arrived stays at its
        last position, marked ``reached``, in the frames after.

    Raises
    ------
    InvalidConfigError
        For an unknown, repeated or no method, a duration that is not a finite number > 0, shorter than one step
        or of more than :data:`MAX_STEPS` steps, and as :func:`topochannel.sim.simulate` for a ``config`` that is not a
        :class:`~topochannel.PlannerConfig`.
    """
    methods = check_methods(methods)
    cfg = PlannerConfig() if config is None else config
    if duration is not None and not is_finite_number(duration):  # text was read as seconds
        raise InvalidConfigError(f"duration must be a finite number > 0 s, got {duration!r}")
    duration = scenario.time_limit if duration is None else float(duration)
    if not duration > 0:
        raise InvalidConfigError(f"duration must be a finite number > 0 s, got {duration}")
    steps = duration / scenario.dt  # a float first: the count of 1e300 s is not worth printing in full
    if steps > MAX_STEPS:
        raise InvalidConfigError(f"duration {duration:g} s is {steps:.3g} steps of {scenario.dt:g} s; at most "
                                 f"{MAX_STEPS}")
    n_steps = int(math.ceil(steps - 1e-9))
    if n_steps < 1:
        raise InvalidConfigError(f"duration {duration:g} s is shorter than one step of {scenario.dt:g} s")
    sim = SimConfig(max_cycles=n_steps) if sim is None else replace(sim, max_cycles=n_steps)
    logs, plans = {}, {}
    for m in tqdm(methods, desc="simulating", unit="method", disable=not progress, leave=False):
        plans[m] = {}
        logs[m] = simulate(scenario, m, cfg, sim, observer=lambda k, t, ego, p, _d=plans[m]: _d.__setitem__(k, p))
    n_frames = max(len(log.times) for log in logs.values())
    frames = []
    for k in range(n_frames):
        t = k * scenario.dt
        states = {}
        for m, log in logs.items():
            i = min(k, len(log.times) - 1)
            p = log.ego[i]
            reached = log.status == "reached" and k >= len(log.times) - 1
            pl = None if reached else plans[m].get(k)
            note = ""
            if not reached:
                if k in plans[m] and pl is None:
                    note = "planner error"
                elif pl is not None and pl.path is None:
                    note = f"{pl.status.value}: {pl.reason}"
            hits = colliding_objects(scenario, t, p)
            states[m] = MethodState(p.copy(), pl, bool(hits), hits, reached, note)
        frames.append(Frame(t, states))
    return frames


def _object_patches(ax: Axes, scenario: Scenario, t: float, colliding: set[int]) -> list:
    pos, _, yaw = scenario.object_states(t)
    present = scenario.present(t) if scenario.objects else np.zeros(0, dtype=bool)
    patches = []
    for i, o in enumerate(scenario.objects):
        if not present[i]:
            continue
        hit = i in colliding
        style = {"facecolor": OBJECT_COLOUR, "alpha": 0.9, "zorder": 4,
                 "edgecolor": COLLISION_COLOUR if hit else "0.35", "linewidth": 2.0 if hit else 0.6,
                 "gid": f"object-{i}{'-colliding' if hit else ''}"}
        patch = Polygon(o.footprint(pos[i], yaw[i]), closed=True, **style) if o.is_box \
            else disc(pos[i], o.radius, scenario.area, **style)
        ax.add_patch(patch)
        patches.append(patch)
    return patches


def draw_frame(ax: Axes, scenario: Scenario, frame: Frame, selected: str | None = None,
               show_mesh: bool = True) -> dict:
    """Draw one frame into ``ax``: boundaries, objects (grey; red outline when an ego collides with them), each
    method's ego and current path in its style, the selected method's current channel segments, and a clock.

    Parameters
    ----------
    ax : matplotlib Axes
        Drawn into as it is (:func:`render_animation` clears it between frames); its view is set to the
        scenario's area, m, without ticks.
    scenario : Scenario
        For the boundaries, the objects' states at ``frame.t``, the goal, the area and the ego radius.
    frame : Frame
    selected : str, optional
        The method whose channel segments (and mesh) are drawn; default none.
    show_mesh : bool
        Draw the selected method's first-segment mesh as light lines.

    Returns
    -------
    dict
        ``objects`` (patches of the objects present, in scenario order; each patch's gid names its index),
        ``egos`` and ``paths`` (per method), ``segments`` (the selected method's PolyCollections) and ``clock``
        (the Text).

    Raises
    ------
    PlotError
        For a ``selected`` method that is not in the frame.
    """
    if selected is not None and selected not in frame.methods:
        raise PlotError(f"selected method {selected!r} is not in the frame (has {', '.join(frame.methods)})")
    for line in scenario.boundaries:
        ax.plot(*np.asarray(line).T, color="0.2", linewidth=1.2, zorder=1)
    sel = frame.methods.get(selected) if selected else None
    segs = []
    if sel is not None and sel.plan is not None and sel.plan.segments:
        if show_mesh:
            draw_mesh(ax, sel.plan.segments[0].mesh, color="0.85", linewidth=0.4)
        segs, _ = draw_segments(ax, sel.plan.segments, label=False)
    colliding = {i for s in frame.methods.values() for i in s.colliding}
    objects = _object_patches(ax, scenario, frame.t, colliding)
    egos, paths, handles = {}, {}, []
    for m, s in frame.methods.items():
        st = method_style(m)
        egos[m] = disc(s.position, scenario.radius, scenario.area, facecolor="none", edgecolor=st["color"],
                       linestyle=st["linestyle"], linewidth=2.0, zorder=8, gid=f"ego-{m}")
        ax.add_patch(egos[m])
        paths[m] = draw_path(ax, s.plan.path if s.plan is not None else None, m)
        tag = "arrived" if s.reached else (s.plan.status.value if s.plan is not None else "no plan")
        if s.collision:
            tag += ", collision"
        handles.append(Line2D([], [], color=st["color"], linestyle=st["linestyle"], linewidth=2.0,
                              label=f"{st['label']}: {tag}"))
    ax.scatter(*scenario.goal, marker="X", s=60, color="black", zorder=9)
    clock = ax.text(0.01, 0.98, f"t = {frame.t:5.1f} s", transform=ax.transAxes, ha="left", va="top",
                    fontsize=10, family="monospace", zorder=10,
                    bbox={"facecolor": "white", "alpha": 0.8, "edgecolor": "none"})
    ax.legend(handles=handles, loc="upper right", fontsize=7, framealpha=0.85)
    set_view(ax, *scenario.area)
    ax.set_xticks([])
    ax.set_yticks([])
    return {"objects": objects, "egos": egos, "paths": paths, "segments": segs, "clock": clock}


def _swatch() -> np.ndarray:
    """RGB (0-255) of the colours the frames are made of: segment colours filled over white and over the objects'
    grey, the methods' colours, greys, black and white."""
    from matplotlib import colormaps
    from matplotlib.colors import to_rgb

    from ._common import METHOD_STYLES
    from .plan_figure import SEGMENT_ALPHA

    seg = np.array([colormaps["tab10"](j)[:3] for j in range(10)])
    grey = np.array(to_rgb(OBJECT_COLOUR))
    fills = [SEGMENT_ALPHA * seg + (1 - SEGMENT_ALPHA) * base for base in (np.ones(3), grey)]
    lines = [to_rgb(s["color"]) for s in METHOD_STYLES.values()] + [to_rgb(COLLISION_COLOUR)]
    greys = np.linspace(0.0, 1.0, 12)[:, None].repeat(3, axis=1)
    return np.round(255 * np.vstack([seg, *fills, lines, greys])).astype(np.uint8)


class _GifWriter:
    """GIF frames on one palette: the frames' own colours (:func:`_swatch`) plus an adaptive palette of the first
    frame, without dithering, so that flat figures stay small and unchanged pixels keep their index (the encoder
    then stores only the changed part of each frame)."""

    def __init__(self, fps: float, colors: int = 96):
        self.duration_ms = max(int(round(1000.0 / fps)), 20)
        self.colors = colors
        self.palette = None
        self.images: list = []

    @contextmanager
    def saving(self, fig, path, dpi):
        self.fig, self.path = fig, path
        yield self
        if self.images:
            first, *rest = self.images
            first.save(path, save_all=True, append_images=rest, duration=self.duration_ms, loop=0,
                       optimize=False, disposal=1)

    def grab_frame(self):
        from PIL import Image

        self.fig.canvas.draw()
        rgb = Image.fromarray(np.asarray(self.fig.canvas.buffer_rgba())[..., :3])
        if self.palette is None:
            fixed = _swatch()
            own = rgb.quantize(colors=min(self.colors, 256 - len(fixed)), dither=Image.Dither.NONE)
            colours = np.vstack([fixed, np.asarray(own.getpalette()[: 3 * len(own.getcolors())]).reshape(-1, 3)])
            self.palette = Image.new("P", (1, 1))
            self.palette.putpalette(colours.astype(np.uint8).ravel().tolist())
        self.images.append(rgb.quantize(palette=self.palette, dither=Image.Dither.NONE))


def _writer(path, fps: float):
    ext = os.path.splitext(str(path))[1].lower()
    if ext == ".gif":
        return _GifWriter(fps)
    if not mpl_animation.writers.is_available("ffmpeg"):
        raise PlotError(f"{path}: writing .mp4 needs ffmpeg, which is not installed; write a .gif instead")
    return mpl_animation.FFMpegWriter(fps=fps)


def check_animation_output(path: str | os.PathLike) -> Path:
    """Check an animation path before any work: format .gif or .mp4, writable directory, ffmpeg for .mp4.

    Parameters
    ----------
    path : path

    Returns
    -------
    Path
        ``path`` as a :class:`~pathlib.Path`; nothing is written.

    Raises
    ------
    PlotError
        For another extension, a directory that does not exist or cannot be written, a path that is a directory,
        or .mp4 where ffmpeg is not installed.
    """
    path = check_output(path, ANIMATION_FORMATS)
    _writer(path, 10.0)
    return path


def frame_rate(dt: float, every: int = 1, fps: float | None = None) -> float:
    """The frame rate an animation of every ``every``-th step of ``dt`` s is written at; a check that can come
    before the simulation.

    Parameters
    ----------
    dt : float, s
        The simulation step.
    every : int
        Every ``every``-th step is drawn, >= 1.
    fps : float, optional
        Frames per second; default real time, ``1 / (dt * every)``.

    Returns
    -------
    float, frames per second

    Raises
    ------
    PlotError
        For ``every`` not a whole number >= 1, or an fps outside :data:`MIN_FPS` to :data:`MAX_FPS` (naming
        ``every`` where real time gave it).
    """
    if not is_whole_number(every) or every < 1:  # 2.5 was cut to 2
        raise PlotError(f"every must be a whole number >= 1, got {every!r}")
    if fps is None:
        rate = 1.0 / (dt * int(every))
        if not MIN_FPS <= rate <= MAX_FPS:
            raise PlotError(f"every={every} steps of {dt:g} s is a frame every {dt * int(every):g} s in real time; "
                            f"real time takes 1/{MAX_FPS:g} to {1 / MIN_FPS:g} s a frame (give an fps)")
        return rate
    rate = float(fps)
    if not MIN_FPS <= rate <= MAX_FPS:
        raise PlotError(f"fps must be between 1/{1 / MIN_FPS:g} and {MAX_FPS:g} frames per second, got {rate:g}")
    return rate


def render_animation(scenario: Scenario, frames: Sequence[Frame], out: str | os.PathLike,
                     selected: str | None = None, *, every: int = 1, size_px: tuple[int, int] = (800, 400),
                     dpi: float = 80.0, fps: float | None = None, show_mesh: bool = True, progress: bool = True) -> int:
    """Write frames as an animation (.gif, or .mp4 where ffmpeg is present).

    Parameters
    ----------
    scenario : Scenario
        For the objects' states, the boundaries, the area and the ego radius.
    frames : sequence of Frame
    out : path
        The file to write: .gif, or .mp4 (needs ffmpeg).
    selected : str, optional
        The method whose channel segments are drawn; default ``channel-sequence`` if present, else the first.
    every : int
        Draw every ``every``-th frame (the first always).
    size_px : (int, int)
        Width and height of the animation in pixels.
    dpi : float
        Dots per inch: scales the fonts and lines, not the pixel size.
    fps : float, optional
        Frames per second of the file; default real time (``1 / (dt * every)``).
    show_mesh : bool
        Draw the selected method's mesh under its channel segments.
    progress : bool
        Show a progress bar on stderr while rendering.

    Returns
    -------
    int
        The number of frames written: ``len(frames[::every])``.

    Raises
    ------
    PlotError
        For no frames or frames that are not :class:`Frame`, an output that is not a path, an unknown format, an
        unwritable path, or .mp4 without ffmpeg (checked before rendering);
        also for ``every`` < 1, a ``selected`` method not in the frames, an fps outside :data:`MIN_FPS` to
        :data:`MAX_FPS`, a size or dpi out of range, or a write that fails.
    """
    path = check_animation_output(out)
    if isinstance(frames, (str, bytes)) or not hasattr(frames, "__iter__"):
        raise PlotError(f"frames must be a sequence of Frame, got {type(frames).__name__}")
    frames = list(frames)  # a generator too
    if not frames:
        raise PlotError("no frames to render")
    wrong = next((i for i, fr in enumerate(frames) if not isinstance(fr, Frame)), None)
    if wrong is not None:
        raise PlotError(f"frames must be a sequence of Frame, got {type(frames[wrong]).__name__} at index {wrong}")
    fps = frame_rate(scenario.dt, every, fps)
    methods = list(frames[0].methods)
    if selected is None:
        selected = "channel-sequence" if "channel-sequence" in methods else (methods[0] if methods else None)
    elif selected not in methods:
        raise PlotError(f"selected method {selected!r} is not one of the frames' methods: {', '.join(methods)}")
    shown = list(frames[:: int(every)])
    writer = _writer(path, fps)
    fig = new_figure(size_px, dpi)
    ax = fig.add_subplot()
    try:
        with writer.saving(fig, str(path), dpi):
            for fr in tqdm(shown, desc=f"rendering {path.name}", unit="frame", disable=not progress):
                ax.clear()
                draw_frame(ax, scenario, fr, selected, show_mesh)
                writer.grab_frame()
    except OSError as exc:
        raise PlotError(f"{path}: cannot write ({exc.strerror or exc})") from None
    return len(shown)
