"""The ``suite:`` of a study: a list of records and a scaling rule, the study's record axis.

Every case of a study with a suite runs once per record: the case gets the parameter
``record`` (the record's name), and its config the record's horizontal component (and its
vertical) with their scale factors, in place of ``excitation.horizontal`` and
``excitation.vertical``. The factors are computed once, when the study is loaded, from the
records' spectra (:mod:`rfbi_cli.motions.suite_run`); a factor outside its bounds, an
unknown record or an unreadable file is one error naming the study file, the key and the
line, before any case runs. ::

    suite:
      records: library                      # or a folder / glob of PEER .AT2 files, or a list
      scale: lsq                            # none, pga, sa, lsq or suite
      target: asce7:sds=1.0,sd1=0.6,tl=8    # rfbi spectra --target
      range: [0.2, 3.0]                     # [T_lo, T_hi] of lsq / suite [s]
      bounds: [0.25, 4.0]                   # allowed factors (clip: true clips instead)

A list names records one by one: a library name or alias, a file (beside the study or a
path), or ``{horizontal: FILE, vertical: FILE}``. A library record named alone brings its
recording's vertical (``vertical: false`` runs none). The vertical takes its horizontal's
factor unless ``vertical_scale`` fixes one.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Literal

from pydantic import BaseModel, ConfigDict, Field, ValidationError

from ..errors import InputError
from ..motions.scaling import ASCE7_FRACTION, DEFAULT_BOUNDS, RULES
from ..motions.suite_run import DEFAULT_PERIODS, ScaledRecord

#: The parameter of the record axis (a row's ``record`` column).
RECORD = "record"
#: The config sections a suite sets per record (a sweep may not set them too).
SUITE_KEYS = ("excitation.horizontal", "excitation.vertical")

RuleName = Literal[tuple(RULES)]  # type: ignore[valid-type]


class RecordEntry(BaseModel):
    """One record of a list given by its files."""

    model_config = ConfigDict(extra="forbid")

    horizontal: str = Field(description="the horizontal component: a library name, alias or file")
    vertical: str | None = Field(None, description="its vertical component (none: no vertical)")


class SuiteSpec(BaseModel):
    """The keys of a study's ``suite:``."""

    model_config = ConfigDict(extra="forbid")

    records: str | list[str | RecordEntry] = Field(
        description="'library', a folder or glob of PEER .AT2 files, or a list of records")
    scale: RuleName = Field("none", description="scaling rule: none, pga, sa, lsq or suite")
    target: str | None = Field(None, description="target spectrum (as rfbi spectra --target)")
    range: tuple[float, float] | None = Field(None, description="[T_lo, T_hi] of lsq and suite [s]")
    period: float | None = Field(None, gt=0, description="the period of the sa rule [s]")
    pga: float | None = Field(None, gt=0, description="the pga rule's target PGA [g] (default: the target's Sa(0))")
    fraction: float = Field(ASCE7_FRACTION, gt=0, le=2, description="suite rule: the mean not below this fraction of the target")
    bounds: tuple[float, float] = Field(DEFAULT_BOUNDS, description="allowed scale factors [lo, hi]")
    clip: bool = Field(False, description="clip a factor outside the bounds (warned) instead of an error")
    damping: float = Field(0.05, gt=0, lt=1, description="damping ratio of the spectra compared")
    periods: str | list[float] = Field(DEFAULT_PERIODS, description="periods of the spectra the factors are fitted on")
    vertical: bool = Field(True, description="run each record's vertical component")
    vertical_scale: float | None = Field(None, description="the verticals' factor (default: their horizontal's)")


@dataclass
class StudySuite:
    """A study's suite, resolved: every record scaled, and what each sets in a config."""

    name: str
    spec: SuiteSpec
    records: list[ScaledRecord]
    overrides: dict[str, dict[str, Any]]  # record name -> {config key: value}
    warnings: tuple[str, ...] = ()
    line: int | None = None
    target_name: str | None = None
    by_name: dict[str, ScaledRecord] = field(default_factory=dict, repr=False)

    def __post_init__(self) -> None:
        self.by_name = {r.record.name: r for r in self.records}

    def names(self) -> list[str]:
        """The record names, in the suite's order."""
        return [r.record.name for r in self.records]

    def row_values(self, name: str) -> dict[str, Any]:
        """The record columns of a row (:data:`rfbi_cli.outputs.RECORD_COLUMNS`)."""
        r = self.by_name[name]
        return {"record": name, "event": r.record.event, "scale_factor": r.factor, "pga_g": r.pga_g}

    def metadata(self) -> dict[str, Any]:
        """What a table records of the suite (and what its fingerprint includes)."""
        return {"name": self.name, "scale": self.spec.scale, "target": self.target_name,
                "range": list(self.spec.range) if self.spec.range else None, "bounds": list(self.spec.bounds),
                "records": [{"name": r.record.name, "event": r.record.event, "rsn": r.record.rsn,
                             "scale_factor": r.factor, "vertical_scale_factor": r.vertical_factor,
                             "pga_g": r.pga_g, "remark": r.record.remark} for r in self.records]}


def _located(err: InputError, source: str, key: str, line: int | None) -> InputError:
    """A motions error as one line of the study: its file (a record's) kept in the message."""
    where = f"{err.source}: " if err.source and err.source not in ("target",) else ""
    sub = f".{err.key}" if err.key and err.key not in ("records", "record") else ""
    return InputError(f"{where}{err.message}", source, key + sub if sub else key, line)


def _line(lines: dict, *path: Any) -> int | None:
    for n in range(len(path), 0, -1):
        if tuple(path[:n]) in lines:
            return lines[tuple(path[:n])]
    return None


def _resolve(text: str, base_dir: Path) -> str:
    """A file or folder beside the study (or a glob matching files there) if there is one,
    else the text as given."""
    import glob

    p = Path(text).expanduser()
    if p.is_absolute():
        return text
    beside = base_dir / p
    if beside.exists() or (any(c in text for c in "*?[") and glob.glob(str(beside))):
        return str(beside)
    return text


def _records(spec: SuiteSpec, base_dir: Path, source: str, lines: dict):  # noqa: ANN202 - a Suite
    from ..motions.suite import Suite, SuiteRecord, library_suite, load_suite, single_record

    if isinstance(spec.records, str):
        try:
            return load_suite(_resolve(spec.records, base_dir))
        except InputError as err:
            raise _located(err, source, "suite.records", _line(lines, "suite", "records")) from None
    library = None
    chosen = []
    for i, item in enumerate(spec.records):
        key, line = f"suite.records.{i}", _line(lines, "suite", "records", i)
        try:
            if isinstance(item, str):
                if library is None:
                    try:
                        library = {r.name.lower(): r for r in library_suite().records}
                    except InputError:
                        library = {}
                from ..motions.library import ALIASES

                name = ALIASES.get(item.strip().lower(), item.strip())
                record = library.get(name.lower())
                chosen.append(record if record is not None else single_record(_resolve(item, base_dir)).records[0])
            else:
                h = single_record(_resolve(item.horizontal, base_dir)).records[0]
                v = single_record(_resolve(item.vertical, base_dir)).records[0].horizontal if item.vertical else None
                chosen.append(SuiteRecord(h.name, h.horizontal, v, h.rsn, h.event, h.station, h.component, h.remark))
        except InputError as err:
            raise _located(err, source, key, line) from None
    seen: dict[str, int] = {}
    for i, r in enumerate(chosen):
        if r.name.lower() in seen:
            raise InputError(f"record {r.name!r} is listed twice (also suite.records.{seen[r.name.lower()]})", source,
                             f"suite.records.{i}", _line(lines, "suite", "records", i))
        seen[r.name.lower()] = i
    return Suite("list", tuple(chosen))


def _reference(path: Path, base_dir: Path) -> str:
    """How a config names a record file: a library record by its name (the same on every
    machine), a file under the study's folder relative to it, any other by its path."""
    from ..motions.library import data_dir

    root = data_dir()
    path = path.resolve()
    if root is not None and path.is_relative_to(Path(root).resolve()):
        return path.stem
    base = base_dir.resolve()
    return str(path.relative_to(base)) if path.is_relative_to(base) else str(path)


def load_suite_of_study(raw: Any, source: str, lines: dict, base_dir: Path, window: dict[str, Any]) -> StudySuite:
    """The ``suite:`` of a study, resolved and scaled (see the module docstring).

    ``window`` is the study's ``excitation`` (``start``, ``duration``, ``taper``) the
    runs apply (the PGA of each scaled input is taken over it).
    """
    from ..config.loader import _data_path, _message, dotted
    from ..motions.scaling import ScalingRule
    from ..motions.suite_run import parse_periods, scale_suite
    from ..motions.targets import parse_target

    line = _line(lines, "suite")
    try:
        spec = SuiteSpec.model_validate(raw)
    except ValidationError as exc:
        err = exc.errors()[0]
        p = _data_path(raw, err["loc"]) if isinstance(raw, dict) else []
        allowed = list(SuiteSpec.model_fields) if err["type"] == "extra_forbidden" and len(p) == 1 else []
        raise InputError(_message(err, allowed, dotted(["suite", *p[:-1]])), source, dotted(["suite", *p]),
                         _line(lines, "suite", *p)) from None
    suite = _records(spec, base_dir, source, lines)

    def fail(err: InputError, key: str) -> InputError:
        """The error under ``suite.KEY`` (the library's own key for it not appended twice)."""
        where = f"{err.source}: " if err.source and err.source not in ("target",) else ""
        return InputError(f"{where}{err.message}", source, f"suite.{key}", _line(lines, "suite", key))

    try:
        target = parse_target(_resolve(spec.target, base_dir)) if spec.target else None
    except InputError as err:
        raise fail(err, "target") from None
    lo, hi = spec.range if spec.range else (None, None)
    try:
        rule = ScalingRule(spec.scale, pga=spec.pga, period=spec.period, t_lo=lo, t_hi=hi, fraction=spec.fraction,
                           damping=spec.damping, bounds=tuple(spec.bounds), clip=spec.clip)
    except InputError as err:
        raise fail(err, {"period_range": "range", "rule": "scale"}.get(err.key or "", err.key or "scale")) from None
    try:
        periods = parse_periods(spec.periods)
    except InputError as err:
        raise fail(err, "periods") from None
    try:
        scaled, warnings = scale_suite(suite, target, rule, periods=periods, vertical=spec.vertical,
                                       vertical_factor=spec.vertical_scale, start=float(window.get("start") or 0.0),
                                       duration=window.get("duration"), taper=float(window.get("taper") or 0.0))
    except InputError as err:
        key = {"bounds": "bounds", "target": "target", "period_range": "range", "damping": "damping"}.get(err.key or "", "records")
        raise InputError(err.message, source, f"suite.{key}", _line(lines, "suite", key)) from None
    overrides = {}
    for r in scaled:
        rec = r.record
        over: dict[str, Any] = {"excitation.horizontal": {"record": _reference(rec.horizontal, base_dir), "scale": r.factor}}
        over["excitation.vertical"] = (None if r.vertical_factor is None else
                                       {"record": _reference(rec.vertical, base_dir), "scale": r.vertical_factor})
        overrides[rec.name] = over
    name = spec.records if isinstance(spec.records, str) else "list"
    return StudySuite(name, spec, scaled, overrides, tuple(warnings), line, target.name if target else None)
