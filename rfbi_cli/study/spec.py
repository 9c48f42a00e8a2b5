"""Study files: the schema (pydantic, as data) and the loader that resolves every case.

A study names a base config, fixed overrides, the configurations to run, the outputs
to keep and a sweep (:mod:`.expand`) over any dotted key that ``rfbi run --set``
accepts. Loading checks everything before any case runs: unknown keys, unknown parameter
names (with the nearest valid name), wrong types, empty ranges and physically invalid
values each give one error naming the study file, the line and the key. A study may
also carry design gates under ``checks:`` (:mod:`.check`), validated here too.
"""

from __future__ import annotations

import hashlib
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Literal

from pydantic import BaseModel, ConfigDict, Field, ValidationError

from ..config import Config
from ..config.schema import Spectra
from ..config.loader import Provenance, _data_path, _field_names, _message, apply_set, deep_merge, dotted, read_yaml, validate
from ..errors import InputError
from ..model.system import CONFIGURATIONS
from ..outputs import ALWAYS_KEPT, COLUMNS, KEY_NAMES, OUTPUT_NAMES, equipment_column, output_columns
from .expand import Case, Expander, duplicate_cases

#: A study of more cases than this needs ``max_cases:`` in the file or ``--yes``.
LARGE_STUDY = 100_000
#: Expansion and validation show a progress bar beyond this many cases.
PROGRESS_FROM = 5_000

#: The configurations a study may name: those of the model (:data:`~rfbi_cli.model.system.CONFIGURATIONS`).
ConfigurationName = Literal[tuple(CONFIGURATIONS)]  # type: ignore[valid-type]


class StudySpec(BaseModel):
    """The keys of a study file."""

    model_config = ConfigDict(extra="forbid")

    name: str | None = Field(None, description="study name (default: the file's stem); names the results directory")
    description: str = Field("", description="free text")
    base: list[str] = Field(default_factory=list, description="config file(s) under the study, relative to it")
    set: dict[str, Any] = Field(default_factory=dict, description="fixed overrides: dotted key -> value")
    configurations: list[ConfigurationName] = Field(default_factory=lambda: list(CONFIGURATIONS), min_length=1)
    outputs: list[str] | None = Field(None, description="peak columns to keep (default: all)")
    histories: bool = Field(False, description="also write every case's time histories")
    spectra: Spectra | None = Field(None, description="floor response spectra of every run: {periods, damping, "
                                    "locations} (default: the base config's spectra section; none)")
    time_limit: float = Field(600.0, gt=0, description="per-case wall-time limit [s]")
    sweep: Any = Field(None, description="grid / zip / cases (see rfbi_cli.study.expand)")
    max_cases: int | None = Field(None, ge=1, description=f"the most cases the sweep may expand to (a study over "
                                  f"{LARGE_STUDY:,} cases needs it, or --yes)")
    checks: Any = Field(None, description="design gates: a list of {max, min, where, name} (see rfbi_cli.study.gates)")
    suite: Any = Field(None, description="records to run every case on, and their scaling (see rfbi_cli.study.suite)")


@dataclass
class Study:
    """A loaded, validated study: its spec, its text, its cases and their configs.

    ``configs[i]`` is the resolved config of ``cases[i]``, validated once by
    :func:`load_study` (schema and cross-field checks); a plan and its workers use it as
    it is, without validating it again.
    """

    path: Path
    text: str
    spec: StudySpec
    lines: dict[tuple, int]
    cases: list[Case]
    base_data: dict = field(repr=False)
    base_prov: Provenance = field(repr=False)
    configs: list[Config] = field(default_factory=list, repr=False)
    suite: Any = field(default=None, repr=False)  # a StudySuite (rfbi_cli.study.suite), or None

    def overrides(self, case: Case) -> list[tuple[str, Any, int | None]]:
        """The config overrides of one case, ``(key, value, line)``: its swept values, and
        for the record axis (``record``) the record's components with their factors."""
        out = []
        for key, value in case.items():
            if key == "record" and self.suite is not None:
                out += [(k, v, self.suite.line) for k, v in self.suite.overrides[value].items()]
            else:
                out.append((key, value, self.param_line(key)))
        return out

    @property
    def name(self) -> str:
        return self.spec.name or self.path.stem

    @property
    def parameters(self) -> list[str]:
        """Swept parameter names, in order of first appearance."""
        seen: dict[str, None] = {}
        for c in self.cases:
            for k in c:
                seen.setdefault(k, None)
        return list(seen)

    @property
    def gates(self) -> list:
        """The design gates of ``checks:`` (:class:`~rfbi_cli.study.gates.Gate`)."""
        from .gates import gates_from_checks

        return gates_from_checks(self.spec.checks, str(self.path), self.lines)

    @property
    def checksum(self) -> str:
        return hashlib.sha256(self.text.encode()).hexdigest()

    def param_line(self, name: str) -> int | None:
        """The first line of the sweep that names parameter ``name`` (cached per name)."""
        cache = self.__dict__.setdefault("_param_lines", {})
        if name not in cache:
            cache[name] = self._param_line(name)
        return cache[name]

    def _param_line(self, name: str) -> int | None:
        best = None
        for path, line in self.lines.items():
            if path and path[0] == "sweep" and path[-1] == name:
                best = line if best is None else min(best, line)
        return best

    def case_config(self, case: Case, base: Config | None = None) -> Config:
        """The resolved config of one case: defaults, base files, ``set``, the case.

        Given ``base`` (the validated config of defaults, base files and ``set``), only the
        case's overrides are validated, each as an assignment to a copy of the sections on
        its path (:func:`_override`), then the cross-field checks run: the same config as a
        whole validation, at a fraction of its cost. Anything it cannot do so (a key that is
        not a field, a value the schema refuses) takes the whole path, whose error names the
        key and line.
        """
        if base is not None:
            cfg = _fast_case_config(self, case, base)
            if cfg is not None:
                return cfg
        data = _copy(self.base_data)
        prov = Provenance(dict(self.base_prov.where))
        src = str(self.path)
        for key, value in self.spec.set.items():
            _apply(data, prov, key, value, src, self.lines.get(("set", key)))
        for key, value, line in self.overrides(case):
            _apply(data, prov, key, _copy(value) if isinstance(value, dict) else value, src, line)
        return validate(data, prov, src)


def _fast_case_config(study: Study, case: Case, base: Config) -> Config | None:
    """``base`` with the case's overrides assigned (validated field by field), cross-field
    checks run; None when the whole validation must say what is wrong."""
    from collections import ChainMap

    from ..config.checks import check

    cfg = base
    where: dict = {}
    src = str(study.path)
    seen = study.__dict__.setdefault("_validated", {})  # (key, value) -> the value as validated
    # (id(section), key, value) -> (section, the section with the override): the cases that
    # override a section alike share one copy of it (a 100 x 100 grid makes 200 sections, not
    # 20,000), so that what is computed per section (its JSON for the unit ids) is done once
    sections = study.__dict__.setdefault("_sections", {})
    fields = type(cfg).model_fields
    try:
        for key, value, line in study.overrides(case):
            path = _key_path(key)
            vkey = (key, _value_key(value))
            head = path[0]
            if len(path) > 1 and isinstance(head, str) and head in fields and not isinstance(value, (dict, list)):
                section = getattr(cfg, head)
                skey = (id(section), vkey)
                hit = sections.get(skey)
                if hit is None or hit[0] is not section:
                    hit = sections[skey] = (section, _override(section, path[1:], value, seen.get(vkey, _UNSEEN)))
                cfg = _with(cfg, head, hit[1])
            else:
                cfg = _override(cfg, path, value, seen.get(vkey, _UNSEEN))
            if vkey not in seen and not isinstance(value, (dict, list)):
                seen[vkey] = getattr(_leaf_parent(cfg, path), path[-1])
            where[path] = (src, line)
    except (ValidationError, _NotAField):
        return None
    prov = Provenance(ChainMap(where, study.base_prov.where) if where else study.base_prov.where)  # type: ignore[arg-type]
    check(cfg, prov.locate, src)
    cfg._where = prov
    return cfg


class _NotAField(Exception):
    """A key path the fast override cannot follow (the whole validation reports it)."""


_UNSEEN = object()
_KEY_PATHS: dict[str, tuple] = {}


def _key_path(key: str) -> tuple:
    path = _KEY_PATHS.get(key)
    if path is None:
        path = _KEY_PATHS[key] = tuple(int(p) if p.lstrip("-").isdigit() else p for p in str(key).split("."))
    return path


def _value_key(value: Any) -> Any:
    """A scalar value as a cache key (its type too: 1 and 1.0 and True are not one value)."""
    if isinstance(value, (dict, list)):
        return id(value)
    return (type(value), value)


def _leaf_parent(node: Any, path: tuple) -> Any:
    for p in path[:-1]:
        node = node[p] if isinstance(node, list) else getattr(node, p)
    return node


def shallow_copy(model: BaseModel) -> BaseModel:
    """A shallow copy of a validated model (what ``model_copy()`` makes, without its
    generic machinery: a new instance sharing the field values; fields set and private
    attributes copied)."""
    out = model.__class__.__new__(model.__class__)
    object.__setattr__(out, "__dict__", dict(model.__dict__))
    object.__setattr__(out, "__pydantic_fields_set__", set(model.__pydantic_fields_set__))
    object.__setattr__(out, "__pydantic_extra__", None)
    private = model.__pydantic_private__
    object.__setattr__(out, "__pydantic_private__", None if private is None else dict(private))
    return out


def _with(model: BaseModel, name: str, value: Any) -> BaseModel:
    """A shallow copy of ``model`` with field ``name`` set to ``value`` (already validated)."""
    out = shallow_copy(model)
    object.__setattr__(out, name, value)
    return out


def _override(node: Any, path: tuple, value: Any, validated: Any = _UNSEEN) -> Any:
    """A copy of ``node`` with ``value`` at ``path``: the models and lists on the path
    copied (shallow), the last field assigned (and so validated: ``validate_assignment``),
    or set as ``validated`` when the same value was validated there before."""
    head, rest = path[0], path[1:]
    if isinstance(node, BaseModel):
        if not isinstance(head, str) or head not in type(node).model_fields:
            raise _NotAField(head)
        if rest:  # the copied child was validated as itself: no need to go through the validator
            return _with(node, head, _override(getattr(node, head), rest, value, validated))
        out = shallow_copy(node)
        if validated is not _UNSEEN:
            object.__setattr__(out, head, validated)
            out.__pydantic_fields_set__.add(head)
        else:
            setattr(out, head, value)
        return out
    if isinstance(node, list):
        if not isinstance(head, int) or not -len(node) <= head < len(node) or not rest:
            raise _NotAField(head)
        out_list = list(node)
        out_list[head] = _override(node[head], rest, value, validated)
        return out_list
    raise _NotAField(head)


def _copy(d: dict) -> dict:
    import copy

    return copy.deepcopy(d)


def _apply(data: dict, prov: Provenance, key: str, value: Any, source: str, line: int | None) -> None:
    path = [int(p) if p.lstrip("-").isdigit() else p for p in str(key).split(".")]
    try:
        apply_set(data, path, value, source)
    except InputError as err:
        raise InputError(err.message, source, err.key, line) from None
    prov.where[tuple(path)] = (source, line)


def load_study(path: str | Path, *, yes: bool = False, progress: bool = False) -> Study:
    """Read, validate and expand a study file; every case's config is checked here.

    A study of more than :data:`LARGE_STUDY` cases is refused unless it says so
    (``max_cases:``) or ``yes``; with ``progress``, a bar on stderr counts the cases
    validated beyond :data:`PROGRESS_FROM`.
    """
    path = Path(path)
    raw, lines = read_yaml(path)
    src = str(path)
    if not raw:
        raise InputError("empty study file: expected at least a 'sweep:' (or 'set:', 'configurations:')", src)
    try:
        spec = StudySpec.model_validate(raw)
    except ValidationError as exc:
        err = exc.errors()[0]
        p = _data_path(raw, err["loc"])
        allowed = list(StudySpec.model_fields) if err["type"] == "extra_forbidden" and len(p) == 1 else []
        line = None
        for n in range(len(p), 0, -1):
            if tuple(p[:n]) in lines:
                line = lines[tuple(p[:n])]
                break
        raise InputError(_message(err, allowed, dotted(p[:-1])), src, dotted(p), line) from None
    text = path.read_text(encoding="utf-8")
    seen: dict[str, int] = {}
    for i, conf in enumerate(spec.configurations):
        if conf in seen:
            raise InputError(f"duplicate configuration {conf!r} (also configurations.{seen[conf]})", src,
                             f"configurations.{i}", lines.get(("configurations", i)) or lines.get(("configurations",)))
        seen[conf] = i
    data = Config().model_dump()
    prov = Provenance()
    for i, base in enumerate(spec.base):
        f = (path.parent / base) if not Path(base).is_absolute() else Path(base)
        if not f.exists():
            raise InputError(f"config file not found: {f}", src, f"base.{i}", lines.get(("base", i)) or lines.get(("base",)))
        braw, blines = read_yaml(f)
        data = deep_merge(data, braw)
        for p, line in blines.items():
            prov.where[p] = (str(f), line)
    suite = _suite(spec, src, lines, path, data, prov)
    expander = Expander(src, lines)
    n = (expander.count(spec.sweep) if spec.sweep is not None else 1) * (len(suite.records) if suite else 1)
    if spec.max_cases is not None and n > spec.max_cases:
        raise InputError(f"the sweep expands to {n:,} cases, more than max_cases ({spec.max_cases:,})", src,
                         "max_cases", lines.get(("max_cases",)))
    if spec.max_cases is None and n > LARGE_STUDY and not yes:
        raise InputError(f"the sweep expands to {n:,} cases (over {LARGE_STUDY:,}): confirm with --yes or "
                         f"'max_cases: {n}' in the study", src, "sweep", lines.get(("sweep",)))
    cases = expander.expand(spec.sweep) if spec.sweep is not None else [{}]
    if suite is not None:
        cases = _with_records(cases, suite, src, lines)
    twice = duplicate_cases(cases)
    if twice is not None:
        c = cases[twice[1]]
        raise InputError(f"cases {twice[0]} and {twice[1]} are the same ({', '.join(f'{k}={v}' for k, v in c.items())})",
                         src, "sweep", lines.get(("sweep",)))
    study = Study(path, text, spec, lines, cases, data, prov, suite=suite)
    if spec.outputs is not None:
        import difflib

        for i, name in enumerate(spec.outputs):
            if name not in OUTPUT_NAMES and equipment_column(name) is None:
                close = difflib.get_close_matches(name, OUTPUT_NAMES, n=1, cutoff=0.5)
                hint = f"; did you mean '{close[0]}'?" if close else ""
                raise InputError(f"unknown output{hint}", src, f"outputs.{i}", lines.get(("outputs", i)))
    _check_gates(study)
    study.configs = _case_configs(study, progress)  # every case checked before anything runs
    return study


def _suite(spec: StudySpec, src: str, lines: dict, path: Path, data: dict, prov: Provenance):  # noqa: ANN202
    """The study's suite resolved and scaled (:mod:`.suite`), or None; its window is the
    ``excitation`` of the base files and ``set``."""
    if spec.suite is None:
        return None
    from .suite import load_suite_of_study

    data = _copy(data)
    for key, value in spec.set.items():
        _apply(data, Provenance(dict(prov.where)), key, value, src, lines.get(("set", key)))
    for key in spec.set:
        if any(key == k or key.startswith(k + ".") for k in ("excitation.horizontal", "excitation.vertical")):
            raise InputError("a study with a suite takes its records from the suite: set no excitation.horizontal "
                             "or excitation.vertical", src, f"set.{key}", lines.get(("set", key)))
    return load_suite_of_study(spec.suite, src, lines, path.parent, data.get("excitation") or {})


def _with_records(cases: list[Case], suite, src: str, lines: dict) -> list[Case]:  # noqa: ANN001
    """Every case once per record of the suite (the record varying fastest)."""
    from .suite import RECORD, SUITE_KEYS

    for key in {k: None for case in cases for k in case}:
        if key == RECORD or any(key == k or key.startswith(k + ".") for k in SUITE_KEYS):
            raise InputError(f"a study with a suite sweeps its records itself: the sweep may not set {key!r}",
                             src, "sweep", lines.get(("sweep",)))
    return [{**case, RECORD: name} for case in cases for name in suite.names()]


def _case_configs(study: Study, progress: bool) -> list[Config]:
    """Every case's validated config: ``base`` and ``set`` validated once, each case's
    overrides on a copy (:meth:`Study.case_config`)."""
    base = _base_config(study)
    with case_bar(study, "validating", progress) as tick:
        out = []
        for i, case in enumerate(study.cases):
            out.append(study.case_config(case, base))
            tick(i)
        return out


@contextmanager
def case_bar(study: Study, what: str, progress: bool) -> Iterator[Callable[[int], None]]:
    """A progress bar on stderr counting the cases of ``study`` (``what`` it does with
    them), shown with ``progress`` beyond :data:`PROGRESS_FROM` cases; yields ``tick(i)``,
    to call after case ``i``."""
    if not progress or len(study.cases) <= PROGRESS_FROM:
        yield lambda i: None
        return
    import sys

    from tqdm import tqdm

    bar = tqdm(total=len(study.cases), unit="case", desc=f"{what} {study.name}", file=sys.stderr, dynamic_ncols=True,
               mininterval=0.5)

    def tick(i: int) -> None:
        if i % 1000 == 999:
            bar.update(1000)

    try:
        yield tick
    finally:
        bar.close()


def _base_config(study: Study) -> Config | None:
    """The config of defaults, base files and ``set`` (no cross-field checks: a case may
    mend what they would refuse), or None when it alone is not valid (each case then
    takes the whole validation, whose error names the key)."""
    data = _copy(study.base_data)
    prov = Provenance(dict(study.base_prov.where))
    src = str(study.path)
    try:
        for key, value in study.spec.set.items():
            _apply(data, prov, key, value, src, study.lines.get(("set", key)))
        cfg = Config.model_validate(data)
    except (InputError, ValidationError):
        return None
    study.base_prov = prov
    return cfg


def _check_gates(study: Study) -> None:
    """The ``checks:`` of a study: numeric output columns, ``where`` on known values."""
    from .gates import gates_from_checks

    machine = study.base_data.get("machine") if isinstance(study.base_data, dict) else None
    counts = tuple(len(machine.get(k) or []) if isinstance(machine, dict) else n  # the base machine's disks, bearings
                   for k, n in (("disks", 1), ("bearings", 2)))
    every = [c.name for c in output_columns(equipment=counts)]
    outputs = list(dict.fromkeys(list(study.spec.outputs or every) + list(ALWAYS_KEPT)))
    numeric = [c for c in outputs if COLUMNS[c].numeric]
    known: dict[str, list] = {c: [] for c in list(KEY_NAMES) + outputs}
    known["configuration"] = list(study.spec.configurations)
    for p in study.parameters:
        known[p] = [c[p] for c in study.cases if p in c]
    gates_from_checks(study.spec.checks, str(study.path), study.lines, columns=numeric, where_values=known)
