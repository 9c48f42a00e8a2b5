"""Shards: deterministic, disjoint slices of a study's runs, balanced by expected cost.

``rfbi sweep STUDY --shard K/N`` runs the K-th of N slices. A slice is a set of *units*
(runs, :mod:`.ids`); the rows a unit fills go with it (``fixed`` fills one row per
friction coefficient from one run), so no run is ever computed by two shards. Units are
assigned by the greedy longest-processing-time rule: sorted by decreasing expected cost
(ties by unit id, so the order is the same on every machine), each goes to the shard with
the least total cost so far (ties to the lowest K). The union of the N shards is the
whole study, whatever N.

The expected cost of a unit (:func:`unit_cost`) is a factor of its configuration times
the length of its excitation window [s]:

==============================  ======  ===========================================
configuration                   factor  why
==============================  ======  ===========================================
``fixed``                       1       no isolator: no events, one phase
``rotor-structure-rfbi``        2       one isolator: stick-slip events
``rotor-rfbi-structure``        2       one isolator
``rotor-rfbi-structure-rfbi``   4       two isolators: about twice the events
==============================  ======  ===========================================

(measured on ``studies/friction.yaml``, 20 s of El Centro: mean solver times 0.11, 0.26,
0.30 and 0.51 s per run, in the order of the table). The window is the
seconds a run integrates (``UnitTask.window_s``: ``excitation.duration`` cut short by the
end of the record, so that the records of a suite run whole count by their own lengths and
the long ones are dispatched first); a task without it counts ``excitation.duration``, and
``null`` (the whole record) as :data:`WHOLE_RECORD_S`. The
model ignores what a worker's caches save (runs sharing a building share its phase
decompositions), so measured shard times spread more than the expected costs.
"""

from __future__ import annotations

from collections.abc import Mapping

from ..errors import InputError
from ..model.system import CONFIGURATIONS

#: Expected cost per second of excitation, by configuration (see the module docstring):
#: each isolator it has doubles it.
CONFIGURATION_COST: dict[str, float] = {name: 2.0 ** sum(flags) for name, flags in CONFIGURATIONS.items()}
#: The duration counted for a window that takes the whole record [s].
WHOLE_RECORD_S = 60.0


def parse_shard(spec: str, param: str = "shard") -> tuple[int, int]:
    """``"K/N"`` as ``(K, N)``, 1 <= K <= N.

    Examples
    --------
    >>> parse_shard("2/4")
    (2, 4)
    >>> parse_shard("5/4")
    Traceback (most recent call last):
    ...
    rfbi_cli.errors.InputError: shard: expected K/N with 1 <= K <= N, got '5/4'
    """
    k_text, sep, n_text = spec.partition("/")
    try:
        k, n = int(k_text), int(n_text)
    except ValueError:
        k = n = 0
    if not sep or n < 1 or not 1 <= k <= n:
        raise InputError(f"expected K/N with 1 <= K <= N, got {spec!r}", param=param)
    return k, n


def unit_cost(configuration: str, duration_s: float | None) -> float:
    """Expected cost of one run: the configuration's factor times its window [s].

    Examples
    --------
    >>> unit_cost("fixed", 20.0), unit_cost("rotor-rfbi-structure-rfbi", 2.0)
    (20.0, 8.0)
    """
    duration = WHOLE_RECORD_S if duration_s is None else float(duration_s)
    return CONFIGURATION_COST.get(configuration, max(CONFIGURATION_COST.values())) * duration


def task_costs(tasks: Mapping[str, object]) -> dict[str, float]:
    """The expected cost of every unit of a plan (``unit id -> UnitTask``)."""
    out = {}
    for uid, task in tasks.items():
        window = getattr(task, "window_s", None)
        if window is None:
            window = task.config.excitation.duration  # type: ignore[attr-defined]
        out[uid] = unit_cost(task.configuration, window)  # type: ignore[attr-defined]
    return out


def assign(costs: Mapping[str, float], n: int) -> list[list[str]]:
    """Split units into ``n`` disjoint lists by the longest-processing-time rule.

    Parameters
    ----------
    costs
        Expected cost of each unit, by unit id.
    n
        Number of shards.

    Returns
    -------
    list of list of str
        The unit ids of shard K at index K - 1, each in assignment order.

    Examples
    --------
    >>> assign({"a": 5.0, "b": 3.0, "c": 3.0, "d": 1.0, "e": 1.0, "f": 1.0}, 2)
    [['a', 'd', 'e'], ['b', 'c', 'f']]
    """
    if n < 1:
        raise ValueError("n must be >= 1")
    loads = [0.0] * n
    shards: list[list[str]] = [[] for _ in range(n)]
    for uid in sorted(costs, key=lambda u: (-costs[u], u)):
        k = min(range(n), key=lambda i: (loads[i], i))
        shards[k].append(uid)
        loads[k] += costs[uid]
    return shards


def shard_units(tasks: Mapping[str, object], k: int, n: int) -> set[str]:
    """The unit ids of shard ``k`` (1-based) of ``n`` of a plan's tasks."""
    return set(assign(task_costs(tasks), n)[k - 1])
