"""The floor spectra table of a study: ``DIR/_spectra/``, beside the peaks, as trustworthy.

One row per run (unit), location, damping and period: ``unit_id``, ``configuration``,
``location``, ``damping``, ``period_s``, ``sa_g``, ``sa_m_s2``. A unit's spectra are those of
its run, shared by every row of the peaks table that the run fills (``fixed`` at every
friction); join on ``unit_id`` for the case's parameters (:func:`read_spectra` does).

The directory is a :class:`~.store.ResultStore` of its own (the same atomic parts with
checksums, replacements a kill cannot leave half done, damaged parts set aside), written
under the peaks directory's lock, and kept consistent with the peaks table:

- a worker returns a run's spectra with its row (:data:`SPECTRA_KEY`); a run that did not
  end ``ok`` (failed, timed out, diverged) has none;
- the spectra of a batch of runs are written *before* their peak rows: a kill in between
  leaves spectra of runs the peaks table does not hold, which :func:`read_spectra` leaves
  out and the next sweep removes, before it runs them again;
- the next sweep (:func:`reconcile_spectra`) keeps the spectra of the runs the reconciled
  peaks table keeps, drops the others, and runs again every kept ``ok`` run whose spectra
  are missing (spectra newly asked for, or asked for at other periods, damping ratios or
  locations: the table's ``spectra`` metadata), so that after a sweep every ``ok`` run has
  its spectra.

The leading underscore keeps the directory out of a plain reader's view of the peaks
(``pandas.read_parquet(DIR)`` skips it); ``pandas.read_parquet(DIR / "_spectra")`` reads
the spectra alone.
"""

from __future__ import annotations

import json
import sys
from collections.abc import Iterable, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
import pyarrow as pa

from ..config.schema import Spectra
from ..errors import InputError
from ..io import metadata_json
from .store import ResultStore, part_metadata, read_part

if TYPE_CHECKING:  # pandas and pyarrow.compute where they are used: a sweep without spectra needs neither
    import pandas as pd

#: The directory of the spectra table inside a results directory.
SPECTRA_DIR = "_spectra"
#: The key of a worker's row that carries the run's spectra (not a column of the peaks).
SPECTRA_KEY = "_spectra"
#: The identity of a spectra row.
KEY = ["unit_id", "location", "damping", "period_s"]
#: Columns, Arrow types, units.
FIELDS: tuple[tuple[str, str, str], ...] = (
    ("unit_id", "string", "-"), ("configuration", "string", "-"), ("location", "string", "-"),
    ("damping", "double", "-"), ("period_s", "double", "s"), ("sa_g", "double", "g"), ("sa_m_s2", "double", "m/s^2"),
)


def schema() -> pa.Schema:
    """The spectra table's Arrow schema (units as field metadata)."""
    return pa.schema([pa.field(n, pa.type_for_alias(t), metadata={"unit": u}) for n, t, u in FIELDS])


def spectra_store(out_dir: str | Path) -> ResultStore:
    """The spectra table's store inside the results directory ``out_dir``."""
    return ResultStore(Path(out_dir) / SPECTRA_DIR)


def spec_json(spec: Spectra | None) -> dict[str, Any] | None:
    """The settings as stored in the table's metadata (None: no spectra)."""
    return None if spec is None else spec.model_dump(mode="json")


def unit_table(unit_id: str, configuration: str, columns: dict[str, np.ndarray]) -> pa.Table:
    """One run's spectra (the columns of :meth:`~rfbi_cli.case.floor_spectra.FloorSpectra.columns`)."""
    n = len(columns["sa_g"])
    data = {"unit_id": [unit_id] * n, "configuration": [configuration] * n,
            **{k: list(v) if k == "location" else np.asarray(v, dtype=float) for k, v in columns.items()}}
    return pa.table({f.name: pa.array(data[f.name], type=f.type) for f in schema()}, schema=schema())


def _metadata(meta: dict[str, Any], spec: Spectra | None) -> dict[str, Any]:
    return {"table_id": meta.get("table_id"), "study_name": meta.get("study_name"), "spectra": spec_json(spec)}


class SpectraWriter:
    """Buffers the spectra that come back with a sweep's rows; :meth:`flush` writes them
    (one atomic part) before the peak rows of the same runs are written."""

    def __init__(self, out_dir: Path, meta: dict[str, Any], spec: Spectra):
        self.store = spectra_store(out_dir)
        self.meta = _metadata(meta, spec)
        self.buffer: list[pa.Table] = []

    def add(self, unit_id: str, configuration: str, result: dict[str, Any]) -> None:
        """Take a run's spectra out of its ``result`` (kept only for an ``ok`` run)."""
        columns = result.pop(SPECTRA_KEY, None)
        if columns is not None and result.get("status") == "ok":
            self.buffer.append(unit_table(unit_id, configuration, columns))

    def flush(self) -> None:
        if self.buffer:
            self.store.write(pa.concat_tables(self.buffer), schema(), self.meta)
            self.buffer = []


def _tables(st: ResultStore, table_id: str | None) -> list[pa.Table]:
    """The spectra parts, once damaged parts and parts of another table (``table_id`` is the
    peaks table's) are set aside, each with one line."""
    st.recover()
    for part, dest, why in st.set_aside_damaged():
        print(f"rfbi: {part}: {why}; moved to {dest}, its runs' spectra are computed again", file=sys.stderr,
              flush=True)
    out = []
    for path in st.files():
        table = read_part(path)
        theirs = part_metadata(table).get("table_id")
        if table_id is not None and theirs is not None and theirs != table_id:
            dest = st.set_aside(path)
            print(f"rfbi: {path}: spectra of another table ({theirs}, not {table_id}); moved to {dest}", file=sys.stderr,
                  flush=True)
            continue
        out.append(table)
    return out


def reconcile_spectra(out_dir: Path, spec: Spectra | None, done: dict[str, dict[str, Any]],
                      meta: dict[str, Any], units: Iterable[str], stage: str = "spectra-reconcile") -> int:
    """Make the spectra table that of the reconciled peaks table, before any run; the
    caller holds the directory's lock. ``done``: unit id -> a row, of each run finished in
    the table found; ``units``: the runs of the study.

    Keeps the spectra of the study's runs in ``done`` (computed with the settings ``spec``),
    drops the others, and, with ``spec``, removes from ``done`` every ``ok`` run of the study
    without spectra, so that it runs again (its peak rows are kept as they are). Returns how
    many.
    """
    units = set(units)
    st = spectra_store(out_dir)
    if spec is None and not st.dir.is_dir():
        return 0
    import pyarrow.compute as pc
    tables = _tables(st, meta.get("table_id")) if st.dir.is_dir() else []
    want = spec_json(spec)
    keep = [t for t in tables if spec is None or part_metadata(t).get("spectra") == want]
    old = pa.concat_tables(keep) if keep else schema().empty_table()
    ok = [u for u, r in done.items() if r.get("status") == "ok" and u in units]
    kept = old.filter(pc.is_in(old.column("unit_id"), value_set=pa.array(ok, type=pa.string())))
    if kept.num_rows:  # one row per key: the last written
        frame = kept.to_pandas().drop_duplicates(KEY, keep="last")
        kept = pa.Table.from_pandas(frame, schema=schema(), preserve_index=False)
    have = set(kept.column("unit_id").to_pylist())
    rerun = [u for u in ok if u not in have] if spec is not None else []
    for u in rerun:
        del done[u]
    smeta = _metadata(meta, spec)
    if spec is None:  # spectra no longer asked for: those kept keep the settings they were computed with
        smeta["spectra"] = next((part_metadata(t).get("spectra") for t in reversed(tables)), None)
    same = (len(tables) == 1 and kept.num_rows == tables[0].num_rows
            and part_metadata(tables[0]) == json.loads(metadata_json(smeta)))
    if tables and not same:
        st.replace(kept, schema(), smeta, stage)
    elif not tables and spec is not None:
        st.write([], schema(), smeta, allow_empty=True)
    return len(rerun)


def finish_spectra(out_dir: Path, meta: dict[str, Any], spec: Spectra | None, stage: str = "spectra-finish") -> None:
    """Compact the spectra table into one part (a complete sweep's last step)."""
    st = spectra_store(out_dir)
    if not st.dir.is_dir() or len(st.parts()) <= 1:
        return
    tables = [t for _, t in st.tables()]
    table = pa.concat_tables(tables)
    frame = table.to_pandas().drop_duplicates(KEY, keep="last")
    st.replace(pa.Table.from_pandas(frame, schema=schema(), preserve_index=False), schema(),
               _metadata(meta, spec), stage)


def merge_spectra(out_dir: Path, shard_dirs: Sequence[Path], peaks: pd.DataFrame, meta: dict[str, Any]) -> int:
    """``rfbi merge``: the shards' spectra tables as one, beside the merged peaks (the
    spectra of the ``ok`` runs of ``peaks``); the caller holds ``out_dir``'s lock. Returns
    its number of rows (0: no shard has spectra, nothing written)."""
    tables, spec = [], None
    for d in shard_dirs:
        st = spectra_store(d)
        if st.dir.is_dir():
            for t in (t for _, t in st.tables()):
                tables.append(t)
                spec = part_metadata(t).get("spectra") or spec
    if not tables:
        return 0
    import pyarrow.compute as pc

    ok = peaks.loc[peaks["status"] == "ok", "unit_id"].unique().tolist()
    table = pa.concat_tables(tables)
    table = table.filter(pc.is_in(table.column("unit_id"), value_set=pa.array(ok, type=pa.string())))
    frame = table.to_pandas().drop_duplicates(KEY, keep="last")
    out = spectra_store(out_dir)
    out.recover()
    smeta = {"table_id": meta.get("table_id"), "study_name": meta.get("study_name"), "spectra": spec}
    out.replace(pa.Table.from_pandas(frame, schema=schema(), preserve_index=False), schema(), smeta, "spectra-merge")
    return len(frame)


def read_spectra(out_dir: str | Path, peaks: pd.DataFrame | None = None) -> pd.DataFrame:
    """The spectra of a results directory, joined with the keys and parameters of the peak
    rows they belong to (one spectra row per peaks row that its run fills).

    Only the spectra of runs the peaks table holds with ``status = ok`` are returned (a
    kill between a batch's spectra and its peaks leaves spectra of runs without rows).
    """
    import pandas as pd

    st = spectra_store(out_dir)
    tables = [t for _, t in st.tables()] if st.dir.is_dir() else []
    if not any(t.num_rows for t in tables):
        raise InputError("no floor spectra in this results directory (add spectra: to the study and run rfbi sweep)",
                         str(out_dir))
    frame = pd.concat([t.to_pandas() for t in tables], ignore_index=True).drop_duplicates(KEY, keep="last")
    if peaks is None:
        peaks = ResultStore(out_dir).read()
    rows = peaks[peaks["status"] == "ok"]
    keys = [c for c in rows.columns if c in ("case_index", "case_id", "configuration_index", "unit_id")
            or c in RECORD_COLUMNS or c in parameter_columns(rows)]
    out = rows[keys].merge(frame, on="unit_id", how="inner")
    return out.sort_values(["case_index", "configuration_index", "location", "damping", "period_s"],
                           kind="stable").reset_index(drop=True)


def parameter_columns(peaks: pd.DataFrame) -> list[str]:
    """The swept parameters of a peaks table (the columns that are not of the row schema)."""
    from ..outputs import COLUMNS

    return [c for c in peaks.columns if c not in COLUMNS]


#: Columns that name the record of a row (a suite as a sweep axis): statistics are over them.
RECORD_COLUMNS: tuple[str, ...] = ("record", "event", "scale_factor", "excitation.horizontal.record",
                                   "excitation.vertical.record")


def spectra_statistics(frame: pd.DataFrame, over: Sequence[str] = RECORD_COLUMNS,
                       by: Iterable[str] | None = None) -> pd.DataFrame:
    """Statistics of spectra over the records: per group of everything else (the other
    parameters, configuration, location, damping, period), the number of records ``n``, the
    mean, the median and 16th/84th percentiles of ``sa_g`` (lognormal, as
    :func:`~rfbi_cli.motions.spectra.suite_statistics`: ``exp(mean ln Sa -/+ std ln Sa)``,
    ``ddof = 1``; ``beta`` = that std) and the max.

    ``frame`` is :func:`read_spectra`'s. Without a record column (a study of one record)
    each group is one run: ``n = 1``, every statistic is its Sa and ``beta = 0``.
    """
    if by is None:
        skip = set(over) | {"case_index", "case_id", "unit_id", "configuration_index", "sa_g", "sa_m_s2"}
        by = [c for c in frame.columns if c not in skip]
    by = list(by)
    logs = np.log(frame["sa_g"].where(frame["sa_g"] > 0))
    work = frame[by].copy()
    work["sa_g"], work["_ln"] = frame["sa_g"], logs
    grouped = work.groupby(by, sort=False, dropna=False)
    stats = grouped.agg(n=("sa_g", "size"), mean_g=("sa_g", "mean"), max_g=("sa_g", "max"),
                        _mu=("_ln", "mean"), _sd=("_ln", lambda s: float(s.std(ddof=1)) if len(s) > 1 else 0.0))
    stats["median_g"] = np.exp(stats["_mu"])
    stats["p16_g"] = np.exp(stats["_mu"] - stats["_sd"])
    stats["p84_g"] = np.exp(stats["_mu"] + stats["_sd"])
    stats["beta"] = stats["_sd"]
    return stats.drop(columns=["_mu", "_sd"]).reset_index()
