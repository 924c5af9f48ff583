"""Planner configuration: every parameter with its unit and default."""

from __future__ import annotations

import ast
import functools
import inspect
import math
import numbers
import re
import reprlib
import textwrap
from collections.abc import Iterable
from dataclasses import MISSING, asdict, dataclass, fields, replace
from typing import Any

import numpy as np

from .errors import InvalidConfigError, check_option

__all__ = ["PlannerConfig", "check_methods", "configuration", "is_finite_number", "is_whole_number", "EVENT_MODES",
           "MESH_BACKENDS", "MESH_UPDATES", "METHODS", "PREDICTED_MESHES"]

EVENT_MODES = ("exact", "sampled", "all-nodes")
MESH_UPDATES = ("auto", "kinetic", "rebuild")
PREDICTED_MESHES = ("auto", "whole")
MESH_BACKENDS = ("scipy", "incremental", "triangle")
DEFAULT_MESH_BACKEND = "incremental"  # of PlannerConfig and of Mesh
# With mesh_updates="auto": certificates due in a kinetic update's window, per node, past which the predicted mesh
# is triangulated anew instead (the flips would cost more than the backend's triangulation;
# docs/performance-history.md, eleventh round).
AUTO_REBUILD_DUE = {"incremental": 0.5, "triangle": 0.6, "scipy": 2.0}
METHODS = ("channel-sequence", "timed-astar", "astar")
# The sampled event mode tests each channel quad at horizon / event_resolution grid times at most: past this many a
# configuration is refused (the exact mode gives the event times that a finer grid would approach).
MAX_EVENT_SAMPLES = 100_000
# Whole-number fields at most (the search and the mesh keep them in 64-bit integers).
MAX_COUNT = 2**62
# Real fields at most, where more has no use and breaks something far from the option: (pi/2) ** beta scales the
# transmitted speeds (beta=400: 1e78 m/s, and a mesh of points past 1e73 m); a rebuild delay or a corner margin of
# 1e300 put the corner nodes or the predicted positions past what a triangulation can take.
AT_MOST = {"beta": 10.0, "rebuild_delay": 1.0, "min_event_gap": 1.0, "corner_margin": 1e6}


def configuration(cls: type) -> type:
    """Make a configuration dataclass refuse unknown fields by name and document its fields.

    Its ``__init__`` raises :class:`InvalidConfigError` for a field it does not have (listing the valid ones) or
    more positional values than fields, where the generated one raises Python's ``TypeError``. Its docstring gets an
    ``Attributes`` section of its fields, each with its type, its default and what its docstring, or the comment
    beside it, says (its unit among it), so that ``help()`` shows them: written on the first read of ``__doc__``
    (reading the source costs some 5 ms a class); where the source cannot be read (a frozen install), the
    docstring stays as it is.

    Parameters
    ----------
    cls : type
        A dataclass (``@dataclass`` applied first).

    Returns
    -------
    type
        ``cls`` itself, its ``__init__`` and ``__doc__`` replaced.
    """
    cls.__init__ = _checked_init(cls, cls.__init__)
    cls.__doc__ = _FieldDocs(cls.__doc__ or "")
    return cls


def _checked_init(cls: type, init):
    """``cls``'s generated ``__init__``, with unknown fields refused by name, the valid ones listed."""
    names = [f.name for f in fields(cls)]

    @functools.wraps(init)
    def __init__(self, *args, **changes):
        unknown = set(changes) - set(names)
        if unknown:
            raise InvalidConfigError(f"unknown {cls.__name__} field(s) {sorted(unknown)}; valid: {names}")
        if len(args) > len(names):
            raise InvalidConfigError(f"{cls.__name__} takes at most {len(names)} fields, got {len(args)}")
        init(self, *args, **changes)

    return __init__




class _FieldDocs:
    """A class's ``__doc__`` that adds its fields' section when first read (see :func:`configuration`)."""

    def __init__(self, doc: str):
        self.doc, self.full = doc, None

    def __get__(self, obj, owner) -> str:
        if self.full is None:
            self.full = _with_fields(owner, self.doc)
        return self.full


def _with_fields(cls: type, doc: str) -> str:
    try:
        source = inspect.getsource(cls)
        tree = ast.parse(textwrap.dedent(source)).body[0]
    except (OSError, TypeError, SyntaxError, IndexError):
        return doc
    lines = source.splitlines()
    said: dict[str, tuple[str, str]] = {}
    body = tree.body
    for k, node in enumerate(body):
        if not (isinstance(node, ast.AnnAssign) and isinstance(node.target, ast.Name)):
            continue
        after = body[k + 1] if k + 1 < len(body) else None
        if isinstance(after, ast.Expr) and isinstance(after.value, ast.Constant) and isinstance(after.value.value, str):
            text = inspect.cleandoc(after.value.value)
        else:
            text = lines[node.lineno - 1].partition("#")[2].strip()
        said[node.target.id] = (ast.unparse(node.annotation), text)
    entries = []
    for f in fields(cls):
        kind, text = said.get(f.name, (str(f.type), ""))
        default = "" if f.default is MISSING else f", default {f.default!r}"
        entries.append(f"{f.name} : {kind}{default}" + (f"\n{textwrap.indent(text, '    ')}" if text else ""))
    return f"{inspect.cleandoc(doc)}\n\nAttributes\n----------\n" + "\n".join(entries) + "\n"


@configuration
@dataclass(frozen=True)
class PlannerConfig:
    """Parameters of the planners.

    Every field has a unit (or is dimensionless) and a default that reproduces the documented behaviour. Instances
    are immutable; use :meth:`replace` to derive a variant.

    Raises
    ------
    InvalidConfigError
        Naming the field: a field the class does not have, an option string that is not one of its choices (the
        message lists them), a number that is not finite or lies outside its range (:data:`AT_MOST` holds the
        upper bounds), or a sampled event mode too fine for the horizon.
    """

    padding: float = 0.2
    """Safety padding on each side of the ego, m. A portal is passable when its width is at least
    ``2 * (ego.radius + padding)``."""
    alpha: float = 0.3
    """Proximity constant of motion transmission, m. A node i moving at ``v_i`` passes its neighbour j across a mesh
    edge ``p_ij`` (m) the velocity ``alpha / (|p_ij| + alpha) * (pi/2 - theta) ** beta * cos(theta) * v_i``, theta
    the angle between ``v_i`` and ``p_ij`` (none for theta > pi/2); j keeps the largest it is passed where that is
    faster than its own (the paper's equation (1), :mod:`topochannel.transmission`). The share falls with the
    edge's length: at ``|p_ij| = alpha`` it is half what it would be at 0. Tuned on the synthetic seeds
    10000-10099 (see docs/results.md): 0.3 planned successfully in more cycles than 1.0."""
    beta: float = 1.0
    """Heading exponent of motion transmission, dimensionless, at most 10: the factor ``(pi/2 - theta) ** beta`` of
    :attr:`alpha`'s formula, which narrows the cone of neighbours ahead that take a node's motion as it grows."""
    hops: int = 1
    """Rounds of motion transmission along mesh edges; 0 disables it. Each round may pass on up to
    ``(pi/2) ** beta`` times its source's speed (1.57 at the default beta, 91 at beta = 10, on an edge much
    shorter than :attr:`alpha`), so over several rounds with a large beta the predicted speeds grow geometrically:
    ``beta=10, hops=3`` predicts 158 m/s on ``examples.road_scene(3)``, whose pedestrians walk under 1 m/s."""
    event_mode: str = "exact"
    """Topological event prediction: ``"exact"`` (first root of the in-circle polynomial of each vertex opposite a
    channel triangle, the paper's Algorithm 1), ``"sampled"`` (Algorithm 1 on a grid of :attr:`event_resolution`) or
    ``"all-nodes"`` (first root over every node, not only the opposite vertices: the first time the triangle stops
    being Delaunay, whichever node comes into its circle)."""
    event_resolution: float = 0.1
    """Time step of the sampled event mode, s."""
    max_segments: int = 8
    """Channel segments per plan at most; the plan stops with status ``max_segments`` after that many."""
    horizon: float = 30.0
    """Planning horizon, s: the plan stops with status ``horizon`` when an event falls after it."""
    time_budget: float = 0.0
    """Time a ``channel-sequence`` plan may take, s, from the call to :func:`topochannel.plan`; 0 sets no budget.
    After each segment the next one is started only if, taking as long as the segment just made (the first: as
    long as the plan so far, its present mesh included), it would end within the budget; else the plan stops
    there with status ``time_budget`` (a partial result, as ``max_segments``). The first segment is always
    planned, and a segment can take longer than the one before it (a longer window to predict, a longer search),
    so the budget is a target, not a bound. It makes the number of segments depend on the machine's speed; the
    default keeps plans deterministic. The baselines plan one channel and ignore it."""
    max_expansions: int = 100_000
    """Search expansions per graph search at most."""
    max_nodes: int = 200_000
    """Scene nodes at most; a larger scene raises :class:`InvalidSceneError` (a plan of 100 000 nodes takes about
    0.4 s and a process of 0.25 GB where its search stops at ``max_expansions``, see docs/reliability.md)."""
    mesh_backend: str = DEFAULT_MESH_BACKEND
    """Triangulation backend: ``"incremental"`` (topochannel's own Bowyer-Watson with exact predicates,
    :mod:`topochannel.delaunay`: 3-6 times faster than Qhull), ``"scipy"`` (Qhull) or
    ``"triangle"`` (Shewchuk's Triangle: an optional dependency free for non-commercial use only), see
    :class:`topochannel.mesh.Mesh`. Every backend's mesh is brought to the exactly Delaunay one with co-circular
    ties broken by one rule (:func:`topochannel.kinetic.tie_flips`), so the backends give the same plans."""
    mesh_updates: str = "auto"
    """How each predicted mesh is made: ``"kinetic"`` (edge flips from the previous mesh, :meth:`Mesh.moved`),
    ``"rebuild"`` (triangulated anew by the backend), or ``"auto"``: kinetic, except where so many certificates
    fall due in the window that the flips would cost more than a new triangulation (:data:`AUTO_REBUILD_DUE` per
    node, by backend; see :meth:`max_due`). All give the same mesh: exactly Delaunay, co-circular ties broken by
    one rule."""
    predicted_meshes: str = "auto"
    """What each predicted mesh covers: ``"whole"``, every node; or ``"auto"``: in scenes of
    :data:`topochannel.partial.MIN_NODES` nodes or more, the nodes near the route the first search found (a
    :class:`topochannel.partial.PartialMesh`, whose triangles there are the whole mesh's), where they are at most
    :data:`topochannel.partial.MAX_SHARE` of the nodes and the mesh's time within
    :data:`topochannel.partial.SPAN` s; a search that reads past what it vouches for is made again on the whole
    mesh. Both give the same plans, a segment's ``mesh`` then partial, but in one case: two nodes on one spot at a
    predicted time fail a whole mesh (:class:`MeshError`), and a partial one only near the route."""
    rebuild_delay: float = 1e-4
    """The predicted mesh after an event is built this long after the event time, s, so that the flip that the
    event announces has happened (at the event time itself the four points are co-circular); at most 1 s."""
    min_event_gap: float = 1e-6
    """An event less than this after the segment start does not move time forward, s (at most 1): the plan stops with
    status ``stalled``."""
    anchor_bisections: int = 4
    """Predicted meshes built at most to find when a lost anchor triangle last exists (each halves the interval)."""
    corner_margin: float = 5.0
    """Distance of the four helper corner nodes outside the working area, m (at least; more for large areas), at most
    1e6."""

    @classmethod
    def from_strings(cls, items: Iterable[str] | None, flag: str = "--planner") -> PlannerConfig:
        """The default configuration with fields set from ``KEY=VALUE`` strings (numbers, or strings for the option
        fields), as command lines give them; ``flag`` names the option in error messages.

        Parameters
        ----------
        items : iterable of str, or None
            ``KEY=VALUE`` each, ``KEY`` a field name (``-`` read as ``_``), ``VALUE`` in the field's unit; None or
            empty for the defaults. A later item for the same key wins.
        flag : str
            The command-line option the items came from.

        Returns
        -------
        PlannerConfig

        Raises
        ------
        InvalidConfigError
            Naming the bad item: no ``=``, an unknown field (the valid ones listed), a value of the wrong kind, or
            one the field refuses.
        """
        types = {f.name: f.type for f in fields(cls)}
        changes = {}
        for item in items or []:
            key, sep, value = str(item).partition("=")
            if not sep:
                raise InvalidConfigError(f"{flag} {item!r}: write KEY=VALUE, KEY one of {', '.join(types)}")
            key = key.strip().replace("-", "_")
            if key not in types:
                raise InvalidConfigError(f"{flag} {key!r} is not a planner field; valid: {', '.join(types)}")
            kind = types[key] if isinstance(types[key], str) else types[key].__name__
            try:
                changes[key] = value if kind == "str" else (ascii_int(value) if kind == "int" else ascii_float(value))
            except ValueError:
                what = "a whole number" if kind == "int" else "a number"
                raise InvalidConfigError(f"{flag} {key}={value!r}: must be {what} (ASCII digits)") from None
        return cls().replace(**changes)

    @property
    def kinetic_updates(self) -> bool:
        """Whether predicted meshes are made by kinetic updates (see :attr:`mesh_updates`)."""
        return self.mesh_updates in ("auto", "kinetic")

    def max_due(self, n_nodes: int) -> int | None:
        """Certificates due in a kinetic update's window at most, for a mesh of ``n_nodes`` nodes, before the
        predicted mesh is triangulated anew instead (:meth:`topochannel.mesh.Mesh.moved`): with ``"auto"``
        :data:`AUTO_REBUILD_DUE` of the backend per node, with ``"kinetic"`` (and ``"rebuild"``, which makes no
        kinetic update) None (no bound).

        Parameters
        ----------
        n_nodes : int
            Nodes of the mesh to be moved.

        Returns
        -------
        int or None
            ``int(AUTO_REBUILD_DUE[mesh_backend] * n_nodes)``, rounded down; None where :attr:`mesh_updates` is not
            ``"auto"``.

        Raises
        ------
        InvalidConfigError
            For ``n_nodes`` that is not a whole number >= 0.
        """
        if not (is_finite_number(n_nodes) and int(n_nodes) == n_nodes and n_nodes >= 0):
            raise InvalidConfigError(f"n_nodes={n_nodes!r} must be a whole number >= 0")
        if self.mesh_updates != "auto":
            return None
        return int(AUTO_REBUILD_DUE[self.mesh_backend] * n_nodes)

    def __post_init__(self) -> None:
        check_option("event_mode", self.event_mode, EVENT_MODES)
        check_option("mesh_backend", self.mesh_backend, MESH_BACKENDS)
        check_option("mesh_updates", self.mesh_updates, MESH_UPDATES)
        check_option("predicted_meshes", self.predicted_meshes, PREDICTED_MESHES)
        positive = ("event_resolution", "horizon", "corner_margin")
        non_negative = ("padding", "alpha", "beta", "rebuild_delay", "min_event_gap", "time_budget")
        counts = ("hops", "max_segments", "max_expansions", "anchor_bisections", "max_nodes")
        for f in fields(self):
            v = getattr(self, f.name)
            if f.name in ("event_mode", "mesh_backend", "mesh_updates", "predicted_meshes"):
                continue
            if not is_finite_number(v):
                raise InvalidConfigError(f"{f.name}={v!r} must be a finite number")
            if f.name in counts:
                if int(v) != v:
                    raise InvalidConfigError(f"{f.name}={v!r} must be a whole number")
                if v > MAX_COUNT:
                    raise InvalidConfigError(f"{f.name}={v!r} must be at most 2**62")
                v = int(v)
            else:
                v = float(v)
            object.__setattr__(self, f.name, v)  # numpy scalars become Python numbers
            if f.name in positive and v <= 0:
                raise InvalidConfigError(f"{f.name}={v!r} must be > 0")
            if f.name in non_negative and v < 0:
                raise InvalidConfigError(f"{f.name}={v!r} must be >= 0")
            if f.name in AT_MOST and v > AT_MOST[f.name]:
                raise InvalidConfigError(f"{f.name}={v!r} must be at most {AT_MOST[f.name]:g}")
        if self.hops < 0:
            raise InvalidConfigError(f"hops={self.hops!r} must be >= 0")
        if self.max_segments < 1:
            raise InvalidConfigError(f"max_segments={self.max_segments!r} must be >= 1")
        if self.anchor_bisections < 0:
            raise InvalidConfigError(f"anchor_bisections={self.anchor_bisections!r} must be >= 0")
        if self.max_nodes < 1:
            raise InvalidConfigError(f"max_nodes={self.max_nodes!r} must be >= 1")
        if self.max_expansions < 1:
            raise InvalidConfigError(f"max_expansions={self.max_expansions!r} must be >= 1")
        if self.event_mode == "sampled" and self.horizon / self.event_resolution > MAX_EVENT_SAMPLES:
            raise InvalidConfigError(
                f"event_resolution={self.event_resolution!r} s with horizon={self.horizon!r} s makes more than "
                f"{MAX_EVENT_SAMPLES} sample times per event test; take a coarser resolution, a shorter horizon "
                "or event_mode='exact'")

    def replace(self, *args: Any, **changes: Any) -> PlannerConfig:
        """Return a copy with ``changes`` applied (validated again).

        Parameters
        ----------
        **changes
            Field values by name, each in the field's unit; a dict of them goes as ``replace(**changes)``.

        Returns
        -------
        PlannerConfig

        Raises
        ------
        InvalidConfigError
            For a field the class does not have or a value the field refuses, as the constructor; for a value given
            by position (a dict of changes not unpacked; was Python's TypeError).
        """
        if args:
            shown = reprlib.repr(args[0]) if len(args) == 1 else f"{len(args)} values"
            raise InvalidConfigError(f"replace takes fields by name (replace(horizon=10.0), or replace(**changes) "
                                     f"for a dict), got {shown} by position")
        return replace(self, **changes)

    def to_dict(self) -> dict:
        """The configuration as a plain dictionary.

        Returns
        -------
        dict of str
            Every field by name, its value a Python ``float``, ``int`` or ``str`` in the field's unit.
        """
        return asdict(self)


def check_methods(methods: str | Iterable[str]) -> tuple[str, ...]:
    """Methods from a sequence or a comma-separated string, each checked; raises :class:`InvalidConfigError` for an
    unknown, a repeated or no method.

    Parameters
    ----------
    methods : str or iterable of str
        Names from :data:`METHODS`; in a string, separated by commas, blanks around each and empty parts dropped.

    Returns
    -------
    tuple of str
        In the order given.

    Raises
    ------
    InvalidConfigError
        For no method, one that is not in :data:`METHODS` (the message lists them), or one given twice; for
        ``methods`` that are neither a str nor an iterable of them (None, a number, bytes, a dict; were Python's
        TypeError, or bytes read as the numbers of their characters).
    """
    if methods is None or isinstance(methods, (bytes, dict)) or not isinstance(methods, (str, Iterable)):
        raise InvalidConfigError(f"methods must be a str or a sequence of str (names from {', '.join(METHODS)}), "
                                 f"got {type(methods).__name__}")
    if isinstance(methods, str):
        methods = [m.strip() for m in methods.split(",") if m.strip()]
    methods = tuple(methods)
    if not methods:
        raise InvalidConfigError(f"methods: give at least one of: {', '.join(METHODS)}")
    for m in methods:
        check_option("method", m, METHODS)
    if len(set(methods)) != len(methods):
        raise InvalidConfigError(f"methods: each method once, got {', '.join(methods)}")
    return methods


_ASCII_INT = re.compile(r"[+-]?[0-9]+")
_ASCII_FLOAT = re.compile(r"[+-]?(?:[0-9]+\.?[0-9]*|\.[0-9]+)(?:[eE][+-]?[0-9]+)?|[+-]?(?:nan|inf|infinity)",
                          re.IGNORECASE)


def ascii_int(text: str) -> int:
    """``int`` of a value written in ASCII digits, as a command line gives it: Python's ``int`` also reads ``1_0``
    as 10 and other scripts' digits (``٣`` as 3), which no one means there.

    Parameters
    ----------
    text : str

    Returns
    -------
    int

    Raises
    ------
    ValueError
        For anything else (argparse turns it into its usage error).
    """
    if not _ASCII_INT.fullmatch(text.strip()):
        raise ValueError(text)
    return int(text)


def ascii_float(text: str) -> float:
    """``float`` of a value written in ASCII decimal (``-1.5``, ``2e3``, ``nan``, ``inf``), as :func:`ascii_int`.

    Parameters
    ----------
    text : str

    Returns
    -------
    float

    Raises
    ------
    ValueError
        For anything else.
    """
    if not _ASCII_FLOAT.fullmatch(text.strip()):
        raise ValueError(text)
    return float(text)


def is_whole_number(v: object) -> bool:
    """Whether ``v`` is an integer (Python's or numpy's), not a bool; a whole float is not.

    Parameters
    ----------
    v : object

    Returns
    -------
    bool
    """
    return isinstance(v, (int, np.integer)) and not isinstance(v, bool)


def is_finite_number(v: object) -> bool:
    """Whether ``v`` is a real, finite number (numpy's too), not a bool; an integer too large for a float is not.

    Parameters
    ----------
    v : object
        Anything; a 0-d array is not a number here (:func:`topochannel.scene.check_time` unwraps one).

    Returns
    -------
    bool
    """
    if isinstance(v, (bool, np.bool_)) or not isinstance(v, numbers.Real):
        return False
    try:
        return math.isfinite(v)
    except OverflowError:
        return False
