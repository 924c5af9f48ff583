"""Exception hierarchy of topochannel.

Every exception the library raises on purpose derives from :class:`TopochannelError`, so a caller can catch the
library's own failures without catching unrelated ones.
"""

from __future__ import annotations

from collections.abc import Iterable

__all__ = [
    "TopochannelError",
    "InvalidSceneError",
    "InvalidConfigError",
    "QueryError",
    "MeshError",
    "PlanningError",
    "NoPathError",
    "SearchLimitError",
    "SearchStopped",
    "check_option",
]


class TopochannelError(Exception):
    """Base class of every exception raised by topochannel.

    Every one pickles (a benchmark's worker process hands its error to the parent), whatever its own
    constructor's arguments: it is rebuilt from its message and attributes, not by calling the constructor."""

    def __reduce__(self):
        return _rebuilt, (type(self), self.args, self.__dict__)


def _rebuilt(cls: type, args: tuple, state: dict) -> TopochannelError:
    err = cls.__new__(cls)
    Exception.__init__(err, *args)
    err.__dict__.update(state)
    return err


class InvalidSceneError(TopochannelError, ValueError):
    """Bad input: a scene, an ego or a goal that cannot be planned on.

    Parameters
    ----------
    field : str
        Name of the offending field (for example ``"positions"``).
    message : str
        What is wrong with it.
    index : int, optional
        Index of the offending element, where one element is to blame.

    The three are kept as attributes of the same names.
    """

    def __init__(self, field: str, message: str, index: int | None = None):
        self.field = field
        self.index = index
        self.message = message
        where = field if index is None else f"{field}[{index}]"
        super().__init__(f"{where}: {message}")


class InvalidConfigError(TopochannelError, ValueError):
    """A planner or component configuration value is out of range or not one of the valid options."""


class QueryError(TopochannelError, ValueError):
    """A question a result cannot answer: a plan's segment it does not have, a time outside its windows, points or
    a clearance that are not numbers of the right shape and range (:meth:`topochannel.Plan.corridor`,
    :meth:`topochannel.Plan.segment_at`, :class:`topochannel.Corridor`'s methods, the funnel's
    :func:`topochannel.funnel.funnel_path` and :func:`topochannel.funnel.string_pull`); a NaN or infinite coordinate
    given to the exact predicates (:mod:`topochannel.predicates`, :func:`topochannel.geometry.segments_cross`)."""


class MeshError(TopochannelError):
    """The triangulation backend could not triangulate the points, or a mesh check passed its size bound."""


class PlanningError(TopochannelError):
    """A plan ended without a usable result; raised by :meth:`topochannel.Plan.raise_for_status`."""

    def __init__(self, status: str, reason: str):
        self.status = status
        self.reason = reason
        super().__init__(f"{status}: {reason}")


class NoPathError(TopochannelError):
    """The search exhausted the graph without reaching the goal; ``expansions`` is the work it did."""

    def __init__(self, message: str, expansions: int = 0):
        self.expansions = int(expansions)
        super().__init__(message)


class SearchLimitError(NoPathError):
    """The search stopped at its expansion limit before reaching the goal."""


class SearchStopped(TopochannelError):
    """A search reached a node it was told to stop at (:func:`topochannel.search.astar`'s ``stop``), ``node``,
    after ``expansions``: whether the goal can be reached is not known."""

    def __init__(self, node: int, expansions: int):
        super().__init__(f"the search reached node {node}, where it was to stop, after {expansions} expansions")
        self.node, self.expansions = int(node), int(expansions)


def check_option(name: str, value: str, valid: Iterable[str]) -> str:
    """Return ``value`` if it is one of ``valid``; otherwise raise an error listing the valid options.

    Parameters
    ----------
    name : str
        Name of the option, for the error.
    value : str
        The option given; anything that is not a ``str`` is refused.
    valid : iterable of str
        The options to choose from.

    Returns
    -------
    str
        ``value`` itself.

    Raises
    ------
    InvalidConfigError
        Where ``value`` is not a ``str`` among ``valid``.
    """
    valid = tuple(valid)
    if not isinstance(value, str) or value not in valid:  # not in: an array would compare element-wise
        raise InvalidConfigError(
            f"{name}={value!r} is not valid; choose one of: {', '.join(repr(v) for v in valid)}"
        )
    return value
