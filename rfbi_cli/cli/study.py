"""``rfbi validate``, ``rfbi sweep`` and ``rfbi show``: a parametric study, planned, run
and summarised."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Annotated, Optional

import typer

from .app import app, progress_wanted

if TYPE_CHECKING:  # pragma: no cover
    from ..study.spec import Study
    from ..study.sweep import SweepSummary


WhereOpt = Annotated[
    Optional[list[str]],
    typer.Option("--where", metavar="KEY=VALUE", help="Keep rows with KEY=VALUE[,VALUE...] (repeatable), e.g. configuration=fixed."),
]
YesOpt = Annotated[bool, typer.Option("--yes", "-y", help="Accept a study of over 100,000 cases (or set max_cases: in it).")]


def _study(path: Path, yes: bool = False):
    from ..study.spec import load_study

    st = load_study(path, yes=yes, progress=progress_wanted(False, False))
    if st.suite is not None:  # what the user must know of the suite's records: clipped factors, remarks
        for warning in st.suite.warnings:
            typer.echo(f"rfbi: warning: {path}: suite: {warning}", err=True)
        for r in st.suite.records:
            if r.record.remark:
                typer.echo(f"rfbi: note: {path}: suite record {r.record.name} (factor {r.factor:.3g}): "
                           f"{r.record.remark}", err=True)
    return st


@app.command(short_help="Check a study file; count its cases and runs.")
def validate(study: Annotated[Path, typer.Argument(metavar="STUDY", help="Study YAML file.")], yes: YesOpt = False) -> None:
    """Check a study without running it: every case's config and every record file it
    reads; print its number of cases.

    \b
    Examples:
      rfbi validate studies/friction.yaml
    """
    from ..study.sweep import plan

    st = _study(study, yes)
    p = plan(st, Path("results") / st.name, progress=progress_wanted(False, False))
    typer.echo(f"{study}: valid; {len(st.cases)} cases x {len(st.spec.configurations)} configurations = "
               f"{p.n_rows} rows, {len(p.tasks)} distinct runs; parameters: {', '.join(st.parameters) or '(none)'}")


@app.command(short_help="Run a parametric study into a results table.")
def sweep(
    study: Annotated[Path, typer.Argument(metavar="STUDY", help="Study YAML file.")],
    out: Annotated[Optional[Path], typer.Option(metavar="DIR", help="Results directory (default: results/<study name>, results/<name>-shard-K-of-N with --shard).")] = None,
    jobs: Annotated[Optional[int], typer.Option("--jobs", "-j", metavar="N", help="Worker processes (default: the machine's cores).")] = None,
    executor: Annotated[str, typer.Option(metavar="NAME", help="process (local pool) or dask.")] = "process",
    scheduler: Annotated[Optional[str], typer.Option(metavar="ADDRESS", help="Dask scheduler address, tcp://HOST:PORT (with --executor dask).")] = None,
    force: Annotated[bool, typer.Option("--force", help="Recompute every case into a clean table (also over another study's table).")] = False,
    dry_run: Annotated[bool, typer.Option("--dry-run", help="List the cases and stop.")] = False,
    quiet: Annotated[bool, typer.Option("--quiet", "-q", help="No progress bar, no check report.")] = False,
    shard: Annotated[Optional[str], typer.Option(metavar="K/N", help="Run only the K-th of N disjoint slices of the runs (K/N, 1-based), balanced by expected cost.")] = None,
    summary_json: Annotated[Optional[Path], typer.Option("--summary-json", metavar="FILE", help="Write a JSON summary (counts, wall time, worst peaks, verdicts).")] = None,
    allow_failures: Annotated[bool, typer.Option("--allow-failures", help="Exit 0 even when cases failed (gates still count).")] = False,
    progress: Annotated[bool, typer.Option("--progress", help="Show the progress bar even off a terminal or under CI.")] = False,
    yes: YesOpt = False,
) -> None:
    """Run a parametric study; its peaks land in a Parquet dataset directory.

    Reruns resume: only cases missing from the table, or failed, run again. The study's
    `checks:` are applied to the table at the end (exit 1 when one fails).

    \b
    Examples:
      rfbi sweep studies/friction.yaml --jobs 2
      rfbi sweep studies/friction.yaml --dry-run
      rfbi sweep studies/friction.yaml --shard 2/4 --summary-json shard-2.json
      rfbi sweep studies/mass_ratio.yaml --executor dask \\
          --scheduler tcp://10.0.0.5:8786
    """
    from ..study.shard import parse_shard
    from ..study.sweep import plan, sweep_study

    from ..paths import check_output_dir, check_output_file
    from ..study.dispatch import check_executor_options

    part = parse_shard(shard) if shard is not None else None
    check_executor_options(executor, jobs, scheduler)
    st = _study(study, yes)
    default = st.name if part is None else f"{st.name}-shard-{part[0]}-of-{part[1]}"
    out_dir = out or Path("results") / default
    if not dry_run:  # every output checked before any work
        check_output_dir(out_dir, "out")
        check_output_file(summary_json, "summary_json")
    label = st.name if part is None else f"{st.name} (shard {part[0]}/{part[1]})"
    if dry_run:
        p = plan(st, out_dir, part)
        params = st.parameters
        typer.echo(f"{len(st.cases)} cases x {len(st.spec.configurations)} configurations = {p.study_rows} rows, "
                   f"{p.study_units} distinct runs")
        in_plan = {r["case_index"] for rows in p.rows.values() for r in rows}
        if part is not None:
            typer.echo(f"shard {part[0]}/{part[1]}: {p.n_rows} rows, {len(p.tasks)} runs, {len(in_plan)} cases")
        for i, case in enumerate(st.cases):
            if i in in_plan:
                typer.echo(f"{i:5d}  " + "  ".join(f"{k}={case[k]}" for k in params))
        return
    summary = sweep_study(st, out_dir, executor=executor, jobs=jobs, scheduler=scheduler, force=force,
                        progress=progress_wanted(progress, quiet), shard=part)
    if summary.changed:
        typer.echo(f"rfbi: {out_dir}: the study changed: {summary.rows_reused} rows reused, {summary.rows_added} added, "
                   f"{summary.rows_dropped} dropped")
    typer.echo(f"{label}: {summary.rows} rows ({summary.units} runs: {summary.ran} ran, {summary.reused} reused, "
               f"{summary.failed} failed) in {summary.wall_time_s:.1f} s -> {out_dir}")
    code = _sweep_checks(st, summary, out_dir, allow_failures=allow_failures, summary_json=summary_json, quiet=quiet)
    if summary.interrupted:
        typer.echo("rfbi: interrupted; the table holds every case finished so far (rerun to resume)", err=True)
    elif summary.lost is not None:
        typer.echo(f"rfbi: error: {summary.lost}; {summary.not_run} runs not run, the table holds every case "
                   "finished so far (rerun to resume)", err=True)
    if code:
        raise typer.Exit(code)


@app.command(short_help="A results table summarised: one peak pivoted.")
def show(
    results: Annotated[Path, typer.Argument(metavar="RESULTS", help="A results directory written by rfbi sweep.")],
    rows: Annotated[Optional[str], typer.Option(metavar="KEY", help="Parameter for the pivot's rows (default: the first swept).")] = None,
    columns: Annotated[Optional[str], typer.Option(metavar="KEY", help="Parameter for the pivot's columns (default: configuration).")] = None,
    value: Annotated[str, typer.Option(metavar="COLUMN", help="The peak to tabulate.")] = "peak_disk_acc_g",
    where: WhereOpt = None,
    stat: Annotated[str, typer.Option(metavar="STAT", help="How the rows of one cell (the other parameters' values, the records) are reduced: max, min, median, mean, or beta, p16, p84, design (lognormal and code statistics, as rfbi stats).")] = "max",
) -> None:
    """Summarise a results table: cases, failures, and a peak pivoted on two parameters.

    Each cell reduces (--stat) the rows of the parameters not in the table; the header
    says which. --where keeps only some rows first.

    \b
    Examples:
      rfbi show results/friction
      rfbi show results/friction --stat median --where isolators.machine.mu=0.1
      rfbi show results/friction --rows building.period \\
          --columns isolators.machine.mu --value peak_slip_machine_m \\
          --where configuration=rotor-rfbi-structure
    """
    from ..study.show import summary_text

    typer.echo(summary_text(results, rows, columns, value, where, stat))


def _sweep_checks(study: Study, summary: SweepSummary, out_dir: Path, *, allow_failures: bool,
                  summary_json: Path | None, quiet: bool) -> int:
    """After ``rfbi sweep``: the study's checks (printed unless ``quiet``), the summary; the exit code."""
    from ..io import write_json
    from ..study.gate_report import report_text
    from ..study.summary import check_sweep, sweep_payload

    checks = check_sweep(study, summary, out_dir, allow_failures=allow_failures)
    if checks.checked and not quiet:
        typer.echo(f"checks of {study.path} on {len(checks.frame)} rows:")
        typer.echo(report_text(checks.outcomes, checks.failed, allow_failures))
    if summary_json is not None:
        write_json(summary_json, sweep_payload(study, summary, checks.frame, checks.outcomes, checks.code))
    return checks.code


@app.command(short_help="Statistics over the records of a suite: mean, median, beta, 16/84 %, max, design value.")
def stats(
    results: Annotated[Path, typer.Argument(metavar="RESULTS", help="A results directory written by rfbi sweep (a study with a suite).")],
    out: Annotated[Optional[Path], typer.Option(metavar="FILE", help="The statistics table, .parquet or .csv (default: RESULTS-stats.parquet beside RESULTS).")] = None,
    value: Annotated[str, typer.Option(metavar="COLUMN", help="The peak printed (the table holds every peak).")] = "peak_disk_acc_g",
    where: WhereOpt = None,
) -> None:
    """Per parameter point and configuration, over the records: mean, lognormal median,
    dispersion beta (std of ln), 16th/84th percentiles, max of every peak column, and the
    design value (the mean with at least 7 records, else the max: EN 1998-1 4.3.3.4.3,
    ASCE 7-10 16.1.4). One row per point and configuration, a column STAT:COLUMN each
    (mean:peak_disk_acc_g), which `rfbi check --max mean:peak_disk_acc_g=0.35` bounds.
    Results with floor spectra also get their statistics over the records (FILE-spectra).

    \b
    Examples:
      rfbi stats results/suite
      rfbi stats results/suite --value peak_slip_machine_m --where configuration=rotor-rfbi-structure
      rfbi stats results/suite --out suite-stats.csv
    """
    from ..paths import check_output_file
    from ..study.select import apply_where, parse_where, require_column
    from ..study.show import stats_text
    from ..study.stats import record_statistics
    from ..study.store import ResultStore
    from ..tables import write_table

    from ..errors import InputError
    from ..study.spectra_table import SPECTRA_DIR

    target = out if out is not None else results.parent / f"{results.name}-stats.parquet"
    check_output_file(target, "out", (".parquet", ".csv"))
    spectra_target = None
    if (results / SPECTRA_DIR).is_dir():  # the floor spectra's statistics beside: FILE-spectra
        spectra_target = target.with_name(f"{target.stem}-spectra{target.suffix}")
        check_output_file(spectra_target, "out", (".parquet", ".csv"))
    store = ResultStore(results)
    frame = store.read()
    meta = store.metadata()
    value = require_column(frame.columns, value, str(results), "value")
    frame = apply_where(frame, parse_where(where), str(results))
    params = list(meta.get("parameters") or [])
    table = record_statistics(frame, params)
    n = sorted(set(table["records"])) if len(table) else [0]
    if "record" not in frame.columns:
        typer.echo(f"rfbi: {results}: no record axis (a study without a suite): statistics of one row each", err=True)
    typer.echo(f"study {meta.get('study_name')}: {len(table)} points x configurations, "
               f"{'/'.join(str(k) for k in n)} record(s) each")
    typer.echo(stats_text(table, value, params))
    write_table(table, target, {"study_name": meta.get("study_name"), "results": str(results),
                                "parameters": [p for p in params if p != "record"], "statistics_of": "record"})
    typer.echo(f"wrote {target}")
    if spectra_target is not None:
        from ..study.spectra_table import read_spectra, spectra_statistics

        try:
            spectra = read_spectra(results, frame)
        except InputError:  # the folder is there, no spectra in it: nothing to write
            return
        if len(spectra):
            write_table(spectra_statistics(spectra), spectra_target,
                        {"study_name": meta.get("study_name"), "results": str(results), "statistics_of": "record"})
            typer.echo(f"wrote {spectra_target} (the floor spectra's statistics over the records)")
