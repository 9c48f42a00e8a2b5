"""Load a config: YAML with line numbers, ``--set`` overrides, one error form.

The loader (1) reads each YAML file keeping the line of every key, (2) deep-merges the
files and then the ``--set key=value`` overrides onto the schema's defaults, (3) validates
the result with the pydantic schema and the cross-field checks, and (4) turns the first
problem into an :class:`~rfbi_cli.errors.InputError` naming the file, line and dotted key.
"""

from __future__ import annotations

import copy
import difflib
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml
from pydantic import BaseModel, ValidationError

from ..errors import InputError
from .schema import Config, accepted_range

Path_ = tuple[Any, ...]  # a key path: str keys and int list indices


@dataclass
class Provenance:
    """Where each key path came from: ``(source, line)``; the last writer wins."""

    where: dict[Path_, tuple[str, int | None]] = field(default_factory=dict)

    def locate(self, path: Sequence[Any]) -> tuple[str | None, int | None]:
        path = tuple(path)
        for n in range(len(path), 0, -1):
            if path[:n] in self.where:
                return self.where[path[:n]]
        return (None, None)


def dotted(path: Sequence[Any]) -> str:
    """``('machine', 'bearings', 1, 'node') -> 'machine.bearings.1.node'``."""
    return ".".join(str(p) for p in path)


# --------------------------------------------------------------------------- YAML


class _LineLoader(yaml.SafeLoader):
    """A safe loader that refuses duplicate keys (a silent override is a bug)."""


def _construct_mapping(loader: _LineLoader, node: yaml.MappingNode, deep: bool = False) -> dict:
    seen: dict[Any, int] = {}
    for key_node, _ in node.value:
        key = loader.construct_object(key_node, deep=deep)
        if key in seen:
            raise InputError(
                f"duplicate key (first given on line {seen[key]})",
                loader.name, str(key), key_node.start_mark.line + 1,
            )
        seen[key] = key_node.start_mark.line + 1
    return yaml.SafeLoader.construct_mapping(loader, node, deep=deep)


_LineLoader.add_constructor(yaml.resolver.BaseResolver.DEFAULT_MAPPING_TAG, _construct_mapping)


def _lines(node: yaml.Node, path: Path_, out: dict[Path_, int]) -> None:
    if isinstance(node, yaml.MappingNode):
        for k, v in node.value:
            p = path + (k.value,)
            out[p] = k.start_mark.line + 1
            _lines(v, p, out)
    elif isinstance(node, yaml.SequenceNode):
        for i, v in enumerate(node.value):
            p = path + (i,)
            out[p] = v.start_mark.line + 1
            _lines(v, p, out)


def read_yaml(path: str | Path) -> tuple[dict, dict[Path_, int]]:
    """Read a YAML mapping and the line of every key path in it."""
    src = str(path)
    try:
        text = Path(path).read_text(encoding="utf-8")
    except FileNotFoundError:
        raise InputError("file not found", src) from None
    except UnicodeDecodeError as exc:
        raw = Path(path).read_bytes()
        line = raw.count(b"\n", 0, exc.start) + 1
        raise InputError(f"expected UTF-8 text, got the byte 0x{raw[exc.start]:02x} (not a YAML text file?)",
                         src, None, line) from None
    except IsADirectoryError:
        raise InputError("expected a file, got a directory", src) from None
    except OSError as exc:
        raise InputError(f"cannot read the file ({exc.strerror})", src) from None
    try:
        loader = _LineLoader(text)
        loader.name = src
        try:
            node = loader.get_single_node()
            data = loader.construct_document(node) if node is not None else None
        finally:
            loader.dispose()
    except yaml.MarkedYAMLError as exc:
        mark = exc.problem_mark or exc.context_mark
        raise InputError(f"not valid YAML: {exc.problem}", src, None, mark.line + 1 if mark else None) from None
    if data is None:
        data = {}
    if not isinstance(data, dict):
        raise InputError(f"expected a mapping of keys at the top level, got {type(data).__name__}", src, None, 1)
    lines: dict[Path_, int] = {}
    if node is not None:
        _lines(node, (), lines)
    return data, lines


# --------------------------------------------------------------------------- merging


def deep_merge(base: dict, over: dict) -> dict:
    """Merge ``over`` into a copy of ``base``: mappings merge, everything else replaces."""
    out = copy.deepcopy(base)
    for k, v in over.items():
        if isinstance(v, dict) and isinstance(out.get(k), dict):
            out[k] = deep_merge(out[k], v)
        else:
            out[k] = copy.deepcopy(v)
    return out


def parse_set(item: str) -> tuple[list[Any], Any]:
    """Split ``key.sub=value`` into a key path and a YAML-parsed value.

    Examples
    --------
    >>> parse_set("machine.bearings.0.node=3")
    (['machine', 'bearings', 0, 'node'], 3)
    """
    if "=" not in item:
        raise InputError(f"expected KEY=VALUE, got {item!r}", "--set")
    key, text = item.split("=", 1)
    key = key.strip()
    if not key:
        raise InputError(f"expected KEY=VALUE, got {item!r}", "--set")
    try:
        value = yaml.safe_load(text) if text.strip() else None
    except yaml.YAMLError:
        value = text
    path: list[Any] = [int(p) if p.lstrip("-").isdigit() else p for p in key.split(".")]
    return path, value


def apply_set(data: dict, path: Sequence[Any], value: Any, source: str = "--set") -> None:
    """Set ``value`` at ``path`` in ``data``; the path must exist (no new keys)."""
    node: Any = data
    for i, p in enumerate(path):
        last = i == len(path) - 1
        here = dotted(path[: i + 1])
        if isinstance(node, dict):
            if p not in node:
                raise InputError(f"unknown key{_suggest(str(p), node.keys(), dotted(path[:i]))}", source, here)
            if last:
                node[p] = value
            else:
                node = node[p]
        elif isinstance(node, list):
            if not isinstance(p, int) or not -len(node) <= p < len(node):
                raise InputError(f"expected a list index in 0..{len(node) - 1}, got {p!r}", source, here)
            if last:
                node[p] = value
            else:
                node = node[p]
        else:
            raise InputError(f"{dotted(path[:i])} is a value, not a section", source, here)


def _suggest(name: str, options: Iterable[str], prefix: str = "") -> str:
    close = difflib.get_close_matches(name, [str(o) for o in options], n=1, cutoff=0.5)
    if not close:
        return ""
    full = f"{prefix}.{close[0]}" if prefix else close[0]
    return f"; did you mean '{full}'?"


# --------------------------------------------------------------------------- validation


def _field_names(model: type[BaseModel], loc: Sequence[Any]) -> list[str]:
    """The keys allowed at ``loc`` (a pydantic error location) in ``model``."""
    current: Any = model
    for part in loc:
        current = _unwrap(current, part)
        if current is None:
            return []
    if isinstance(current, type) and issubclass(current, BaseModel):
        return list(current.model_fields)
    return []


def _unwrap(tp: Any, part: Any) -> Any:
    import types
    import typing

    origin = typing.get_origin(tp)
    if origin is typing.Annotated:
        return _unwrap(typing.get_args(tp)[0], part)
    if origin in (typing.Union, types.UnionType):
        members = [a for a in typing.get_args(tp) if a is not type(None)]
        for m in members:  # a tagged union: pydantic puts the tag in the location
            if isinstance(m, type) and issubclass(m, BaseModel) and "type" in m.model_fields:
                if m.model_fields["type"].default == part or typing.get_args(m.model_fields["type"].annotation) == (part,):
                    return m
        for m in members:
            got = _unwrap(m, part)
            if got is not None:
                return got
        return None
    if origin is list:
        return typing.get_args(tp)[0] if isinstance(part, int) else None
    if isinstance(tp, type) and issubclass(tp, BaseModel):
        f = tp.model_fields.get(part)
        return f.annotation if f is not None else None
    return None


def _data_path(data: Any, loc: Sequence[Any]) -> list[Any]:
    """A pydantic error location as a key path of the data: union tags dropped."""
    out: list[Any] = []
    node: Any = data
    for part in loc:
        if isinstance(node, dict) and part in node:
            node = node[part]
        elif isinstance(node, list) and isinstance(part, int) and 0 <= part < len(node):
            node = node[part]
        elif isinstance(node, dict) and node.get("type") == part:
            continue  # the tag of a discriminated union
        else:
            node = None  # a missing key: keep it, it names the problem
        out.append(part)
    return out


#: pydantic error types of a number outside its bounds (or not finite).
_BOUND_ERRORS = {"greater_than", "greater_than_equal", "less_than", "less_than_equal", "finite_number"}


def _field_info(model: type[BaseModel], loc: Sequence[Any]) -> Any:
    """The pydantic ``FieldInfo`` at an error location, or None."""
    if not loc:
        return None
    parent: Any = model
    for part in loc[:-1]:
        parent = _unwrap(parent, part)
        if parent is None:
            return None
    parent = _unwrap(parent, "") if not (isinstance(parent, type) and issubclass(parent, BaseModel)) else parent
    if not (isinstance(parent, type) and issubclass(parent, BaseModel)):
        return None
    return parent.model_fields.get(loc[-1])


def _message(err: dict, allowed: list[str], prefix: str, info: Any = None) -> str:
    kind = err["type"]
    value = err.get("input")
    if kind in _BOUND_ERRORS:
        accepted = accepted_range(info)
        shown = value if not isinstance(value, str) else value.strip()  # '1e308' as the user typed it
        if accepted is not None:
            return f"expected a number {accepted}, got {shown}"
        if kind == "finite_number":
            return f"expected a finite number, got {shown}"
    if kind == "extra_forbidden":
        return f"unknown key{_suggest(str(err['loc'][-1]), allowed, prefix)}"
    if kind == "missing":
        return "missing required key"
    if kind == "union_tag_invalid":
        return f"expected type {err['ctx']['expected_tags']}, got {err['ctx']['tag']!r}"
    if kind == "union_tag_not_found":
        return "missing key 'type'"
    msg = err["msg"]
    for lead in ("Input should be ", "Value error, "):
        if msg.startswith(lead):
            msg = msg[len(lead):]
    return f"expected {msg}, got {value!r}"


def validate(data: dict, prov: Provenance, default_source: str = "config") -> Config:
    """Validate merged data; the first problem becomes an :class:`InputError`."""
    try:
        cfg = Config.model_validate(data)
    except ValidationError as exc:
        err = exc.errors()[0]
        path = _data_path(data, err["loc"])
        allowed = _field_names(Config, err["loc"][:-1]) if err["type"] == "extra_forbidden" else []
        info = _field_info(Config, err["loc"]) if err["type"] in _BOUND_ERRORS else None
        source, line = prov.locate(path)
        raise InputError(_message(err, allowed, dotted(path[:-1]), info), source or default_source, dotted(path),
                         line) from None
    from .checks import check

    check(cfg, lambda path: prov.locate(path), default_source)
    cfg._where = prov
    return cfg


def load_config(files: Sequence[str | Path] = (), sets: Sequence[str] = (), sections: Sequence[str] = ()) -> Config:
    """Defaults, then each file, then each ``--set KEY=VALUE``: validated. ``sections``: top-level
    keys of the files that are not the config's but their caller's (``rfbi run`` reads a case
    file's ``suite:``), left out.

    Examples
    --------
    >>> cfg = load_config(sets=["building.period=0.5"])
    >>> cfg.building.period, cfg.machine.speed_rpm
    (0.5, 880.0)
    """
    data = Config().model_dump()
    prov = Provenance()
    for f in files:
        raw, lines = read_yaml(f)
        if sections and isinstance(raw, dict):
            raw = {k: v for k, v in raw.items() if k not in sections}
            lines = {path: line for path, line in lines.items() if not path or path[0] not in sections}
        _check_known(raw, data, lines, str(f))
        data = deep_merge(data, raw)
        for path, line in lines.items():
            prov.where[path] = (str(f), line)
    for item in sets:
        path, value = parse_set(item)
        if len(path) > 1 and path[0] == "spectra" and data.get("spectra") is None:
            from .schema import Spectra

            data["spectra"] = Spectra().model_dump()  # --set spectra.KEY=V: the spectra, from their defaults
        apply_set(data, path, value)
        prov.where[tuple(path)] = ("--set", None)
    return validate(data, prov, str(files[-1]) if files else "config")


def _check_known(raw: Any, defaults: Any, lines: dict[Path_, int], source: str, path: Path_ = ()) -> None:
    """Unknown keys of a file, reported before merging (so their line is exact)."""
    if not isinstance(raw, dict) or not isinstance(defaults, dict):
        return
    for k, v in raw.items():
        if k not in defaults:
            if path and path[-1] in ("bearings", "disks") or any(isinstance(p, int) for p in path):
                continue  # list items: the schema decides (type-dependent keys)
            p = path + (k,)
            raise InputError(f"unknown key{_suggest(str(k), defaults.keys(), dotted(path))}", source, dotted(p), lines.get(p))
        _check_known(v, defaults[k], lines, source, path + (k,))
