"""``rfbi merge``: the tables of a study's shards as one table.

Each shard's table (``rfbi sweep STUDY --shard K/N``) carries, in its metadata, the
study's text and checksum, the package version, the record checksums, the study's
total number of rows and runs (``plan``), and its slice: ``shard = {index, count,
rows}``, the ``[case_index, case_id, configuration]`` of every row the slice holds.
Merging

1. refuses (:class:`~rfbi_cli.errors.InputError`) tables of different study files,
   package versions, records or shard counts, and an output directory that is one of
   the inputs;
2. takes from each shard the rows of its slice (a shard directory seeded with a whole
   table, to resume from it, holds more: the others are ignored);
3. reports the shards that are missing (their K), the rows of present shards that are
   missing (an interrupted shard), and rows given twice (the last given wins);
4. writes one part to the output directory, in the store's format, with the study's
   metadata; when every shard is there the table is the whole study's (``shard: null``,
   as an unsharded sweep writes it), otherwise ``shard`` records the indices merged, so
   that the missing shards can be merged in later.

Time histories (``histories/``) are copied along, and the floor spectra (``_spectra/``) of
the merged table's ``ok`` runs are merged into one table beside it.
"""

from __future__ import annotations

import shutil
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import pandas as pd
import pyarrow as pa

from ..errors import InputError
from .spectra_table import merge_spectra
from .store import KEY, ResultStore, new_table_id


@dataclass
class ShardTable:
    """One input of a merge: a results directory, its table and its slice."""

    dir: Path
    meta: dict[str, Any]
    frame: pd.DataFrame
    schema: pa.Schema
    count: int
    indices: list[int]
    keys: list[tuple[int, str, str]] | None  # None: a whole-study table

    @classmethod
    def read(cls, directory: Path) -> ShardTable:
        store = ResultStore(directory)
        frame = store.read()
        meta = store.metadata()
        schema = store.schema()
        shard = meta.get("shard")
        if not shard:
            return cls(Path(directory), meta, frame, schema, 1, [1], None)
        indices = list(shard.get("indices") or [shard["index"]])
        keys = [(int(i), str(c), str(k)) for i, c, k in shard.get("rows", [])]
        return cls(Path(directory), meta, frame, schema, int(shard["count"]), indices, keys)

    @property
    def label(self) -> str:
        return f"{self.dir} (shard {','.join(map(str, self.indices))} of {self.count})"


@dataclass
class MergeReport:
    """What a merge found and wrote."""

    out_dir: Path
    study_name: str
    study_file: str
    count: int
    present: list[int]
    rows: int
    expected_rows: int | None
    missing_shards: list[int] = field(default_factory=list)
    missing_shard_rows: int | None = None
    missing_rows: list[tuple[int, str, str]] = field(default_factory=list)
    missing_row_count: int = 0
    duplicates: list[tuple[int, str, str]] = field(default_factory=list)
    ignored: int = 0
    statuses: dict[str, int] = field(default_factory=dict)

    @property
    def complete(self) -> bool:
        return not (self.missing_shards or self.missing_row_count or self.duplicates)

    @property
    def exit_code(self) -> int:
        """0 when the table is whole and consistent, 1 when rows are missing or doubled."""
        return 0 if self.complete else 1

    def problems(self, show: int = 10) -> list[str]:
        """One line per problem, for stderr."""
        out = []
        if self.missing_shards:
            n = f" ({self.missing_shard_rows} rows)" if self.missing_shard_rows is not None else ""
            runs = "; ".join(f"rfbi sweep {self.study_file} --shard {k}/{self.count}" for k in self.missing_shards[:4])
            out.append(f"missing shard(s) {', '.join(map(str, self.missing_shards))} of {self.count}{n}: "
                       f"run {runs}{'; ...' if len(self.missing_shards) > 4 else ''} and merge again")
        if self.missing_row_count:
            listed = "; ".join(f"case {i} {c} {k}" for i, c, k in self.missing_rows[:show])
            more = f"; ... and {self.missing_row_count - show} more" if self.missing_row_count > show else ""
            out.append(f"{self.missing_row_count} row(s) missing from the shards given"
                       + (f": {listed}{more}" if listed else "") + " (an interrupted shard? rerun it to resume)")
        if self.duplicates:
            listed = "; ".join(f"case {i} {c} {k}" for i, c, k in self.duplicates[:show])
            more = f"; ... and {len(self.duplicates) - show} more" if len(self.duplicates) > show else ""
            out.append(f"{len(self.duplicates)} row(s) given by more than one shard (the last given kept): "
                       f"{listed}{more}")
        return out

    def text(self) -> str:
        counts = ", ".join(f"{n} {s}" for s, n in sorted(self.statuses.items())) or "no rows"
        whole = f" of {self.expected_rows}" if self.expected_rows is not None else ""
        line = (f"{self.study_name}: merged shard(s) {', '.join(map(str, self.present))} of {self.count}: "
                f"{self.rows}{whole} rows ({counts}) -> {self.out_dir}")
        if self.ignored:
            line += f"\n  {self.ignored} row(s) outside their shard's slice ignored"
        return line


def _refuse_mismatch(tables: list[ShardTable]) -> None:
    first = tables[0]
    for t in tables[1:]:
        if t.meta.get("study_checksum") != first.meta.get("study_checksum"):
            raise InputError(
                f"from another study file: {t.meta.get('study_file')} (sha256 {str(t.meta.get('study_checksum'))[:12]}) "
                f"where {first.dir} is from {first.meta.get('study_file')} "
                f"(sha256 {str(first.meta.get('study_checksum'))[:12]}); merge shards of one study",
                str(t.dir), "study_checksum")
        if t.meta.get("package_version") != first.meta.get("package_version"):
            raise InputError(
                f"written by rfbi {t.meta.get('package_version')} where {first.dir} was written by rfbi "
                f"{first.meta.get('package_version')}; rerun the shards with one version", str(t.dir), "package_version")
        if t.meta.get("records") != first.meta.get("records"):
            raise InputError(f"read other record files than {first.dir} (their SHA-256 differ)", str(t.dir), "records")
        if t.count != first.count:
            raise InputError(f"is one of {t.count} shard(s) where {first.dir} is one of {first.count}; "
                             "merge shards of one --shard K/N split", str(t.dir), "shard")


def read_shards(out_dir: Path, shard_dirs: list[Path]) -> list[ShardTable]:
    """Read and cross-check the inputs of a merge (refusing mismatches)."""
    if not shard_dirs:
        raise InputError("expected at least one shard directory", "rfbi merge")
    out = Path(out_dir).resolve()
    for d in shard_dirs:
        if Path(d).resolve() == out:
            raise InputError("OUT_DIR is also a shard directory: merge into a new directory", str(d))
    tables = [ShardTable.read(Path(d)) for d in shard_dirs]
    _refuse_mismatch(tables)
    return tables


def merge_tables(tables: list[ShardTable]) -> tuple[pd.DataFrame, MergeReport]:
    """The merged frame and the report (the frame in study order, one row per key)."""
    first = tables[0]
    frames, ignored = [], 0
    for t in tables:
        f = t.frame
        if t.keys is not None:
            wanted = {(c, k) for _, c, k in t.keys}
            inside = pd.Series([key in wanted for key in zip(f["case_id"], f["configuration"])], index=f.index,
                               dtype=bool)
            ignored += int((~inside).sum())
            f = f[inside]
        frames.append(f)
    allrows = pd.concat(frames, ignore_index=True)
    dup_mask = allrows.duplicated(KEY, keep="last")
    dups = allrows[dup_mask]
    duplicates = sorted({(int(r.case_index), str(r.case_id), str(r.configuration)) for r in dups.itertuples()})
    merged = allrows[~dup_mask].sort_values(["case_index", "configuration_index"], kind="stable").reset_index(drop=True)

    present = sorted({i for t in tables for i in t.indices})
    plan_rows = (first.meta.get("plan") or {}).get("rows")
    have = set(zip(merged["case_id"], merged["configuration"]))
    missing_rows: list[tuple[int, str, str]] = []
    missing_row_count = 0
    missing_shard_rows = None
    if all(t.keys is not None for t in tables):
        expected = {(c, k): (i, c, k) for t in tables for i, c, k in (t.keys or [])}
        missing_rows = sorted(v for key, v in expected.items() if key not in have)
        missing_row_count = len(missing_rows)
        if plan_rows is not None:
            missing_shard_rows = int(plan_rows) - len(expected)
    elif plan_rows is not None:  # whole-study tables: only the count is known
        missing_row_count = max(int(plan_rows) - len(merged), 0)
    missing_shards = [k for k in range(1, first.count + 1) if k not in present]
    statuses = {str(s): int(n) for s, n in merged["status"].astype(str).value_counts().items()} if len(merged) else {}
    report = MergeReport(Path(), str(first.meta.get("study_name")), str(first.meta.get("study_file", "STUDY")),
                         first.count, present, len(merged),
                         int(plan_rows) if plan_rows is not None else None, missing_shards, missing_shard_rows,
                         missing_rows, missing_row_count, duplicates, ignored, statuses)
    return merged, report


def merged_metadata(tables: list[ShardTable], report: MergeReport) -> dict[str, Any]:
    """The first input's metadata, its slice replaced by what the merge covers."""
    meta = dict(tables[0].meta)
    if report.missing_shards:
        keys = sorted({tuple(k) for t in tables for k in (t.keys or [])})
        meta["shard"] = {"indices": report.present, "count": report.count, "rows": [list(k) for k in keys]}
    else:
        meta["shard"] = None
    meta["merged_from"] = [{"dir": str(t.dir), "shard": t.indices, "count": t.count} for t in tables]
    return meta


def merge_shards(out_dir: Path, shard_dirs: list[Path]) -> MergeReport:
    """Merge the tables of ``shard_dirs`` into ``out_dir`` (whose table is replaced)."""
    tables = read_shards(out_dir, shard_dirs)
    merged, report = merge_tables(tables)
    report.out_dir = Path(out_dir)
    schema = tables[0].schema
    store = ResultStore(out_dir)
    rows = pa.Table.from_pandas(merged[schema.names], schema=schema, preserve_index=False)
    with store.lock():
        store.recover()
        owner = store.owner()
        meta = {**merged_metadata(tables, report), "table_id": owner["table_id"] if owner else new_table_id()}
        store.replace(rows, schema, meta, "merge")
        store.set_owner(meta["table_id"], meta)
        merge_spectra(Path(out_dir), [t.dir for t in tables], merged, meta)  # (none without spectra)
    for t in tables:
        hist = t.dir / "histories"
        if hist.is_dir():
            dest = Path(out_dir) / "histories"
            dest.mkdir(parents=True, exist_ok=True)
            for f in hist.glob("*.parquet"):
                if not (dest / f.name).exists():
                    shutil.copy2(f, dest / f.name)
    return report
