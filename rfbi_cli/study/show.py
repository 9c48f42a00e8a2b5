"""``rfbi show``: a results table summarised for a terminal."""

from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path

import numpy as np
import pandas as pd

from ..errors import InputError
from ..outputs import COLUMNS
from .select import apply_where, format_value, ordered, parse_where, require_column
from .store import ResultStore

#: How ``rfbi show`` reduces the rows that fall in one cell of its pivot (``--stat``):
#: pandas' own, and the lognormal and code statistics of ``rfbi stats`` (:mod:`.stats`).
STATS: tuple[str, ...] = ("max", "min", "median", "mean", "beta", "p16", "p84", "design")


def decimals(values: Sequence[float] | np.ndarray, significant: int = 4, most: int = 6) -> int:
    """The one number of decimals for a table of ``values``: the largest magnitude gets
    ``significant`` digits, every number the same decimals (at most ``most``).

    Examples
    --------
    >>> decimals([0.3512, 0.0811])
    4
    >>> decimals([12.5, 3.0])
    2
    >>> decimals([2441.0])
    0
    """
    finite = np.abs(np.asarray(values, dtype=float))
    finite = finite[np.isfinite(finite) & (finite > 0)]
    if finite.size == 0:
        return 0
    return int(min(most, max(0, significant - 1 - math.floor(math.log10(finite.max())))))


def _aggregated(frame: pd.DataFrame, params: Sequence[str], shown: set[str]) -> list[str]:
    """What a cell reduces over: each parameter not shown that takes several values."""
    parts = []
    for p in list(params) + ["configuration"]:
        if p in shown or p not in frame.columns:
            continue
        vals = ordered(frame[p].dropna().unique())
        if len(vals) > 1:
            parts.append(f"{p} ({', '.join(format_value(v) for v in vals)})")
    return parts


def summary_text(results: Path, rows: str | None, columns: str | None, value: str,
                 where: Sequence[str] | None = None, stat: str = "max") -> str:
    """The text of ``rfbi show``: the table's counts and failures, then ``value`` pivoted on
    ``rows`` and ``columns``, each cell the ``stat`` of its rows (those kept by ``where``,
    ``KEY=VALUE[,VALUE...]``); the header names what each cell reduces over."""
    if stat not in STATS:
        raise InputError(f"expected one of {', '.join(STATS)}, got {stat!r}", param="stat")
    store = ResultStore(results)
    frame = store.read()
    meta = store.metadata()
    params = meta.get("parameters", [])
    src = str(results)
    value = require_column(frame.columns, value, src, "value")
    rows = require_column(frame.columns, rows, src, "rows") if rows else (params[0] if params else "configuration")
    columns = require_column(frame.columns, columns, src, "columns") if columns else "configuration"
    if rows == columns:
        raise InputError("expected two different parameters for rows and columns", src, param="columns")
    counts = frame["status"].value_counts().to_dict()
    lines = [
        f"study {meta.get('study_name')} ({meta.get('study_file')}), rfbi {meta.get('package_version')}",
        f"{frame['case_id'].nunique()} cases, {len(frame)} rows: "
        + ", ".join(f"{n} {s}" for s, n in sorted(counts.items())),
    ]
    bad = frame[~frame["status"].isin(["ok"])]
    for _, r in bad.head(10).iterrows():
        lines.append(f"  {r['status']}: case {r['case_index']} {r['configuration']}: {r['message']}")
    filters = parse_where(where)
    frame = apply_where(frame, filters, src)
    agg = stat
    if stat in ("beta", "p16", "p84", "design"):
        from .stats import statistic

        def agg(x):  # noqa: ANN001, ANN202 - a cell's values
            return statistic(x.to_numpy(dtype=float), stat)
    pivot = frame.pivot_table(index=rows, columns=columns, values=value, aggfunc=agg)
    if columns == "configuration":
        order = [c for c in meta.get("configurations", []) if c in pivot.columns]
        pivot = pivot[order]
    column = COLUMNS.get(value)
    unit = f" [{column.unit}]" if column is not None and column.unit != "-" else ""
    over = _aggregated(frame, params, {rows, columns, *filters})
    worst = " (the worst case)" if stat == "max" else ""
    what = f"the {stat}{worst} over " + "; ".join(over) if over else "one row per cell"
    kept = (" of the rows with " + ", ".join(f"{k} = {','.join(v)}" for k, v in filters.items())) if filters else ""
    lines.append(f"\n{value}{unit} by {rows} and {columns}: {what}{kept}")
    n = decimals(pivot.to_numpy())
    with pd.option_context("display.width", 200, "display.max_columns", 50, "display.max_rows", 500):
        lines.append(pivot.to_string(float_format=lambda x: f"{x:.{n}f}"))
    return "\n".join(lines)


def stats_text(table: pd.DataFrame, value: str, parameters: Sequence[str]) -> str:
    """The printout of ``rfbi stats`` (:mod:`.stats`): one line per point and configuration, the
    statistics of ``value`` over the records."""
    from .stats import DESIGN_MIN_RECORDS, STATISTICS, statistic_parameters

    keys = ["configuration"] + statistic_parameters(parameters)
    keys = [k for k in keys if k in table.columns]
    cols = [f"{s}:{value}" for s in STATISTICS]
    shown = table[keys + ["records"] + cols].rename(columns={f"{s}:{value}": s for s in STATISTICS})
    n = decimals(shown[list(STATISTICS)].to_numpy(dtype=float))
    unit = COLUMNS[value].unit if value in COLUMNS else "-"
    head = (f"{value}{f' [{unit}]' if unit != '-' else ''} over the records: mean, lognormal median, "
            f"beta = std ln, 16/84 % (lognormal), max, design value (mean with >= {DESIGN_MIN_RECORDS} records, else max)")
    with pd.option_context("display.width", 220, "display.max_columns", 50, "display.max_rows", 2000):
        body = shown.to_string(index=False, float_format=lambda x: f"{x:.{n}f}")
    return head + "\n" + body
