"""Scene: the nodes a planner sees at one moment, their motion, and the ego.

Nodes are held as flat arrays (one row a node), validated on construction. Node indices are the ones every later
stage reports; helper nodes that a stage adds (the mesh's corner nodes) are numbered after them.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Callable, Sequence
from functools import cached_property

import numpy as np
from numpy.typing import ArrayLike

from .config import is_finite_number
from .errors import InvalidSceneError, QueryError

__all__ = [
    "KINDS",
    "STATIC",
    "DYNAMIC",
    "VIRTUAL",
    "MotionModel",
    "LinearMotion",
    "Scene",
    "Ego",
    "wall_pairs",
    "as_points",
    "as_point",
]

KINDS = ("static", "dynamic", "virtual")
STATIC, DYNAMIC, VIRTUAL = 0, 1, 2
_KIND_CODES = {k: i for i, k in enumerate(KINDS)}
_NAME_TYPES = {str, np.str_}  # of kind names a dictionary finds as equality would


def _kind_code(k) -> int:
    """The code of a kind given as anything but a plain str (a numpy string, say), by equality; -1 for none."""
    return KINDS.index(k) if k in KINDS else -1


def _kind_codes(kinds: list) -> np.ndarray:
    """The code of each kind name (int8), -1 for a name that is none of :data:`KINDS`."""
    if set(map(type, kinds)) <= _NAME_TYPES:  # names: one dictionary look-up each, as equality would find them
        try:
            return np.fromiter(map(_KIND_CODES.__getitem__, kinds), dtype=np.int8, count=len(kinds))
        except KeyError:
            pass
    return np.array([_KIND_CODES.get(k, -1) if type(k) is str else _kind_code(k) for k in kinds], dtype=np.int8)


def _given_codes(kinds: np.ndarray, n: int) -> np.ndarray:
    """Kind codes given as an integer array, checked: shape (N,), each an index into :data:`KINDS`; int8."""
    if kinds.shape != (n,):
        raise InvalidSceneError("kinds", f"kind codes must have shape ({n},), got {kinds.shape}")
    bad = (kinds < 0) | (kinds >= len(KINDS))
    if bad.any():
        i = int(np.argmax(bad))
        valid = ", ".join(f"{c} ({k})" for c, k in enumerate(KINDS))
        raise InvalidSceneError("kinds", f"code {int(kinds[i])} is not one of {valid}", index=i)
    return kinds.astype(np.int8)


def _first_duplicate(pos: np.ndarray) -> tuple[int, int] | None:
    """The first two nodes, in the order of (x, y), at one position (the lower index first); None where all differ.
    Only nodes that share their x with another can: those are sorted by (x, y), the rest by x alone."""
    x = pos[:, 0]
    by_x = np.argsort(x)
    tied = x[by_x[1:]] == x[by_x[:-1]]
    if not tied.any():
        return None
    keep = np.zeros(len(x), dtype=bool)
    keep[1:] |= tied
    keep[:-1] |= tied
    cand = np.sort(by_x[keep])  # in index order, so that the sort below breaks ties as one over all nodes would
    order = cand[np.lexsort((pos[cand, 1], pos[cand, 0]))]
    same = np.all(pos[order[1:]] == pos[order[:-1]], axis=1)
    if not same.any():
        return None
    j = int(np.argmax(same))
    a, b = sorted((int(order[j]), int(order[j + 1])))
    return a, b


def check_time(t: float | np.ndarray) -> float:
    """``t`` (s after the present; a 0-d array too) as a float, or :class:`QueryError` where it is not a
    finite number.

    Parameters
    ----------
    t : float or 0-d ndarray, s after the present
        A real number, numpy's too; not a bool.

    Returns
    -------
    float, s

    Raises
    ------
    QueryError
        For anything that is not a finite real number (NaN, inf, a bool, text, an array of another shape).
    """
    if isinstance(t, np.ndarray) and t.shape == ():
        t = t[()]
    if not is_finite_number(t):
        raise QueryError(f"t={t!r} must be a finite number of seconds after the present")
    return float(t)


def as_floats(value: ArrayLike, field: str) -> np.ndarray:
    """Return ``value`` as a new float array, or raise :class:`InvalidSceneError` where it holds something that is
    not a real number (text, a complex number, an integer too large for a float) or is ragged.

    Parameters
    ----------
    value : array_like, any shape, in the unit of the field
    field : str
        Name of the field, for the error.

    Returns
    -------
    ndarray of float64, the shape of ``value``
        A copy; NaN and infinite values are kept (the callers check them).

    Raises
    ------
    InvalidSceneError
        Naming ``field``, for a complex array or a value that cannot be read as real numbers.
    """
    return read_floats(value, lambda what: InvalidSceneError(field, what), copy=True)


def read_floats(value: ArrayLike, error: Callable[[str], Exception], copy: bool = False) -> np.ndarray:
    """:func:`as_floats` with an error of the caller's own kind (the mesh's :class:`~topochannel.errors.MeshError`).

    Parameters
    ----------
    value : array_like, any shape
    error : callable
        ``error(what)`` builds the exception raised, ``what`` saying what is wrong (``"must be real numbers, got
        a complex128 array"``, ``"cannot be read as numbers (...)"``).
    copy : bool
        Return a new array even where ``value`` is one of floats already.

    Returns
    -------
    ndarray of float64, the shape of ``value``
        C-contiguous (a copy where ``value`` is not); NaN and infinite values kept.

    Raises
    ------
    Exception
        ``error(what)``, for a complex array or a value that cannot be read as real numbers.
    """
    if isinstance(value, (bool, np.bool_)):  # numpy reads True as 1.0: a flag where a number goes is a mistake
        raise error(f"must be numbers, got {value!r}, a bool")
    dtype = getattr(value, "dtype", None)
    listed = dtype is None and not isinstance(value, (int, float))  # ``[True, 1.0]`` is a float array to numpy
    if listed:  # a list: what would numpy make of it?
        try:
            dtype = np.asarray(value).dtype
        except (TypeError, ValueError, OverflowError) as exc:
            raise error(f"cannot be read as numbers ({exc})") from None
    kind = getattr(dtype, "kind", "")
    if kind == "c":
        raise error(f"must be real numbers, got a {dtype} array")
    if kind in ("U", "S"):  # numpy reads "0.5" as 0.5: a field of text is a mistake, not a number
        raise error("must be numbers, got text")
    if kind == "b":
        raise error("must be numbers, got booleans")
    if kind == "O" or (listed and kind in "fiu"):  # an object array's or a list's strings and bools: numpy reads them
        flat = np.asarray(value, dtype=object).ravel().tolist()
        if any(isinstance(v, (str, bytes)) for v in flat):
            raise error("must be numbers, got text")
        if any(isinstance(v, (bool, np.bool_)) for v in flat):
            raise error("must be numbers, got booleans")
    try:
        out = np.array(value, dtype=float) if copy else np.asarray(value, dtype=float)
        return out if out.flags.c_contiguous else out.copy()  # the compiled kernels read it row by row
    except (TypeError, ValueError, OverflowError) as exc:
        raise error(f"cannot be read as numbers ({exc})") from None


def read_pairs(value: ArrayLike, error: Callable[[str], Exception]) -> np.ndarray:
    """:func:`read_floats` of rows of two: a (2,) array as one row.

    Returns
    -------
    (K, 2) float64 ndarray
        C-contiguous.

    Raises
    ------
    Exception
        ``error(what)``, as :func:`read_floats` does, and for a value that is not (2,) or (K, 2).
    """
    arr = read_floats(value, error)
    if not (arr.ndim in (1, 2) and arr.shape[-1] == 2):
        raise error(f"must be a (2,) or (K, 2) array, got shape {arr.shape}")
    return arr.reshape(-1, 2)


def read_ids(value: ArrayLike, n: int, error: Callable[[str], Exception], name: str, what: str,
             shape: tuple | None = None, low: int = 0) -> np.ndarray:
    """``value`` as an intp array of ids in [``low``, ``n``), the compiled kernels' index arrays; else ``error``.

    Parameters
    ----------
    value : array_like of int
    n : int
        Ids are below this.
    error : callable
        ``error(message)`` builds the exception raised; the message names ``name`` and says what is wrong.
    name, what : str
        The argument's name, and what its ids are of (``"mesh triangles"``, ``"nodes"``), for the message.
    shape : tuple of (int or None), optional
        The shape asked for, None for any length (default ``(None,)``: 1-D).
    low : int
        The lowest id taken (-1 for neighbour entries, where -1 is the hull).

    Returns
    -------
    (shape) intp ndarray
        ``value`` itself where it is a C-contiguous intp array already (one pass over it, of the ids as unsigned:
        about a microsecond on a channel's ids), else a new array. An empty array of any number type is taken.

    Raises
    ------
    Exception
        ``error(message)``, for a value of another shape, of numbers that are not integers (floats, bools or text:
        numpy would truncate a fraction), or holding an id out of range (numpy's indexing would wrap a negative
        one round to the end, and the kernels read past their arrays).
    """
    arr = value if type(value) is np.ndarray else None
    if arr is None:
        try:
            arr = np.asarray(value)
        except (TypeError, ValueError) as exc:
            raise error(f"{name} cannot be read as ids of the {n} {what} ({exc})") from None
    want = (None,) if shape is None else shape
    if arr.ndim != len(want) or any(w is not None and w != k for w, k in zip(want, arr.shape)):
        form = ", ".join("K" if w is None else str(w) for w in want)
        raise error(f"{name} must be a ({form}{',' if len(want) == 1 else ''}) array of ids of the {n} {what}, got "
                    f"shape {arr.shape}")
    span = f"in [{low}, {n})"
    if arr.size == 0:
        if arr.dtype.kind not in "biuf":
            raise error(f"{name} must be integer ids of the {n} {what}, got dtype {arr.dtype}")
        return np.empty(arr.shape, dtype=np.intp)
    if arr.dtype == np.intp and arr.flags.c_contiguous:
        if (arr.view(np.uintp).max() >= n) if low == 0 else not (low <= arr.min() and arr.max() < n):
            raise error(f"{name} must be ids of the {n} {what}, {span}, got {arr.min()}..{arr.max()}")
        return arr
    if arr.dtype.kind not in "iu":
        raise error(f"{name} must be integer ids of the {n} {what}, got dtype {arr.dtype}")
    lo, hi = arr.min(), arr.max()
    if lo < low or hi >= n:
        raise error(f"{name} must be ids of the {n} {what}, {span}, got {lo}..{hi}")
    return np.ascontiguousarray(arr, dtype=np.intp)


def as_points(value: ArrayLike, field: str, n: int | None = None) -> np.ndarray:
    """Return ``value`` as a finite float array of shape (n, 2), a copy, or raise :class:`InvalidSceneError`.

    Parameters
    ----------
    value : (N, 2) array_like, m (m/s for velocities)
        An empty sequence is read as (0, 2) where ``n`` is None or 0.
    field : str
        Name of the field, for the error.
    n : int, optional
        Rows required; default any number.

    Returns
    -------
    (N, 2) ndarray of float64, in the unit of ``value``

    Raises
    ------
    InvalidSceneError
        Naming ``field`` (and the row, for a value that is not finite): values that are not real numbers, another
        shape, not ``n`` rows, or a NaN or infinite value.
    """
    arr = as_floats(value, field)
    if arr.ndim == 1 and arr.size == 0 and n in (None, 0):
        arr = arr.reshape(0, 2)
    if arr.ndim != 2 or arr.shape[1] != 2:
        raise InvalidSceneError(field, f"must have shape (N, 2), got {arr.shape}")
    if n is not None and arr.shape[0] != n:
        raise InvalidSceneError(field, f"must have {n} rows (one per node), got {arr.shape[0]}")
    _check_finite(arr, field)
    return arr


def as_point(value: ArrayLike, field: str) -> np.ndarray:
    """Return ``value`` as a finite float array of shape (2,), a copy, or raise :class:`InvalidSceneError`.

    Parameters
    ----------
    value : (2,) array_like, m
    field : str
        Name of the field, for the error.

    Returns
    -------
    (2,) ndarray of float64, m

    Raises
    ------
    InvalidSceneError
        Naming ``field``: values that are not real numbers, another shape, or a NaN or infinite value.
    """
    arr = as_floats(value, field)
    if arr.shape != (2,):
        raise InvalidSceneError(field, f"must be a point (x, y), got shape {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise InvalidSceneError(field, f"must be finite, got {arr.tolist()}")
    return arr


def _check_finite(arr: np.ndarray, field: str) -> None:
    bad = ~np.isfinite(arr)
    if bad.any():
        row = int(np.argwhere(bad)[0][0])
        raise InvalidSceneError(field, f"must be finite, got {arr[row].tolist()}", index=row)


def read_only_state(obj: object, state: dict) -> None:
    """``__setstate__`` of an object whose arrays are read-only: a pickle or a deep copy brings them back writeable.

    Parameters
    ----------
    obj : object
        The object being restored; ``state`` goes into its ``__dict__``.
    state : dict
        Its attributes by name; every ndarray among them is made read-only, in place.

    Returns
    -------
    None
    """
    for v in state.values():
        if isinstance(v, np.ndarray):
            v.flags.writeable = False
    obj.__dict__.update(state)


class MotionModel(ABC):
    """How node positions evolve with time, relative to the scene's present (t = 0).

    A planner asks only for positions at given times; models that are linear also expose their velocities, which
    lets the planner compute event times and portal intervals in closed form.
    """

    @abstractmethod
    def positions_at(self, t: float) -> np.ndarray:
        """Positions (N, 2) in m at time ``t`` in s after the present.

        Parameters
        ----------
        t : float, s after the present

        Returns
        -------
        (N, 2) ndarray of float64, m
        """

    @property
    def linear_velocities(self) -> np.ndarray | None:
        """Velocities (N, 2) in m/s if the motion is linear in time, else None."""
        return None


class LinearMotion(MotionModel):
    """Constant-velocity motion: ``p(t) = p0 + v * t``.

    Parameters
    ----------
    positions : (N, 2) array, m
    velocities : (N, 2) array, m/s
    """

    def __init__(self, positions: np.ndarray, velocities: np.ndarray):
        self.positions = np.asarray(positions, dtype=float)
        self.velocities = np.asarray(velocities, dtype=float)

    def positions_at(self, t: float) -> np.ndarray:
        """Positions ``p0 + v * t`` (N, 2) in m at time ``t`` in s after the present.

        Parameters
        ----------
        t : float, s after the present
            Negative times extrapolate back.

        Returns
        -------
        (N, 2) ndarray of float64, m
            A new array.
        """
        return self.positions + self.velocities * float(t)

    @property
    def linear_velocities(self) -> np.ndarray:
        """The constant velocities ``v``, (N, 2) in m/s (the array the model holds, not a copy)."""
        return self.velocities


def wall_pairs(walls: ArrayLike | None, n: int) -> tuple[np.ndarray | None, str, int | None]:
    """Walls (node pairs) among ``n`` nodes as a (W, 2) intp array, ``(array, "", None)``; or ``(None, what is
    wrong, the index of the wall at fault or None)`` for another shape or type, an id outside 0..n-1, or a wall
    from a node to itself. Shared by :class:`Scene` and :class:`topochannel.mesh.Mesh`, each with its own error.

    Parameters
    ----------
    walls : (W, 2) int array_like or None
        Node index pairs; None or an empty array for no walls.
    n : int
        Number of nodes.

    Returns
    -------
    array : (W, 2) intp ndarray or None
        The walls ((0, 2) for none), the input itself where it is an intp array already; None where they are
        refused.
    why : str
        What is wrong with them; ``""`` where nothing is.
    index : int or None
        The row of the wall at fault, where one is to blame.
    """
    if walls is None:
        return np.empty((0, 2), dtype=np.intp), "", None
    try:
        arr = np.asarray(walls)
    except ValueError:  # ragged
        return None, "must be an integer array of shape (W, 2), got rows of different lengths", None
    if arr.size == 0:
        return np.empty((0, 2), dtype=np.intp), "", None
    if arr.ndim != 2 or arr.shape[1] != 2 or not np.issubdtype(arr.dtype, np.integer):
        return None, f"must be an integer array of shape (W, 2), got {arr.dtype} {arr.shape}", None
    bad = (arr < 0) | (arr >= n)
    if bad.any():
        i = int(np.argwhere(bad)[0][0])
        return None, f"names node {arr[i].tolist()} outside 0..{n - 1}", i
    loops = arr[:, 0] == arr[:, 1]
    if loops.any():
        i = int(np.argmax(loops))
        return None, f"joins node {arr[i, 0]} to itself", i
    return arr.astype(np.intp, copy=False), "", None


_NOT_REAL = (str, bytes, complex, np.complexfloating)  # what compares as a coordinate, or reads as one, but is none

class Scene:
    """The nodes of an environment at the present time.

    Parameters
    ----------
    positions : (N, 2) array_like, m
        Node centres.
    velocities : (N, 2) array_like, m/s
        Node velocities; zero for static and virtual nodes.
    radii : (N,) array_like, m
        Node radii, >= 0.
    kinds : sequence of str, length N, or (N,) integer array
        Each ``"static"``, ``"dynamic"`` or ``"virtual"`` (a node placed on a drivable-area boundary); or their
        codes, the index into :data:`KINDS` (0 static, 1 dynamic, 2 virtual), as :attr:`kind_codes` holds them:
        what a perception stack's class ids map to, and cheaper to read than names (a loop that builds a scene
        each cycle can pass the last scene's ``kind_codes``).
    area : (xmin, ymin, xmax, ymax), m, optional
        The working area: start and goal must lie in it. Default: the bounding box of the nodes grown by 5% of its
        size (at least 1 m) on every side.
    walls : (W, 2) int array_like, optional
        Pairs of node indices joined by a boundary segment that no channel or path may cross: consecutive virtual
        nodes of one boundary, as :func:`topochannel.boundary.boundary_nodes` returns them (its ids count from its
        own first node: add the number of rows before the boundary's in ``positions``), or the outline of a box's
        footprint nodes.
    motion : MotionModel, optional
        How the nodes move; default :class:`LinearMotion` with ``velocities``.

    The scene keeps read-only copies of what it was given and checked: ``positions``, ``velocities``, ``radii``,
    ``kind_codes``, ``area``, ``walls``, and ``linear_velocities``, the motion model's velocities as they were when
    the scene was made (None for a model that is not linear), which are what the planners predict with.

    Raises
    ------
    InvalidSceneError
        For NaN or infinite values, mismatched shapes, negative radii, unknown kinds, duplicate positions, moving
        static or virtual nodes, an empty scene, or walls that name missing nodes; the same of a linear ``motion``'s
        velocities.
    """

    def __init__(
        self,
        positions: ArrayLike,
        velocities: ArrayLike,
        radii: ArrayLike,
        kinds: Sequence[str] | np.ndarray,
        *,
        area: Sequence[float] | None = None,
        walls: ArrayLike | None = None,
        motion: MotionModel | None = None,
    ) -> None:
        pos = as_points(positions, "positions")
        n = pos.shape[0]
        if n < 1:
            raise InvalidSceneError("positions", "a scene needs at least 1 node")
        vel = as_points(velocities, "velocities", n)
        rad = as_floats(radii, "radii")
        if rad.shape != (n,):
            raise InvalidSceneError("radii", f"must have shape ({n},), got {rad.shape}")
        if not np.all(np.isfinite(rad)):
            i = int(np.argwhere(~np.isfinite(rad))[0][0])
            raise InvalidSceneError("radii", f"must be finite, got {rad[i]}", index=i)
        if np.any(rad < 0):
            i = int(np.argwhere(rad < 0)[0][0])
            raise InvalidSceneError("radii", f"must be >= 0, got {rad[i]}", index=i)
        if isinstance(kinds, str):
            raise InvalidSceneError("kinds", "must be a sequence of kind names, not one string")
        if isinstance(kinds, np.ndarray) and kinds.dtype.kind in "iu":
            codes = _given_codes(kinds, n)
        else:
            try:
                kinds = list(kinds)
            except TypeError:
                raise InvalidSceneError("kinds", f"must be a sequence of kind names, got {type(kinds).__name__}") \
                    from None
            if len(kinds) != n:
                raise InvalidSceneError("kinds", f"must have {n} entries (one per node), got {len(kinds)}")
            if kinds and all(isinstance(k, (int, np.integer)) and not isinstance(k, (bool, np.bool_))
                             for k in kinds):
                codes = _given_codes(np.array(kinds), n)  # codes as a list of Python ints
            else:
                codes = _kind_codes(kinds)
            if codes.min() < 0:
                i = int(np.argmax(codes < 0))
                code_like = isinstance(kinds[i], (int, np.integer))
                codes_too = " (codes 0-2 are read where every entry is one)" if code_like else ""
                raise InvalidSceneError("kinds", f"{kinds[i]!r} is not one of {', '.join(KINDS)}{codes_too}", index=i)
        lin = None
        if motion is not None:
            if not isinstance(motion, MotionModel):
                raise InvalidSceneError("motion", f"must be a MotionModel, got {type(motion).__name__}")
            if motion.linear_velocities is not None:
                lin = as_points(motion.linear_velocities, "motion.linear_velocities", n)
        for field, v in (("velocities", vel), ("motion.linear_velocities", lin)):
            if v is None:
                continue
            moving = ((v[:, 0] != 0.0) | (v[:, 1] != 0.0)) & (codes != DYNAMIC)  # by column: any(axis=1) is slower
            if moving.any():
                i = int(np.argmax(moving))
                raise InvalidSceneError(
                    field, f"a {KINDS[codes[i]]} node must have zero velocity, got {v[i].tolist()}", index=i
                )
        pair = _first_duplicate(pos)
        if pair is not None:
            a, b = pair
            raise InvalidSceneError("positions", f"duplicates the position of node {a}: {pos[b].tolist()}", index=b)

        self.positions = pos
        self.velocities = vel
        self.radii = rad
        self.kind_codes = codes
        self.area = self._check_area(area, pos)
        self.walls = self._check_walls(walls, n)
        self.motion = motion if motion is not None else LinearMotion(pos, vel)
        self.linear_velocities = vel if motion is None else lin
        for arr in (self.positions, self.velocities, self.radii, self.kind_codes, self.area, self.walls, lin):
            if arr is not None:
                arr.flags.writeable = False

    __setstate__ = read_only_state

    @staticmethod
    def _check_area(area, pos: np.ndarray) -> np.ndarray:
        if area is None:
            lo, hi = pos.min(axis=0), pos.max(axis=0)
            with np.errstate(over="ignore", invalid="ignore"):  # nodes near +-1e308: refused below, not warned of
                grow = np.maximum(0.05 * (hi - lo), 1.0)
                box = np.concatenate([lo - grow, hi + grow])
            if not np.all(np.isfinite(box)):
                raise InvalidSceneError("area", "the default, the nodes' bounding box grown by 5%, is past the "
                                                f"floats (nodes from {lo.tolist()} to {hi.tolist()} m): give an area")
            return box
        arr = as_floats(area, "area")
        if arr.shape != (4,):
            raise InvalidSceneError("area", f"must be (xmin, ymin, xmax, ymax), got shape {arr.shape}")
        if not np.all(np.isfinite(arr)):
            raise InvalidSceneError("area", f"must be finite, got {arr.tolist()}")
        if not (arr[0] < arr[2] and arr[1] < arr[3]):
            raise InvalidSceneError("area", f"needs xmin < xmax and ymin < ymax, got {arr.tolist()}")
        return arr

    @staticmethod
    def _check_walls(walls, n: int) -> np.ndarray:
        arr, why, i = wall_pairs(walls, n)
        if arr is None:
            raise InvalidSceneError("walls", why, index=i)
        return arr.copy() if np.shares_memory(arr, np.asarray(walls)) else arr

    @property
    def n(self) -> int:
        """Number of nodes."""
        return self.positions.shape[0]

    @cached_property
    def kinds(self) -> tuple[str, ...]:
        """Kind name of each node (made on first read, then kept)."""
        return tuple(map(KINDS.__getitem__, self.kind_codes.tolist()))

    def positions_at(self, t: float) -> np.ndarray:
        """Node positions (N, 2), m, at ``t`` s after the present, by the scene's motion model.

        Parameters
        ----------
        t : float, s after the present

        Returns
        -------
        (N, 2) ndarray, m
            What the motion model's ``positions_at`` returns.

        Raises
        ------
        QueryError
            For a ``t`` that is not a finite number (NaN, a bool, text, an array).
        """
        return self.motion.positions_at(check_time(t))

    def contains(self, point: ArrayLike) -> bool:
        """Whether ``point`` (2,), m, lies in the working area (boundary included).

        Parameters
        ----------
        point : (2,) array_like, m
            A NaN coordinate lies in no area.

        Returns
        -------
        bool

        Raises
        ------
        InvalidSceneError
            For a point that is not two real numbers (was Python's ValueError or TypeError).
        """
        try:
            x, y = point
            if isinstance(x, _NOT_REAL) or isinstance(y, _NOT_REAL):
                raise TypeError
            a = self.area
            return bool(a[0] <= x <= a[2] and a[1] <= y <= a[3])
        except (TypeError, ValueError):
            raise InvalidSceneError("point", f"must be two real numbers, got {point!r}") from None

    def check_point(self, point: ArrayLike, field: str) -> np.ndarray:
        """Validate a start or goal point (2,), m: finite and inside the working area; returned as floats.

        Parameters
        ----------
        point : (2,) array_like, m
        field : str
            Name of the point (``"ego.position"``, ``"goal"``), for the error.

        Returns
        -------
        (2,) ndarray of float64, m
            A copy.

        Raises
        ------
        InvalidSceneError
            Naming ``field``, for a point that is not two finite numbers or lies outside the area.
        """
        p = as_point(point, field)
        if not self.contains(p):
            raise InvalidSceneError(field, f"{p.tolist()} lies outside the working area {self.area.tolist()}")
        return p

    def __repr__(self) -> str:
        counts = np.bincount(self.kind_codes, minlength=3)
        return (
            f"Scene(n={self.n}: {counts[STATIC]} static, {counts[DYNAMIC]} dynamic, {counts[VIRTUAL]} virtual; "
            f"{len(self.walls)} walls; area={self.area.tolist()})"
        )


class Ego:
    """The vehicle or robot being planned for.

    Parameters
    ----------
    position : (2,) array_like, m
    speed : float, m/s
        Constant travel speed, > 0.
    radius : float, m
        Radius of the ego's disc, >= 0.
    """

    __slots__ = ("_position", "_speed", "_radius")

    def __getstate__(self) -> dict:
        return {"position": self._position, "speed": self._speed, "radius": self._radius}

    def __setstate__(self, state: dict) -> None:
        for name, value in state.items():  # through the setters: the position read-only again
            setattr(self, name, value)

    def __init__(self, position: ArrayLike, speed: float, radius: float) -> None:
        self.position = position
        self.speed = speed
        self.radius = radius

    # Each field is checked when set, so an ego updated from odometry in a loop is refused at the update.
    @property
    def position(self) -> np.ndarray:
        """(2,) read-only array, m."""
        return self._position

    @position.setter
    def position(self, value: ArrayLike) -> None:
        """Set the position from a (2,) array_like in m, checked (:class:`InvalidSceneError`) and kept read-only."""
        p = as_point(value, "ego.position")
        p.flags.writeable = False
        self._position = p

    @property
    def speed(self) -> float:
        """m/s, > 0."""
        return self._speed

    @speed.setter
    def speed(self, value: float) -> None:
        """Set the speed in m/s, checked: a finite number > 0, else :class:`InvalidSceneError`."""
        self._speed = as_positive(value, "ego.speed", strict=True)

    @property
    def radius(self) -> float:
        """m, >= 0."""
        return self._radius

    @radius.setter
    def radius(self, value: float) -> None:
        """Set the radius in m, checked: a finite number >= 0, else :class:`InvalidSceneError`."""
        self._radius = as_positive(value, "ego.radius", strict=False)

    def __repr__(self) -> str:
        return f"Ego(position={self.position.tolist()}, speed={self.speed}, radius={self.radius})"


def as_positive(value: float, field: str, strict: bool) -> float:
    """Return ``value`` as a finite float, > 0 where ``strict`` and >= 0 otherwise, or raise
    :class:`InvalidSceneError` naming ``field``.

    Parameters
    ----------
    value : float, in the unit of the field (m, m/s or s)
        A real number; a complex number, text, a bool or an array (even of one element) is refused.
    field : str
        Name of the field, for the error.
    strict : bool
        Whether 0 is refused.

    Returns
    -------
    float, in the unit of ``value``

    Raises
    ------
    InvalidSceneError
        Naming ``field``: a value that is not a real number, not finite, negative, or 0 where ``strict``.
    """
    try:
        if (isinstance(value, (complex, np.complexfloating, str, bytes, np.str_, np.bytes_, bool, np.bool_))
                or np.ndim(value) > 0):
            raise TypeError  # float() would drop an imaginary part, read "2" as 2, True as 1 or an array of one as
            # its element
        v = float(value)
    except (TypeError, ValueError, OverflowError):
        flag = ", a bool" if isinstance(value, (bool, np.bool_)) else ""
        raise InvalidSceneError(field, f"must be a finite number, got {value!r}{flag}") from None
    if not np.isfinite(v):
        raise InvalidSceneError(field, f"must be finite, got {v}")
    if (strict and v <= 0) or v < 0:
        raise InvalidSceneError(field, f"must be {'>' if strict else '>='} 0, got {v}")
    return v
