"""Statistics over the records of a study with a suite: ``rfbi stats`` and the gates on them.

Per parameter point and configuration, over its records (the rows that differ only in
``record``), every peak column gets:

==========  ===================================================================
``mean``    the arithmetic mean (the codes' "average")
``median``  ``exp(mean ln x)``: the median of a lognormal fit
``beta``    the lognormal dispersion ``std(ln x)`` (n - 1 in the denominator; 0 for one record)
``p16``     ``exp(mean ln x - beta)``, the 16th percentile of the lognormal fit
``p84``     ``exp(mean ln x + beta)``, the 84th
``max``     the largest value
``design``  the code's design value: ``mean`` when at least :data:`DESIGN_MIN_RECORDS` (7)
            records have a value, else ``max`` (EN 1998-1:2004 4.3.3.4.3(3); ASCE 7-10
            16.1.4 and its Chapter 17: see docs/ground-motions.md)
==========  ===================================================================

The lognormal statistics are those of :func:`rfbi_cli.motions.spectra.suite_statistics`
(the suite's spectra); a group with a value <= 0 has none of them (NaN), its ``mean``,
``max`` and ``design`` still. Only rows that hold a result count (``ok``, ``diverged``);
a group with a record without one is ``status = failed`` (a gate on it errors unless
failures are allowed), its statistics over the records that have one.

The table is wide: one row per point and configuration, a column ``STAT:COLUMN`` per
statistic and peak column (``mean:peak_disk_acc_g``), so that a gate bounds a statistic by
its name (``rfbi check --max mean:peak_disk_acc_g=0.35``). A table without a record axis
gives one group per row (statistics of one record).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import pandas as pd

from ..digest import digest
from ..errors import InputError
from ..outputs import COLUMNS, RECORD_NAMES, RESULT_STATUSES

#: The statistics, in the table's order.
STATISTICS: tuple[str, ...] = ("mean", "median", "beta", "p16", "p84", "max", "design")
#: At least this many records: the design value is the mean, else the maximum.
DESIGN_MIN_RECORDS = 7
#: Peak columns that are not magnitudes (a time, a storey's number): no statistics.
NOT_MAGNITUDES = ("peak_disk_acc_time_s", "peak_drift_storey")


def statistics(values: Sequence[float] | np.ndarray) -> dict[str, float]:
    """Every statistic of :data:`STATISTICS` of ``values`` (NaNs left out).

    Examples
    --------
    >>> s = statistics([1.0, np.e, np.e ** 2])
    >>> round(s["median"], 6), round(s["beta"], 6), s["design"] == s["max"]
    (2.718282, 1.0, True)
    """
    x = np.asarray(values, dtype=float)
    x = x[np.isfinite(x)]
    out = dict.fromkeys(STATISTICS, float("nan"))
    if x.size == 0:
        return out
    out["mean"], out["max"] = float(x.mean()), float(x.max())
    out["design"] = out["mean"] if x.size >= DESIGN_MIN_RECORDS else out["max"]
    if np.all(x > 0):
        logs = np.log(x)
        mu = float(logs.mean())
        beta = float(logs.std(ddof=1)) if x.size > 1 else 0.0
        out.update(median=float(np.exp(mu)), beta=beta, p16=float(np.exp(mu - beta)), p84=float(np.exp(mu + beta)))
    return out


def statistic(values: Sequence[float] | np.ndarray, name: str) -> float:
    """One statistic of ``values`` (``rfbi show --stat``)."""
    return statistics(values)[name]


def split(column: str) -> tuple[str | None, str]:
    """``"mean:peak_disk_acc_g"`` as ``("mean", "peak_disk_acc_g")``; a plain column as
    ``(None, column)``.

    Raises
    ------
    InputError
        An unknown statistic (``key`` is the column as given).

    Examples
    --------
    >>> split("p84:peak_slip_machine_m"), split("peak_disk_acc_g")
    (('p84', 'peak_slip_machine_m'), (None, 'peak_disk_acc_g'))
    """
    stat, sep, name = column.partition(":")
    if not sep:
        return None, column
    stat = stat.strip()
    if stat not in STATISTICS:
        import difflib

        close = difflib.get_close_matches(stat, STATISTICS, n=1, cutoff=0.5)
        hint = f"did you mean '{close[0]}'? " if close else ""
        raise InputError(f"unknown statistic {stat!r}: {hint}expected one of {', '.join(STATISTICS)} "
                         f"(STAT:COLUMN)", key=column)
    return stat, name.strip()


def peak_columns(frame: pd.DataFrame) -> list[str]:
    """The table's numeric peak columns that statistics are taken of."""
    out = []
    for name in frame.columns:
        col = COLUMNS.get(str(name))
        if col is not None and col.role == "peak" and col.numeric and name not in NOT_MAGNITUDES:
            out.append(str(name))
    return out


def group_keys(frame: pd.DataFrame, parameters: Sequence[str]) -> list[str]:
    """What identifies a point: the configuration and the parameters other than the record."""
    return ["configuration"] + [p for p in parameters if p in frame.columns and p not in RECORD_NAMES]


def record_statistics(frame: pd.DataFrame, parameters: Sequence[str], columns: Sequence[str] | None = None) -> pd.DataFrame:
    """The statistics table of a results table (see the module docstring).

    Parameters
    ----------
    frame
        A results table (``rfbi sweep``'s).
    parameters
        Its swept parameters (the table's metadata); ``record`` among them is the axis the
        statistics are taken over.
    columns
        The peak columns (default: every one the table has, :func:`peak_columns`).
    """
    columns = list(columns) if columns is not None else peak_columns(frame)
    keys = group_keys(frame, parameters)
    has_axis = "record" in frame.columns
    status = frame["status"].astype(str) if "status" in frame else pd.Series("ok", index=frame.index)
    good = status.isin(RESULT_STATUSES)
    rows = []
    groups = frame.groupby(keys, sort=False, dropna=False) if has_axis else ((None, frame.loc[[i]]) for i in frame.index)
    for _, g in groups:
        ok = good[g.index]
        first = g.iloc[0]
        point = {k: first[k] for k in keys}
        row = {"case_index": int(g["case_index"].min()) if "case_index" in g else 0,
               "case_id": digest({k: (v.item() if hasattr(v, "item") else v) for k, v in point.items()}),
               "configuration": first["configuration"],
               "configuration_index": int(first["configuration_index"]) if "configuration_index" in g else 0,
               **{k: point[k] for k in keys[1:]},
               "records": int(ok.sum()),
               "status": "ok" if bool(ok.all()) else "failed",
               "message": "" if bool(ok.all()) else f"{int((~ok).sum())} of {len(g)} record(s) without a result"}
        for c in columns:
            for stat, v in statistics(g.loc[ok, c].to_numpy(dtype=float)).items():
                row[f"{stat}:{c}"] = v
        rows.append(row)
    out = pd.DataFrame(rows)
    if not out.empty:
        out = out.sort_values(["case_index", "configuration_index"], kind="stable").reset_index(drop=True)
    return out


def statistic_parameters(parameters: Sequence[str]) -> list[str]:
    """The parameters of a statistics table: those of the results but the record."""
    return [p for p in parameters if p not in RECORD_NAMES]
