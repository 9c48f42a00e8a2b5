"""Cross-field checks of a validated config: each names the one key at fault.

The pydantic schema checks every value on its own (type, bounds); the rules here need
two values at once. They are declared as data, ``(key path, predicate, message)``, and
run by one checker, like the schema's own constraints.
"""

from __future__ import annotations

import itertools
from collections.abc import Callable, Iterator
from typing import Any

from ..errors import InputError
from .schema import ISOLATOR_LAW_KEYS, SOLVER_METHODS, Config, accepted_range

Locate = Callable[[tuple], tuple[str | None, int | None]]


def n_nodes(cfg: Config) -> int:
    """Number of shaft nodes the config describes."""
    shaft = cfg.machine.shaft
    return (len(shaft.elements) if shaft.elements else shaft.n_elements) + 1


def resolve_node(ref: int | str, nodes: int) -> int:
    """A node reference (index, negative from the end, or ``'mid'``) as an index."""
    if ref == "mid":
        return (nodes - 1) // 2
    return ref + nodes if ref < 0 else ref


def _rules(cfg: Config) -> Iterator[tuple[tuple, bool, Callable[[], str]]]:
    """Yield ``(key path, ok, message-if-not-ok)`` for every cross-field rule.

    The message is a callable, formatted only for a rule that fails (a study checks
    every case: the formatting of messages no one reads was most of the cost); the
    checker calls it before the generator resumes, so the loop variables are current.
    """
    m, b = cfg.machine, cfg.building
    nodes = n_nodes(cfg)
    sh = m.shaft
    yield (("machine", "shaft", "inner_diameter"), sh.inner_diameter < sh.outer_diameter,
           lambda: f"expected a value below outer_diameter ({sh.outer_diameter}), got {sh.inner_diameter}")
    for i, sec in enumerate(sh.elements or []):
        yield (("machine", "shaft", "elements", i, "inner_diameter"), sec.inner_diameter < sec.outer_diameter,
               lambda: f"expected a value below outer_diameter ({sec.outer_diameter}), got {sec.inner_diameter}")
    if sh.elements is not None:
        yield (("machine", "shaft", "elements"), len(sh.elements) > 0, lambda: "expected at least one element")
    for group, items in (("bearings", m.bearings), ("disks", m.disks)):
        taken: dict[int, int] = {}  # node -> the first item on it
        for i, item in enumerate(items):
            node = resolve_node(item.node, nodes)
            yield ((("machine", group, i, "node")), 0 <= node < nodes,
                   lambda: f"expected a node of the shaft, 0..{nodes - 1} (or -{nodes}..-1, 'mid'), got {item.node!r}")
            first = taken.setdefault(node, i)
            yield ((("machine", group, i, "node")), first == i,
                   lambda: f"expected one {group[:-1]} per node: {group}.{first} is on node {node} already "
                   f"({item.node!r} is node {node} of the {nodes}-node shaft)")
    if m.type == "rotor":
        yield (("machine", "bearings"), len(m.bearings) > 0, lambda: "expected at least one bearing (the rotor would be free)")
    fluid = any(bg.type == "fluid_film" for bg in m.bearings)
    yield (("machine", "speed_rpm"), not (fluid and m.type == "rotor" and m.speed_rpm <= 0),
           lambda: f"expected a speed > 0 with fluid-film bearings (their damping is W c/(h Omega)), got {m.speed_rpm}")
    if b.machine_floor is not None:
        yield (("building", "machine_floor"), b.machine_floor <= b.storeys,
               lambda: f"expected a floor in 1..{b.storeys} (building.storeys), got {b.machine_floor}")
    for name in ("horizontal", "vertical"):
        comp = getattr(cfg.excitation, name)
        if comp is not None:
            yield (("excitation", name), (comp.record is None) != (comp.harmonic is None),
                   lambda: "expected exactly one of 'record' or 'harmonic'")
    yield (("solver", "method"), cfg.solver.method in SOLVER_METHODS,
           lambda: f"expected one of {', '.join(sorted(SOLVER_METHODS))}, got {cfg.solver.method!r}")


def _isolator_rules(cfg: Config, locate: Locate) -> Iterator[tuple[tuple, bool, Callable[[], str]]]:
    """Each isolator's law keys (:data:`~.schema.ISOLATOR_LAW_KEYS`) that its ``type`` does
    not read are refused when given: a key is given when it has a line (or ``--set``) of
    its own, or a value other than the default. A friction pendulum takes ``period`` or
    ``radius``, not both; a pure-friction slider needs friction."""
    from ..model.isolators import ISOLATOR_TYPES

    for site in ("machine", "building"):
        spec = getattr(cfg.isolators, site)
        kind = ISOLATOR_TYPES[spec.type]
        fields = type(spec).model_fields

        def given(key: str) -> bool:
            path = ("isolators", site, key)
            where = locate(path)
            return (where[0] is not None and where != locate(path[:-1])) or getattr(spec, key) != fields[key].default

        for key in ISOLATOR_LAW_KEYS:
            yield (("isolators", site, key), key in kind.parameters or not given(key),
                   lambda: f"not a parameter of isolator type {spec.type!r} (its parameters: {', '.join(kind.parameters)})")
        if spec.type == "friction_pendulum":
            yield (("isolators", site, "radius"), not (spec.radius is not None and given("period")),
                   lambda: "expected radius or period for a friction_pendulum, not both")
        if spec.type == "pure_friction":
            yield (("isolators", site, "mu"), spec.mu > 0,
                   lambda: f"expected mu > 0 for a pure_friction isolator (it has no spring), got {spec.mu}")
        if spec.type == "edf":
            yield (("isolators", site, "damping"), spec.damping > 0,
                   lambda: "expected damping > 0 for an edf isolator (the elastomer's damper in series with the "
                           "plate makes the plate's slip a state; without it the plate's stop needs the jerk of N)")
            yield (("isolators", site, "mu"), spec.mu > 0,
                   lambda: f"expected mu > 0 for an edf isolator (a plate without friction carries nothing), got {spec.mu}")


def check(cfg: Config, locate: Locate, default_source: str) -> None:
    """Raise :class:`InputError` for the first rule that fails."""
    for path, ok, message in itertools.chain(_rules(cfg), _isolator_rules(cfg, locate)):
        if not ok:
            source, line = locate(path)
            raise InputError(message(), source or default_source, ".".join(map(str, path)), line)


def config_keys() -> list[dict[str, Any]]:
    """Every dotted config key with its unit, default and description (``rfbi keys``).

    List items appear with ``N`` for the index (``machine.disks.N.mass``); the defaults
    are those of the built-in case.
    """
    from pydantic import BaseModel
    from pydantic_core import PydanticUndefined

    defaults = Config().model_dump(mode="json")
    rows: list[dict[str, Any]] = []

    def default_at(path: list[str]) -> Any:
        node: Any = defaults
        for p in path:
            if isinstance(node, list):
                node = node[0] if node else None
            if not isinstance(node, dict) or p not in node:
                return None
            node = node[p]
        return node

    def walk(model: type[BaseModel], path: list[str]) -> None:
        for name, f in model.model_fields.items():
            here = path + [name]
            models, is_list = _models_of(f.annotation)
            extra = f.json_schema_extra or {}
            if models and not extra:
                if is_list:
                    rows.append({"key": ".".join(here), "unit": "-", "default": "see configs/paper.yaml", "accepted": "",
                                 "description": (f.description or "") + " (a list; set it whole or by index N)"})
                for sub in models:
                    walk(sub, here + (["N"] if is_list else []))
                continue
            key = ".".join(here)
            if any(r["key"] == key for r in rows):
                continue
            default = None if "N" in here else default_at(here)
            if default is None:
                default = "required" if f.default is PydanticUndefined else f.default
            rows.append({"key": key, "unit": extra.get("unit", "-"), "default": default,
                         "accepted": accepted_range(f, with_unit=False) or "", "description": f.description or ""})

    walk(Config, [])
    return rows


def _models_of(tp: Any) -> tuple[list, bool]:
    """The pydantic models inside an annotation, and whether it is a list of them."""
    import types
    import typing

    from pydantic import BaseModel

    origin = typing.get_origin(tp)
    if isinstance(tp, type) and issubclass(tp, BaseModel):
        return [tp], False
    if origin is typing.Annotated:
        return _models_of(typing.get_args(tp)[0])
    if origin is list:
        models, _ = _models_of(typing.get_args(tp)[0])
        return models, True
    if origin in (typing.Union, types.UnionType):
        out: list = []
        is_list = False
        for a in typing.get_args(tp):
            m, lst = _models_of(a)
            out += m
            is_list = is_list or lst
        return out, is_list
    return [], False
