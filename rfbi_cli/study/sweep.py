"""``rfbi sweep``: expand a study, skip what is done, dispatch the rest, store the rows.

A *case* is one point of the sweep; a *row* is a case in one configuration; a *unit*
is one run, identified by the hash of what the run depends on (the configuration, the
resolved config with the isolators it lacks reset, the records' checksums). Rows that
share a unit (``fixed`` at every friction coefficient) are filled from one run.

With ``shard = (K, N)`` a sweep runs only the K-th of N slices of the units
(:mod:`.shard`) and records the slice in the table's metadata (``shard``), next to the
whole study's size (``plan``), for ``rfbi merge``.
"""

from __future__ import annotations

import json
import sys
import time
from collections import defaultdict
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import pyarrow as pa

from .. import __version__
from ..case.excitation import check_records, window_length
from ..config import Config
from ..errors import InputError, interrupt_code
from ..io import metadata_json
from ..outputs import (ALWAYS_KEPT, COLUMNS, KEY_NAMES, OUTPUT_NAMES, RECORD_NAMES, RESULT_STATUSES, arrow_fields,
                       output_columns)
from .dispatch import ExecutorLost, check_executor_options, make_executor
from .ids import MODEL_REVISION, UnitIds, case_id
from .shard import shard_units, task_costs
from ..case.floor_spectra import check_locations
from ..config.schema import Spectra
from .spec import Study, case_bar, shallow_copy
from .spectra_table import SpectraWriter, finish_spectra, reconcile_spectra
from .store import ResultStore, new_table_id, part_metadata
from .worker import UnitTask, prepare_worker

@dataclass
class Plan:
    """The rows of a study and the units they need."""

    study: Study
    rows: dict[str, list[dict[str, Any]]]  # unit id -> the rows it fills
    tasks: dict[str, UnitTask]
    records: dict[str, str]
    schema: pa.Schema
    outputs: list[str]
    shard: tuple[int, int] | None = None  # (K, N) when the plan is the K-th of N slices
    study_rows: int = 0  # rows and units of the whole study (equal to the plan's unless sharded)
    study_units: int = 0
    whole: dict[str, list[dict[str, Any]]] = field(default_factory=dict, repr=False)  # the whole study's rows
    spectra: Spectra | None = None  # the floor spectra every ok run gets (spectra_table)

    @property
    def study_templates(self) -> dict[str, list[dict[str, Any]]]:
        """Unit id -> the rows it fills, for the whole study (the plan's own unless sharded)."""
        return self.whole or self.rows

    @property
    def n_rows(self) -> int:
        return sum(len(r) for r in self.rows.values())

    def row_keys(self) -> list[list[Any]]:
        """``[case_index, case_id, configuration]`` of every row, in study order."""
        rows = sorted((r for rs in self.rows.values() for r in rs),
                      key=lambda r: (r["case_index"], r["configuration_index"]))
        return [[r["case_index"], r["case_id"], r["configuration"]] for r in rows]


def record_checksums(cfg, base_dir: Path) -> dict[str, str]:
    """SHA-256 of every record file a config reads (cached per path)."""
    from ..motions import find_record
    from ..motions.record_file import read_record_file

    out = {}
    for name in ("horizontal", "vertical"):
        comp = getattr(cfg.excitation, name)
        if comp is None or comp.record is None:
            continue
        key = (comp.record, str(base_dir))
        rec = _RESOLVED.get(key)
        if rec is None:
            rec = comp.record
            if not Path(rec).is_absolute() and (base_dir / rec).exists():
                rec = str(base_dir / rec)
            _RESOLVED[key] = rec
        if rec not in _CHECKSUMS:
            try:
                path = find_record(rec)
            except InputError as err:
                source, line = cfg.locate("excitation", name, "record")
                raise InputError(err.message, source, f"excitation.{name}.record", line) from None
            _CHECKSUMS[rec] = (path.name, read_record_file(path).checksum)
        fname, digest = _CHECKSUMS[rec]
        out[f"{name}:{fname}"] = digest
    return out


_CHECKSUMS: dict[str, tuple[str, str]] = {}
_RESOLVED: dict[tuple[str, str], str] = {}  # (record as given, base directory) -> the record read


def plan(study: Study, out_dir: Path, shard: tuple[int, int] | None = None, progress: bool = False) -> Plan:
    """Group the rows of the study's validated cases by unit, build the tasks.

    The configs are those :func:`~rfbi_cli.study.spec.load_study` validated; each task
    carries its config as it is (pickled to the worker, not validated again).

    With ``shard = (K, N)`` only the units of the K-th of N slices (and their rows) are
    kept (:mod:`.shard`); the schema is the whole study's either way. With ``progress``,
    a bar on stderr counts the cases planned (beyond a few thousand:
    :func:`~rfbi_cli.study.spec.case_bar`).
    """
    rows: dict[str, list[dict[str, Any]]] = defaultdict(list)
    tasks: dict[str, UnitTask] = {}
    records: dict[str, str] = {}
    base_dir = study.path.parent
    params = study.parameters
    outputs = study.spec.outputs or study_outputs(study.configs)
    outputs = list(dict.fromkeys(list(outputs) + list(ALWAYS_KEPT)))
    hist_dir = out_dir / "histories"
    confs = list(study.spec.configurations)
    spectra = study_spectra(study)
    ids = UnitIds()
    parsed: set = set()
    by_excitation: dict[int, tuple[Any, dict[str, str], Any]] = {}  # id(excitation) -> (it, checksums, window)
    with case_bar(study, "planning", progress) as tick:
        for i, (case, cfg) in enumerate(zip(study.cases, study.configs, strict=True)):
            hit = by_excitation.get(id(cfg.excitation))
            if hit is None or hit[0] is not cfg.excitation:  # (cases share the section no case overrides)
                check_records(cfg, base_dir, parsed)  # every distinct record parsed before anything runs
                hit = by_excitation[id(cfg.excitation)] = (
                    cfg.excitation, record_checksums(cfg, base_dir), window_length(cfg, base_dir))
                records.update(hit[1])
            recs, window = hit[1], hit[2]
            cid = case_id(case)
            sent = _without_provenance(cfg)
            uids = ids.ids(cfg, confs, recs)
            for ci, conf in enumerate(confs):
                uid = uids[conf]
                if uid not in tasks:
                    tasks[uid] = UnitTask(
                        uid, conf, sent,
                        str(hist_dir / f"{uid}.parquet") if study.spec.histories else None,
                        study.spec.time_limit, str(base_dir), window, spectra,
                    )
                rows[uid].append({"case_index": i, "case_id": cid, "configuration": conf,
                                  "configuration_index": ci, "unit_id": uid,
                                  **({} if study.suite is None else study.suite.row_values(case["record"])),
                                  **{p: case.get(p) for p in params}})
            tick(i)
    fields = arrow_fields(KEY_NAMES)
    if study.suite is not None:  # the record axis: its columns after the keys (the parameter among them)
        fields += arrow_fields(RECORD_NAMES)
        params = [p for p in params if p not in RECORD_NAMES]
    for p in params:
        fields.append(pa.field(p, _param_type([c.get(p) for c in study.cases])))
    fields += arrow_fields(outputs)
    full = Plan(study, dict(rows), tasks, records, pa.schema(fields), outputs, spectra=spectra)
    full.study_rows, full.study_units = full.n_rows, len(tasks)
    if shard is None:
        return full
    keep = shard_units(tasks, *shard)
    return Plan(study, {u: r for u, r in full.rows.items() if u in keep}, {u: t for u, t in tasks.items() if u in keep},
                records, full.schema, outputs, shard, full.study_rows, full.study_units, full.rows, spectra)


def study_spectra(study: Study) -> Spectra | None:
    """The floor spectra a study asks for: its ``spectra`` key, else its base config's
    ``spectra`` section; every ``floor_K`` checked against every case's building."""
    spec = study.spec.spectra
    key = "spectra.locations"
    if spec is None and study.configs:
        spec, key = study.configs[0].spectra, "base: spectra.locations"
    if spec is not None:
        for storeys in sorted({c.building.storeys for c in study.configs}):
            try:
                check_locations(spec, storeys)
            except InputError as err:
                raise InputError(err.message, str(study.path), f"{key}{err.key[len('spectra.locations'):]}",
                                 study.lines.get(("spectra", "locations"))) from None
    return spec


def study_outputs(configs: list[Config]) -> list[str]:
    """The output columns of a study's rows: :data:`OUTPUT_NAMES`, with the per-disk and
    per-bearing columns for the most disks and bearings any of its cases has."""
    counts = [(len(c.machine.disks), len(c.machine.bearings)) for c in configs]
    most = (max((d for d, _ in counts), default=0), max((b for _, b in counts), default=0))
    return [c.name for c in output_columns(equipment=most)] if counts else list(OUTPUT_NAMES)


def _without_provenance(cfg: Config) -> Config:
    """``cfg`` as a worker gets it: the validated config without the loader's record of
    where each key came from (a worker's messages never cite study lines)."""
    out = shallow_copy(cfg)
    out._where = None
    return out


def _param_type(values: list[Any]) -> pa.DataType:
    vals = [v for v in values if v is not None]
    if vals and all(isinstance(v, bool) for v in vals):
        return pa.bool_()
    if vals and all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in vals):
        return pa.float64()
    return pa.string()


@dataclass
class SweepSummary:
    """What a sweep did."""

    out_dir: Path
    rows: int
    units: int
    ran: int
    reused: int
    failed: int
    wall_time_s: float
    interrupted: bool = False
    stop_code: int = 130  # when interrupted: 128 + the signal that stopped it (130, 143, 129)
    lost: str | None = None  # the executor was lost mid-study (a Dask scheduler gone): why
    not_run: int = 0  # runs planned that did not run (interrupted or lost)
    statuses: dict[str, int] = field(default_factory=dict)  # of the runs that ran
    shard: tuple[int, int] | None = None
    row_keys: list[list[Any]] = field(default_factory=list, repr=False)  # the plan's rows (Plan.row_keys)
    rows_reused: int = 0  # rows of the table kept from before the sweep
    rows_added: int = 0  # rows of the plan that were not (computed, or filled from a run already there)
    rows_dropped: int = 0  # rows of the table the study no longer holds (or whose run changed)
    changed: bool = False  # the table was of another version of the study


def fingerprint(p: Plan) -> dict[str, Any]:
    """What identifies the study that owns a table: its name and file, the digest of its
    resolved runs, its configurations, the package version and the records' checksums."""
    from ..digest import digest

    out = {"study_name": p.study.name, "study_file": str(p.study.path), "study_checksum": p.study.checksum,
           "runs": digest(sorted(p.study_templates)), "configurations": list(p.study.spec.configurations),
           "package_version": __version__, "records": p.records}
    if p.study.suite is not None:  # (only then: the fingerprints of other studies stay as they were)
        out["suite"] = digest(p.study.suite.metadata())
    return out


def metadata(p: Plan) -> dict[str, Any]:
    return {
        "study_name": p.study.name,
        "study_file": str(p.study.path),
        "study_text": p.study.text,
        "study_checksum": p.study.checksum,
        "base_config": Config.model_validate(p.study.base_data).model_dump(mode="json"),
        "package_version": __version__,
        "model_revision": MODEL_REVISION,
        "records": p.records,
        "parameters": p.study.parameters,
        "configurations": list(p.study.spec.configurations),
        "plan": {"rows": p.study_rows, "units": p.study_units, "cases": len(p.study.cases)},
        "fingerprint": fingerprint(p),
        "shard": None if p.shard is None else {"index": p.shard[0], "count": p.shard[1], "rows": p.row_keys()},
        **({} if p.study.suite is None else {"suite": p.study.suite.metadata()}),
    }


def _fill(template: dict[str, Any], result: dict[str, Any], outputs: list[str]) -> dict[str, Any]:
    row = dict(template)
    for c in outputs:
        v = result.get(c)
        if v is not None and COLUMNS[c].dtype == "int64":
            v = int(v)
        row[c] = v
    if isinstance(row.get("message"), str) is False:
        row["message"] = row.get("message") or ""
    return row


def sweep_study(study: Study, out_dir: Path, *, executor: str = "process", jobs: int | None = None,
              scheduler: str | None = None, force: bool = False, progress: bool = True,
              flush_every: int = 32, flush_seconds: float = 1.0,
              shard: tuple[int, int] | None = None) -> SweepSummary:
    """Run what is missing (or failed) of ``study`` into ``out_dir``.

    The directory's table is first made the study's (:func:`reconcile`: rows whose run is
    unchanged kept and renumbered, the others dropped; another study's table refused
    unless ``force``, which recomputes into a clean table), under the directory's lock.
    With ``shard = (K, N)`` only the K-th of N slices of the study's runs (:mod:`.shard`).
    """
    t0 = time.perf_counter()
    check_executor_options(executor, jobs, scheduler)  # even when nothing is left to run
    p = plan(study, out_dir, shard, progress=progress)
    store = ResultStore(out_dir)
    with store.lock():
        store.recover()
        for part, dest, why in store.set_aside_damaged():
            print(f"rfbi: {part}: {why}; moved to {dest}, its rows are computed again", file=sys.stderr, flush=True)
        rec = reconcile(store, p, force)
        reconcile_spectra(out_dir, p.spectra, rec.done, rec.meta, p.study_templates)  # (ok runs without their spectra run again)
        summary = _run(p, store, rec, executor=executor, jobs=jobs, scheduler=scheduler, progress=progress,
                       flush_every=flush_every, flush_seconds=flush_seconds)
    summary.wall_time_s = time.perf_counter() - t0
    return summary


@dataclass
class Reconciled:
    """The table a sweep starts from (:func:`reconcile`)."""

    meta: dict[str, Any]
    done: dict[str, dict[str, Any]]  # unit id -> a row of it, for the units done
    keys: set[tuple[str, str]]  # the keys now in the table
    reused: int = 0
    added: int = 0
    dropped: int = 0
    changed: bool = False  # the table was another version of the study (or lost rows)


def claim(store: ResultStore, p: Plan, tables: list, force: bool) -> str:
    """The table id ``p`` may write under in ``store``; refuses (:class:`InputError`) a
    table of another study, unless ``force``."""
    tid = store.table_id(tables) or new_table_id()
    if force:
        return tid
    rows = [(part_metadata(t), t) for _, t in tables if t.num_rows]
    if not rows:
        return tid
    old, _ = rows[-1]
    name, file = old.get("study_name"), old.get("study_file")
    hint = "use --force to recompute it into a clean table, or give another --out"
    if name != p.study.name:
        raise InputError(f"holds the table of study {name!r} ({file}), not of study {p.study.name!r} "
                         f"({p.study.path}): {hint}", str(store.dir), param="out")
    runs = {u for _, t in rows for u in t.column("unit_id").to_pylist()}
    if old.get("model_revision", 1) != MODEL_REVISION and file == str(p.study.path):
        return tid  # the same study run by an older solver: every row runs again (reconcile drops the old)
    if not runs & set(p.study_templates):
        raise InputError(f"holds a table of study {name!r} ({file}) and none of its {len(runs)} runs is one of "
                         f"{p.study.path} (other records, solver or fixed values?): {hint}", str(store.dir), param="out")
    return tid


def reconcile(store: ResultStore, p: Plan, force: bool = False, stage: str = "reconcile") -> Reconciled:
    """Make the table of ``store`` that of the study of ``p`` (one part), before any run.

    Rows whose run (unit) is unchanged and finished are kept, with the study's
    ``case_index`` and parameters; a case new to the study whose run is already there (a
    ``fixed`` row at a new friction) is filled from it; rows the study no longer holds, or
    whose run changed or failed, go. With ``force`` the table starts empty.
    """
    tables = store.tables()
    tid = claim(store, p, tables, force)
    meta = {**metadata(p), "table_id": tid}
    old_rows = [] if force else [r for _, t in tables for r in t.to_pylist()]
    old_keys = {(r["case_id"], r["configuration"]): r for r in old_rows}
    have_outputs = all(c in t.schema.names for _, t in tables for c in p.outputs)
    done = {r["unit_id"]: r for r in old_rows if r.get("status") in RESULT_STATUSES and have_outputs}
    rows, keys = [], set()
    for uid, templates in p.study_templates.items():
        if uid in done:
            rows += [_fill(tpl, done[uid], p.outputs) for tpl in templates]
            keys.update((tpl["case_id"], tpl["configuration"]) for tpl in templates)
    rows.sort(key=lambda r: (r["case_index"], r["configuration_index"]))
    kept: set[tuple[str, str]] = set()
    dropped = 0
    if old_keys:  # (a new table keeps and drops nothing)
        study_keys = {(t["case_id"], t["configuration"]): u for u, ts in p.study_templates.items() for t in ts}
        kept = {k for k in keys if k in old_keys and old_keys[k]["unit_id"] == study_keys[k]}
        dropped = sum(1 for k, r in old_keys.items() if study_keys.get(k) != r["unit_id"])
    added = sum(1 for ts in p.rows.values() for t in ts if (t["case_id"], t["configuration"]) not in kept)
    old_meta = part_metadata(tables[-1][1]) if tables else {}
    old_runs = (old_meta.get("fingerprint") or {}).get("runs", meta["fingerprint"]["runs"])  # (none in older tables)
    changed = bool(old_rows) and (dropped > 0 or old_runs != meta["fingerprint"]["runs"]
                                  or old_meta.get("study_checksum") != meta["study_checksum"])
    same = (len(tables) == 1 and old_meta == json.loads(metadata_json(meta))
            and [(r["case_id"], r["configuration"], r["case_index"]) for r in old_rows]
            == [(r["case_id"], r["configuration"], r["case_index"]) for r in rows])
    if tables and not same:  # (a new directory gets its first part from the runs)
        store.replace(rows, p.schema, meta, stage)
    store.set_owner(tid, meta)
    return Reconciled(meta, done, keys, len(kept), added, dropped, changed)


def _run(p: Plan, store: ResultStore, rec: Reconciled, *, executor: str, jobs: int | None, scheduler: str | None,
         progress: bool, flush_every: int, flush_seconds: float) -> SweepSummary:
    """Run the plan's units not done into ``store``, whose table is ``rec``'s."""
    meta, keys = rec.meta, set(rec.keys)
    buffer: list[dict[str, Any]] = []
    todo = [t for uid, t in p.tasks.items() if uid not in rec.done]
    # the longest expected runs first, so that no worker is left with a long one at the end
    # (the pool hands out runs as workers free up: the dynamic form of the LPT rule)
    cost = task_costs({t.unit_id: t for t in todo})
    todo.sort(key=lambda t: -cost[t.unit_id])
    failed = 0
    statuses: dict[str, int] = defaultdict(int)
    bar = None
    if progress:
        from tqdm import tqdm

        bar = tqdm(total=len(todo), unit="run", desc=f"{p.study.name} (runs)", dynamic_ncols=True, file=sys.stderr)
    last_flush = time.monotonic()
    ex = make_executor(executor, jobs, scheduler, prepare_worker) if todo else None
    spectra = SpectraWriter(store.dir, meta, p.spectra) if p.spectra is not None else None
    interrupted = False
    stop_code = 130
    lost = None
    ran = 0
    try:
        if ex is not None:
            for task, result in ex.run(todo):
                ran += 1
                if spectra is not None:
                    spectra.add(task.unit_id, task.configuration, result)
                statuses[result.get("status") or "failed"] += 1
                if result.get("status") not in RESULT_STATUSES:
                    failed += 1
                for tpl in p.rows[task.unit_id]:
                    key = (tpl["case_id"], tpl["configuration"])
                    if key not in keys:  # never a key twice in the visible parts
                        keys.add(key)
                        buffer.append(_fill(tpl, result, p.outputs))
                if bar is not None:
                    bar.update(1)
                    bar.set_postfix(failed=failed, refresh=False)
                if len(buffer) >= flush_every or time.monotonic() - last_flush > flush_seconds:
                    if spectra is not None:  # a run's spectra before its rows (spectra_table)
                        spectra.flush()
                    store.write(buffer, p.schema, meta)
                    buffer, last_flush = [], time.monotonic()
    except KeyboardInterrupt as exc:  # Ctrl-C, SIGTERM, SIGHUP (errors.Interrupted)
        interrupted, stop_code = True, interrupt_code(exc)
    except ExecutorLost as exc:  # the rows that came back are kept; the rest did not run
        lost = str(exc)
    finally:
        if ex is not None:
            ex.close()
        if spectra is not None:
            spectra.flush()
        store.write(buffer, p.schema, meta)
        if bar is not None:
            bar.close()
    if not interrupted and lost is None:
        finish(store, p.schema, meta)
        if p.spectra is not None:
            finish_spectra(store.dir, meta, p.spectra)
    return SweepSummary(store.dir, p.n_rows, len(p.tasks), ran, len(p.tasks) - len(todo), failed, 0.0,
                        interrupted, stop_code, lost, len(todo) - ran, dict(statuses), p.shard, p.row_keys(),
                        rec.reused, rec.added, rec.dropped, rec.changed)


def finish(store: ResultStore, schema: pa.Schema, meta: dict[str, Any], stage: str = "finish") -> None:
    """Compact the table into one part carrying ``meta`` (:meth:`ResultStore.replace`).

    A single part whose metadata is stale (the study file changed, a shard's slice moved)
    is rewritten too, and a plan with no rows (a shard with no runs) still leaves an empty
    part, so that ``rfbi merge`` and ``rfbi check`` find the table and its metadata.
    """
    old = store.parts()
    if len(old) == 1 and store.metadata() == json.loads(metadata_json(meta)):
        return
    rows = store.read_table(schema) if old else pa.Table.from_pylist([], schema=schema)
    store.replace(rows, schema, meta, stage)
