"""Design gates on a results table: ``rfbi check``, and the ``checks:`` of a study file.

A *gate* bounds one numeric column (``peak_disk_acc_g <= 0.35``) over the rows a
``where`` selects (``configuration = rotor-rfbi-structure``). Each gate is evaluated once
per configuration of the study, giving one *outcome* (one JUnit test case):

- ``pass``: every row with a value meets the bound (a value equal to the bound meets it);
- ``fail``: at least one row violates it; the rows are listed worst first, with their
  swept parameters and the *margin* (``limit - value`` for a maximum, ``value - limit``
  for a minimum; negative = violated);
- ``error``: no violation, but some selected cases failed to run (no value), unless
  failures are allowed;
- ``skipped``: no selected row has a value (no rows, or a column that does not apply,
  such as ``min_normal_machine_n`` of ``fixed``).

In a study file, gates are a list under ``checks:``; each entry has ``max`` and/or
``min`` (a mapping column -> number), an optional ``where`` (column -> value or list of
values; columns AND, values of one column OR) and an optional ``name``::

    checks:
      - max: {peak_disk_acc_g: 0.35, peak_slip_machine_m: 0.05}
        where: {configuration: rotor-rfbi-structure}
      - name: the journals stay in their bearings
        max: {peak_journal_ratio: 1.0}

This module parses and evaluates gates; their outcomes are written out by
:mod:`.gate_report` (report text, JUnit XML) and :mod:`.summary` (``--summary-json``).
"""

from __future__ import annotations

import difflib
import math
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, Literal

import numpy as np

from ..errors import InputError
from ..io import jsonable
from ..outputs import RESULT_STATUSES

if TYPE_CHECKING:  # pandas where a frame is checked: parsing a study's gates needs none
    import pandas as pd

Bound = Literal["max", "min"]
SYMBOL = {"max": "<=", "min": ">="}
CHECK_KEYS = ("name", "max", "min", "where")


@dataclass(frozen=True)
class Gate:
    """One bound on one column over the rows a ``where`` selects."""

    column: str
    bound: Bound
    limit: float
    where: tuple[tuple[str, tuple[Any, ...]], ...] = ()
    name: str | None = None
    source: str | None = None  # the study file that declares it, or None ...
    param: str | None = "max"  # ... and the parameter that gave it (max, min)

    @property
    def label(self) -> str:
        """``peak_disk_acc_g <= 0.35 where building.period=0.2|0.5`` (a condition on the
        configuration is left out: each outcome names its configuration)."""
        text = f"{self.column} {SYMBOL[self.bound]} {self.limit:g}"
        conds = [(k, vs) for k, vs in self.where if k != "configuration"]
        if conds:
            text += " where " + " and ".join(f"{k}={'|'.join(str(v) for v in vs)}" for k, vs in conds)
        return f"{self.name}: {text}" if self.name else text

    def allows_configuration(self, configuration: str) -> bool:
        for key, values in self.where:
            if key == "configuration" and configuration not in [str(v) for v in values]:
                return False
        return True


@dataclass
class Row:
    """One selected row against a gate."""

    case_index: int
    case_id: str
    parameters: dict[str, Any]
    value: float
    margin: float
    status: str

    def as_dict(self) -> dict[str, Any]:
        return {"case_index": self.case_index, "case_id": self.case_id, "parameters": self.parameters,
                "value": self.value, "margin": self.margin, "status": self.status}


@dataclass
class Outcome:
    """A gate on one configuration: one JUnit test case."""

    gate: Gate
    configuration: str
    rows: int
    evaluated: int
    failed_cases: int
    verdict: str
    worst: Row | None = None
    violations: list[Row] = field(default_factory=list)

    @property
    def label(self) -> str:
        return f"{self.gate.label} [{self.configuration}]"

    def as_dict(self, top: int = 10) -> dict[str, Any]:
        g = self.gate
        return {"gate": g.label, "name": g.name, "column": g.column, "bound": g.bound, "limit": g.limit,
                "where": {k: list(v) for k, v in g.where}, "configuration": self.configuration,
                "rows": self.rows, "evaluated": self.evaluated, "failed_cases": self.failed_cases,
                "violations": len(self.violations), "verdict": self.verdict,
                "worst": self.worst.as_dict() if self.worst else None,
                "worst_violations": [r.as_dict() for r in self.violations[:top]]}


# --------------------------------------------------------------------------- parsing


def parse_assignment(text: str, param: str) -> tuple[str, str]:
    """``"COL=VALUE"`` (given as the parameter ``param``) as ``(COL, VALUE)``.

    Examples
    --------
    >>> parse_assignment("peak_disk_acc_g=0.35", "max")
    ('peak_disk_acc_g', '0.35')
    """
    col, sep, value = text.partition("=")
    if not sep or not col.strip() or not value.strip():
        raise InputError(f"expected COLUMN=VALUE, got {text!r}", param=param)
    return col.strip(), value.strip()


def parse_number(value: Any, source: str | None, key: str | None, line: int | None = None,
                 param: str | None = None) -> float:
    """A finite number, from YAML or from a command-line string."""
    if isinstance(value, bool):
        raise InputError(f"expected a number, got {value!r}", source, key, line, param)
    try:
        x = float(value)
    except (TypeError, ValueError):
        raise InputError(f"expected a number, got {value!r}", source, key, line, param) from None
    if not math.isfinite(x):
        raise InputError(f"expected a finite number, got {value!r}", source, key, line, param)
    return x


def gates_from_options(maxes: Sequence[str], mins: Sequence[str], wheres: Sequence[str]) -> list[Gate]:
    """The gates of ``--max COL=V``, ``--min COL=V`` and ``--where COL=V`` (on every gate)."""
    where = _where_from_options(wheres)
    gates = []
    for bound, items in (("max", maxes), ("min", mins)):
        for item in items:
            col, value = parse_assignment(item, bound)
            try:
                split_statistic(col)
            except InputError as err:
                raise InputError(err.message, key=col, param=bound) from None
            gates.append(Gate(col, bound, parse_number(value, None, col, param=bound), where, None, None, bound))
    return gates


def _where_from_options(wheres: Sequence[str]) -> tuple[tuple[str, tuple[Any, ...]], ...]:
    out: dict[str, list[str]] = {}
    for item in wheres:
        col, value = parse_assignment(item, "where")
        out.setdefault(col, []).append(value)
    return tuple((k, tuple(v)) for k, v in out.items())


def restrict(gates: Iterable[Gate], wheres: Sequence[str]) -> list[Gate]:
    """``gates`` with the ``--where`` conditions added to each."""
    extra = _where_from_options(wheres)
    return [Gate(g.column, g.bound, g.limit, g.where + extra, g.name, g.source, g.param) for g in gates]


def gates_from_checks(checks: Any, source: str, lines: Mapping[tuple, int] | None = None, *,
                      columns: Sequence[str] | None = None, where_values: Mapping[str, Sequence[Any]] | None = None,
                      root: tuple = ("checks",)) -> list[Gate]:
    """The gates of a study's ``checks:`` list (see the module docstring).

    Parameters
    ----------
    checks
        The parsed YAML value of ``checks``.
    source, lines
        The study file and the line of every key path, for error messages.
    columns
        When given, the numeric columns a gate may bound (unknown ones are errors, with
        the nearest name suggested).
    where_values
        When given, the columns a ``where`` may name and, for those with a known list,
        the values they take (``configuration``: the study's configurations).
    """
    lines = lines or {}

    def line_of(path: tuple) -> int | None:
        for n in range(len(path), 0, -1):
            if path[:n] in lines:
                return lines[path[:n]]
        return None

    def fail(path: tuple, message: str) -> InputError:
        return InputError(message, source, ".".join(str(p) for p in path), line_of(path))

    if checks is None:
        return []
    if not isinstance(checks, list):
        raise fail(root, f"expected a list of checks ({{max: {{COLUMN: VALUE}}, where: ...}}), got {checks!r}")
    gates: list[Gate] = []
    for i, entry in enumerate(checks):
        path = root + (i,)
        if not isinstance(entry, dict):
            raise fail(path, f"expected a mapping with max, min, where, name, got {entry!r}")
        for key in entry:
            if key not in CHECK_KEYS:
                close = difflib.get_close_matches(str(key), CHECK_KEYS, n=1, cutoff=0.5)
                hint = f"; did you mean '{close[0]}'?" if close else f"; expected one of {', '.join(CHECK_KEYS)}"
                raise fail(path + (key,), f"unknown key{hint}")
        if "max" not in entry and "min" not in entry:
            raise fail(path, "a check needs 'max' or 'min' (a mapping COLUMN: VALUE)")
        name = entry.get("name")
        if name is not None and not isinstance(name, str):
            raise fail(path + ("name",), f"expected a string, got {name!r}")
        where = _where_from_yaml(entry.get("where"), path + ("where",), fail, where_values)
        for bound in ("max", "min"):
            if bound not in entry:
                continue
            body = entry[bound]
            if not isinstance(body, dict) or not body:
                raise fail(path + (bound,), f"expected a mapping COLUMN: VALUE, got {body!r}")
            for col, value in body.items():
                cpath = path + (bound, col)
                try:
                    _, plain = split_statistic(str(col))
                except InputError as err:
                    raise fail(cpath, err.message) from None
                if columns is not None and plain not in columns:
                    if where_values is not None and col in where_values:
                        raise fail(cpath, "expected a numeric output column (a peak), not a label or a parameter")
                    raise fail(cpath, f"unknown column{_hint(plain, columns)}")
                limit = parse_number(value, source, ".".join(str(p) for p in cpath), line_of(cpath))
                gates.append(Gate(str(col), bound, limit, where, name, source, None))
    return gates


def _where_from_yaml(where: Any, path: tuple, fail, where_values) -> tuple[tuple[str, tuple[Any, ...]], ...]:  # noqa: ANN001
    if where is None:
        return ()
    if not isinstance(where, dict) or not where:
        raise fail(path, f"expected a mapping COLUMN: VALUE (or a list of values), got {where!r}")
    out = []
    for col, value in where.items():
        values = value if isinstance(value, list) else [value]
        if not values or any(isinstance(v, (dict, list)) or v is None for v in values):
            raise fail(path + (col,), f"expected a value or a list of values, got {value!r}")
        if where_values is not None:
            if col not in where_values:
                raise fail(path + (col,), f"unknown column{_hint(str(col), list(where_values))}")
            known = where_values[col]
            if known:
                for v in values:
                    if not any(_same(v, k) for k in known):
                        shown = ", ".join(str(k) for k in list(dict.fromkeys(known))[:8])
                        raise fail(path + (col,), f"no case has {col}={v}; its values are {shown}")
        out.append((str(col), tuple(values)))
    return tuple(out)


def _same(a: Any, b: Any) -> bool:
    if isinstance(a, (int, float)) and isinstance(b, (int, float)) and not isinstance(a, bool) and not isinstance(b, bool):
        return math.isclose(float(a), float(b), rel_tol=1e-9, abs_tol=1e-12)
    return str(a) == str(b)


def _hint(name: str, choices: Sequence[str]) -> str:
    close = difflib.get_close_matches(name, [str(c) for c in choices], n=1, cutoff=0.5)
    return f"; did you mean '{close[0]}'?" if close else ""


def study_gates(meta: Mapping[str, Any], results: str) -> list[Gate]:
    """The gates of the study a table's metadata holds (its ``study_text``)."""
    import yaml

    text = meta.get("study_text")
    if not text:
        return []
    try:
        data = yaml.safe_load(text) or {}
    except yaml.YAMLError:
        return []
    source = f"{meta.get('study_file', 'study')} (in {results})"
    return gates_from_checks(data.get("checks") if isinstance(data, dict) else None, source)


# --------------------------------------------------------------------------- evaluation


def numeric_columns(frame: pd.DataFrame) -> list[str]:
    import pandas as pd

    return [str(c) for c in frame.columns if pd.api.types.is_numeric_dtype(frame[c])]


def resolve(frame: pd.DataFrame, gates: Sequence[Gate], wheres: Sequence[str] = ()) -> None:
    """Check gates against a table: known numeric columns; each ``--where`` matches a row."""
    import pandas as pd

    for item in wheres:
        col, value = parse_assignment(item, "where")
        if col not in frame.columns:
            raise InputError(f"the table has no column {col!r}{_hint(col, list(frame.columns))}", key=col, param="where")
        if not _match(frame[col], (value,), None, col, "where").any():
            present = [str(v) for v in pd.unique(frame[col])]
            shown = ", ".join(present[:8]) + (", ..." if len(present) > 8 else "")
            close = difflib.get_close_matches(value, present, n=1, cutoff=0.5)
            hint = f" (did you mean '{close[0]}'?)" if close else ""
            raise InputError(f"no row has {col}={value}{hint}; its values are {shown}", key=col, param="where")
    numeric = numeric_columns(frame)
    for g in gates:
        stat, plain = split_statistic(g.column)
        if stat is not None:  # a statistic over the records (:mod:`.stats`): of a numeric column, per point
            if plain not in numeric:
                what = "is not numeric" if plain in frame.columns else f"is not in the table{_hint(plain, numeric)}"
                raise InputError(f"statistic {stat} of column {plain!r}: the column {what}", g.source, g.column, param=g.param)
            for col, _ in g.where:
                if col == "record":
                    raise InputError("a gate on a statistic over the records cannot select records (where record=...)",
                                     g.source, g.column, param=g.param)
            continue
        if g.column not in frame.columns:
            raise InputError(f"the table has no column {g.column!r}{_hint(g.column, numeric)}", g.source, g.column, param=g.param)
        if g.column not in numeric:
            raise InputError(f"column {g.column!r} is not numeric (dtype {frame[g.column].dtype})", g.source, g.column, param=g.param)
        for col, _ in g.where:
            if col not in frame.columns:
                raise InputError(f"the table has no column {col!r}{_hint(col, list(frame.columns))}", g.source, col, param=g.param)


def _match(series: pd.Series, values: Sequence[Any], source: str | None, col: str,
           param: str | None = None) -> pd.Series:
    import pandas as pd

    mask = pd.Series(False, index=series.index)
    if pd.api.types.is_bool_dtype(series):
        for v in values:
            text = str(v).strip().lower()
            if text not in ("true", "false", "1", "0"):
                raise InputError(f"expected true or false, got {v!r}", source, col, param=param)
            mask |= series == (text in ("true", "1"))
    elif pd.api.types.is_numeric_dtype(series):
        x = series.to_numpy(dtype=float)
        for v in values:
            mask |= np.isclose(x, parse_number(v, source, col, param=param), rtol=1e-9, atol=1e-12)
    else:
        text = series.astype(str)
        for v in values:
            mask |= text == str(v)
    return mask


def split_statistic(column: str) -> tuple[str | None, str]:
    """``STAT:COLUMN`` as ``(STAT, COLUMN)``, a plain column as ``(None, COLUMN)``; an unknown
    statistic is an :class:`InputError` (:func:`rfbi_cli.study.stats.split`)."""
    from .stats import split

    return split(column)


def evaluate(frame: pd.DataFrame, gates: Sequence[Gate], configurations: Sequence[str], parameters: Sequence[str],
             allow_failures: bool = False) -> list[Outcome]:
    """Every gate on every configuration it selects (see the module docstring).

    A gate on ``STAT:COLUMN`` is evaluated on the statistics over the records
    (:func:`rfbi_cli.study.stats.record_statistics`): one row per point and configuration."""
    plain = [g for g in gates if split_statistic(g.column)[0] is None]
    out = _evaluate(frame, plain, configurations, parameters, allow_failures)
    on_stats = [g for g in gates if g not in plain]
    if on_stats:
        from .stats import record_statistics, statistic_parameters

        columns = list(dict.fromkeys(split_statistic(g.column)[1] for g in on_stats))
        table = record_statistics(frame, parameters, columns)
        done = _evaluate(table, on_stats, configurations, statistic_parameters(parameters), allow_failures)
        order = {id(g): i for i, g in enumerate(gates)}
        out = sorted(out + done, key=lambda o: order[id(o.gate)])
    return out


def _evaluate(frame: pd.DataFrame, gates: Sequence[Gate], configurations: Sequence[str], parameters: Sequence[str],
              allow_failures: bool = False) -> list[Outcome]:
    import pandas as pd

    confs = list(configurations) or [str(c) for c in pd.unique(frame["configuration"])]
    status = frame["status"].astype(str) if "status" in frame else pd.Series("ok", index=frame.index)
    out = []
    for g in gates:
        base = pd.Series(True, index=frame.index)
        for col, values in g.where:
            base &= _match(frame[col], values, g.source, col, g.param)
        for conf in confs:
            if not g.allows_configuration(conf):
                continue
            sel = frame[base & (frame["configuration"] == conf)]
            values = sel[g.column].to_numpy(dtype=float)
            has = np.isfinite(values)
            failed = int((~status[sel.index].isin(RESULT_STATUSES)).sum())
            margins = (g.limit - values) if g.bound == "max" else (values - g.limit)
            order = np.argsort(np.where(has, margins, np.inf), kind="stable")
            rows = [_row(sel.iloc[j], values[j], margins[j], parameters) for j in order if has[j]]
            violations = [r for r in rows if r.margin < 0]
            if violations:
                verdict = "fail"
            elif failed and not allow_failures:
                verdict = "error"
            elif not rows:
                verdict = "skipped"
            else:
                verdict = "pass"
            out.append(Outcome(g, conf, len(sel), len(rows), failed, verdict, rows[0] if rows else None, violations))
    return out


def _row(r: pd.Series, value: float, margin: float, parameters: Sequence[str]) -> Row:
    return Row(int(r["case_index"]), str(r["case_id"]), {p: jsonable(r[p]) for p in parameters if p in r.index},
               float(value), float(margin), str(r.get("status", "ok")))


def exit_code(outcomes: Sequence[Outcome], failed_rows: int, allow_failures: bool = False) -> int:
    """1 when a gate failed, or (unless allowed) a gate errored or a case failed; else 0."""
    if any(o.verdict in ("fail", "error") for o in outcomes):
        return 1
    return 1 if failed_rows and not allow_failures else 0


def failed_rows(frame: pd.DataFrame) -> int:
    """Rows whose run failed (status neither ok nor diverged)."""
    return int((~frame["status"].astype(str).isin(RESULT_STATUSES)).sum()) if "status" in frame else 0


def missing_rows(frame: pd.DataFrame, meta: Mapping[str, Any]) -> dict[str, int]:
    """Rows of the study missing from the table, per configuration (none listed: complete).

    The study's size comes from the table's metadata (``plan``: its cases, written by
    ``rfbi sweep`` and kept by ``rfbi merge``); a table without it is taken as complete.
    """
    plan = meta.get("plan") or {}
    confs = list(meta.get("configurations") or [])
    cases = plan.get("cases")
    if cases is None and plan.get("rows") is not None and confs:
        cases = int(plan["rows"]) // len(confs)
    if cases is None or not confs:
        return {}
    have = frame["configuration"].astype(str).value_counts() if "configuration" in frame else {}
    out = {c: int(cases) - int(have.get(c, 0)) for c in confs}
    return {c: n for c, n in out.items() if n > 0}


def missing_text(missing: Mapping[str, int], meta: Mapping[str, Any]) -> str:
    """``incomplete: 3 of 12 rows missing (1 fixed, 2 rotor-rfbi-structure)``."""
    total = (meta.get("plan") or {}).get("rows")
    of = f" of {total}" if total is not None else ""
    return (f"incomplete: {sum(missing.values())}{of} rows missing ("
            + ", ".join(f"{n} {c}" for c, n in missing.items()) + ")")
