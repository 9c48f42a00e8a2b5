"""CLI commands for pictures and the paper's reproduction (``rfbi plot``, ``rfbi plot-eigen``,
``rfbi plot-history``, ``rfbi report``). They parse, call one library function, print."""

from __future__ import annotations

import sys
from pathlib import Path
from typing import Annotated, Optional

import typer

from .app import ConfigOpt, SetOpt, app, parse_rpm

OutOpt = Annotated[Optional[Path], typer.Option(metavar="FILE", help="Figure file: .png, .pdf or .svg (default: FILE stem + .png).")]


@app.command(short_help="A peak against a swept parameter (Figures 4-9).")
def plot(
    results: Annotated[Path, typer.Argument(metavar="RESULTS", help="A results directory written by rfbi sweep (or one .parquet file).")],
    x: Annotated[str, typer.Option(metavar="KEY", help="Swept parameter on the horizontal axis.")] = "building.period",
    y: Annotated[str, typer.Option(metavar="COLUMN", help="Peak on the vertical axis (a column of the table).")] = "peak_disk_acc_g",
    hue: Annotated[Optional[str], typer.Option(metavar="KEY", help="Parameter drawn as one curve per value.")] = None,
    facet: Annotated[str, typer.Option(metavar="KEY", help="Parameter drawn as one panel per value ('none': one panel).")] = "configuration",
    reference: Annotated[str, typer.Option(metavar="NAME", help="Configuration drawn dashed in every panel ('none': its own panel).")] = "fixed",
    where: Annotated[
        Optional[list[str]],
        typer.Option("--where", metavar="KEY=VALUE", help="Keep rows with KEY=VALUE[,VALUE...] (repeatable), e.g. building.period=0.2."),
    ] = None,
    logx: Annotated[bool, typer.Option("--logx", help="Logarithmic x axis.")] = False,
    logy: Annotated[bool, typer.Option("--logy", help="Logarithmic y axis.")] = False,
    title: Annotated[Optional[str], typer.Option(metavar="TEXT", help="Figure title (default: the study's name and description).")] = None,
    out: OutOpt = None,
) -> None:
    """Plot a peak against a swept parameter: curves by --hue, one panel per --facet.

    With --facet configuration the 'fixed' configuration is drawn, dashed, in every
    panel for comparison (the paper's Figures 4-9).

    \b
    Examples:
      rfbi plot results/friction --hue isolators.machine.mu --out friction.png
      rfbi plot results/friction --y peak_slip_machine_m \\
          --hue isolators.machine.mu --reference none \\
          --where configuration=rotor-rfbi-structure,rotor-rfbi-structure-rfbi
      rfbi plot results/mass_ratio --x building.total_mass_ratio \\
          --hue isolators.machine.mu --where building.period=1.0 \\
          --logx --out mass.svg
    """
    from ..plots import load_results, results_figure, save_figure
    from ..plots.results import apply_where, parse_where, study_title

    frame, meta = load_results(results)
    filters = parse_where(where)
    frame = apply_where(frame, filters, str(results))
    fig = results_figure(
        frame, x=x, y=y, hue=hue, facet=None if facet == "none" else facet,
        reference=None if reference == "none" else reference, parameters=meta.get("parameters", []),
        title=title or _where_title(study_title(meta, results.name), filters), logx=logx, logy=logy,
        source=str(results),
    )
    path = save_figure(fig, out or Path(f"{results.name or 'results'}-{y}.png"))
    typer.echo(f"wrote {path}")


def _where_title(title: str, filters: dict[str, list[str]]) -> str:
    if not filters:
        return title
    return title + " (" + ", ".join(f"{k} = {','.join(v)}" for k, v in filters.items()) + ")"


@app.command("plot-spectra", short_help="Floor response spectra of a study, per configuration.")
def plot_spectra(
    results: Annotated[Path, typer.Argument(metavar="RESULTS", help="A results directory written by rfbi sweep of a study with spectra:.")],
    damping: Annotated[Optional[float], typer.Option(metavar="ZETA", help="Damping ratio of the curves (default: the table's first).")] = None,
    hue: Annotated[Optional[str], typer.Option(metavar="KEY", help="Parameter drawn as one curve per value (default: the first swept one, e.g. building.period).")] = None,
    location: Annotated[
        Optional[list[str]], typer.Option("--location", metavar="NAME", help="Location(s) drawn, one panel column each (repeatable; default: all but ground).")
    ] = None,
    stat: Annotated[str, typer.Option(metavar="NAME", help="With several records per point: mean, median or max over them (with the 16-84 % band).")] = "mean",
    where: Annotated[
        Optional[list[str]],
        typer.Option("--where", metavar="KEY=VALUE", help="Keep rows with KEY=VALUE[,VALUE...] (repeatable), e.g. configuration=fixed."),
    ] = None,
    title: Annotated[Optional[str], typer.Option(metavar="TEXT", help="Figure title (default: the study's name).")] = None,
    out: OutOpt = None,
) -> None:
    """Floor response spectra: one panel per configuration (rows) and location (columns),
    one curve per value of --hue, the ground input's spectrum dashed for reference.

    Parameters other than --hue with several values are held at their first (the title
    says so; --where chooses). Up to 8 values of --hue are drawn, spread over its range.

    \b
    Examples:
      rfbi plot-spectra results/suite-floor-spectra --out floor-spectra.png
      rfbi plot-spectra results/suite-floor-spectra --where building.period=0.2,1.0 \\
          --where configuration=fixed,rotor-rfbi-structure \\
          --damping 0.02 --out fs.pdf
    """
    from ..plots import save_figure
    from ..plots.floor_spectra import floor_spectra_figure
    from ..plots.results import apply_where, parse_where, study_title
    from ..study.spectra_table import read_spectra
    from ..study.store import ResultStore

    if not results.is_dir():
        from ..errors import InputError

        raise InputError("no such results directory", str(results))
    store = ResultStore(results)
    meta = store.metadata()
    frame = apply_where(read_spectra(results), parse_where(where), str(results))
    fig, notes = floor_spectra_figure(frame, parameters=meta.get("parameters", []), damping=damping, hue=hue,
                                      statistic=stat, locations=location, title=title or study_title(meta, results.name),
                                      source=str(results))
    path = save_figure(fig, out or Path(f"{results.name or 'results'}-floor-spectra.png"))
    for note in notes:
        typer.echo(f"note: {note} (choose with --where or --hue)")
    typer.echo(f"wrote {path}")


@app.command("plot-eigen", short_help="Campbell diagrams and stability (Figure 10).")
def plot_eigen(
    tables: Annotated[list[Path], typer.Argument(metavar="TABLE...", help="Mode table(s) written by rfbi eigen --out (.parquet or .csv).")],
    max_hz: Annotated[Optional[float], typer.Option(metavar="HZ", help="Top of the frequency axes [Hz] (default 1.25 x the top 1X).")] = None,
    title: Annotated[Optional[str], typer.Option(metavar="TEXT", help="Figure title.")] = None,
    out: OutOpt = None,
) -> None:
    """Campbell diagrams and the stability plot (the paper's Figure 10), one or several configurations.

    \b
    Examples:
      rfbi eigen --rpm 500:3000 --out rotor.parquet
      rfbi plot-eigen rotor.parquet
      rfbi plot-eigen fixed.parquet rotor-rfbi-structure.parquet --out eigen.svg
    """
    from ..plots import eigen_figure, load_eigen, save_figure

    fig = eigen_figure(load_eigen(tables), max_hz=max_hz, title=title)
    path = save_figure(fig, out or tables[0].with_suffix(".png"))
    typer.echo(f"wrote {path}")


@app.command("plot-modes", short_help="Mode shapes: the shaft's deflection at a speed.")
def plot_modes(
    rpm: Annotated[Optional[float], typer.Option(metavar="RPM", help="Spin speed [rpm] (default: machine.speed_rpm).")] = None,
    config: ConfigOpt = None,
    set_: SetOpt = None,
    configuration: Annotated[str, typer.Option(metavar="NAME", help="Model: 'rotor' (rigid base) or a coupled configuration.")] = "rotor",
    modes: Annotated[int, typer.Option(min=1, metavar="N", help="The lowest N whirling modes.")] = 6,
    table: Annotated[Optional[Path], typer.Option(metavar="FILE", help="Also write the shapes as a table (.parquet or .csv).")] = None,
    title: Annotated[Optional[str], typer.Option(metavar="TEXT", help="Figure title.")] = None,
    out: Annotated[Path, typer.Option(metavar="FILE", help="Figure file: .png, .pdf or .svg.")] = Path("modes.png"),
) -> None:
    """Mode shapes: the shaft's x and y deflection along its length in its lowest modes.

    \b
    Examples:
      rfbi plot-modes
      rfbi plot-modes --rpm 2300 --modes 4 --out modes-2300.pdf
      rfbi plot-modes --configuration rotor-rfbi-structure --table shapes.csv
    """
    from ..case.eigen_analysis import mode_shapes
    from ..config import load_config
    from ..plots import mode_shapes_figure, save_figure

    cfg = load_config(config or [], set_ or [])
    frame = mode_shapes(cfg, cfg.machine.speed_rpm if rpm is None else rpm, configuration, modes)
    if table is not None:
        from ..tables import write_table

        write_table(frame, table, {"configuration": configuration, "rpm": float(frame["rpm"].iloc[0])})
    path = save_figure(mode_shapes_figure(frame, title), out)
    typer.echo(f"wrote {path}")


@app.command("plot-history", short_help="Time histories of a run (Figure 11).")
def plot_history(
    histories: Annotated[list[Path], typer.Argument(metavar="TABLE...", help="History table(s) written by rfbi run --history.")],
    configuration: Annotated[
        Optional[list[str]], typer.Option("--configuration", metavar="NAME", help="Configuration(s) to plot (repeatable; default: all).")
    ] = None,
    title: Annotated[Optional[str], typer.Option(metavar="TEXT", help="Figure title.")] = None,
    out: OutOpt = None,
) -> None:
    """Disk acceleration, slips and isolator phases against time (the paper's Figure 11).

    \b
    Examples:
      rfbi run --set machine.speed_rpm=2300 --history h.parquet
      rfbi plot-history h.parquet
      rfbi plot-history h.parquet --configuration fixed \\
          --configuration rotor-rfbi-structure --out h.svg
    """
    from ..plots import history_figure, load_history, save_figure

    fig = history_figure(load_history(histories, configuration), title=title)
    path = save_figure(fig, out or histories[0].with_suffix(".png"))
    typer.echo(f"wrote {path}")


@app.command(short_help="The paper reproduced: studies, figures, findings.")
def report(
    studies: Annotated[Path, typer.Argument(metavar="STUDIES", help="Directory of study files (studies/), or one study file.")],
    out: Annotated[Path, typer.Option(metavar="DIR", help="Report directory: index.md, index.html and the figures.")] = Path("report"),
    results: Annotated[
        Optional[Path], typer.Option(metavar="DIR", help="Where the studies' tables go, one directory per study (default results/report).")
    ] = None,
    jobs: Annotated[Optional[int], typer.Option("--jobs", "-j", metavar="N", help="Worker processes (default: the machine's cores).")] = None,
    executor: Annotated[str, typer.Option(metavar="NAME", help="process (local pool) or dask.")] = "process",
    scheduler: Annotated[Optional[str], typer.Option(metavar="ADDRESS", help="Dask scheduler address (with --executor dask).")] = None,
    rpm: Annotated[str, typer.Option(metavar="RPM", help="Speeds of the eigen analysis: START:STOP[:STEP] [rpm].")] = "500:3000",
    force: Annotated[bool, typer.Option("--force", help="Rerun every case, even those already in the tables.")] = False,
    quiet: Annotated[bool, typer.Option("--quiet", "-q", help="No progress bars.")] = False,
) -> None:
    """Run (or resume) every study and the eigen analysis; write the paper's reproduction.

    Writes OUT/index.md and OUT/index.html with every figure, the key tables, the run's
    metadata and "The paper's findings": each claim of the paper beside what this tool
    computes, with a verdict (agrees / partly / disagrees) computed from the results.

    \b
    Examples:
      rfbi report studies/ --out docs/paper-reproduction/ --jobs 2
      rfbi report studies/ --out report/ --results results/report
    """
    from ..report import build_report

    show_bar = not quiet and sys.stderr.isatty()
    result = build_report(studies, out, results_dir=results or Path("results") / "report", jobs=jobs,
                          executor=executor, scheduler=scheduler, rpm=parse_rpm(rpm), force=force,
                          progress=show_bar, log=None if quiet else lambda m: typer.echo(m, err=True))
    if result.interrupted:
        typer.echo("rfbi: interrupted; the tables keep every finished case (rerun to resume)", err=True)
        raise typer.Exit(130)
    for s in result.sweeps:
        w = s.sweep
        typer.echo(f"{s.name}: {w.rows} rows ({w.ran} ran, {w.reused} reused, {w.failed} failed) "
                   f"in {w.wall_time_s:.1f} s -> {s.out_dir}")
    counts = result.verdict_counts()
    typer.echo("findings: " + ", ".join(f"{n} {v}" for v, n in counts.items()))
    typer.echo(f"wrote {result.markdown}, {result.html} and {len(result.figures)} figures")
