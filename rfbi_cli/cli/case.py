"""``rfbi eigen`` and ``rfbi run``: one case, its eigenvalues or its time response."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, Optional

import typer

from .. import __version__
from ..errors import InputError
from .app import ConfigOpt, SetOpt, app, parse_rpm

#: The models ``rfbi eigen --configuration`` accepts (kept equal to the registry by a test:
#: this module does not load the library to build its help).
EIGEN_CONFIGURATION_NAMES: tuple[str, ...] = (
    "rotor", "fixed", "rotor-structure-rfbi", "rotor-rfbi-structure", "rotor-rfbi-structure-rfbi")
_EIGEN_CONFIGURATIONS_HELP = ("Model to analyse: 'rotor' (the rotor on a rigid base) or a coupled configuration: "
                              + ", ".join(EIGEN_CONFIGURATION_NAMES[1:]) + ".")
#: The integrators of ``rfbi run --method`` (equal to config.schema.SOLVER_METHODS, by a test).
METHOD_NAMES: tuple[str, ...] = ("exact", "newmark")
#: The file kinds a table is written as.
TABLE_SUFFIXES = (".parquet", ".csv")


def _check_method(method: str) -> None:
    """``--method``: one of :data:`METHOD_NAMES`, else bad input naming the option."""
    if method not in METHOD_NAMES:
        raise InputError(f"expected one of {', '.join(METHOD_NAMES)}, got {method!r}", param="method")


@app.command(short_help="Eigenvalues, Campbell data, threshold speed.")
def eigen(
    rpm: Annotated[str, typer.Option(metavar="RPM", help="Speeds: START:STOP[:STEP] (step 50) or a list A,B,C [rpm].")] = "500:3000",
    config: ConfigOpt = None,
    set_: SetOpt = None,
    configuration: Annotated[str, typer.Option(metavar="NAME", help=_EIGEN_CONFIGURATIONS_HELP)] = "rotor",
    modes: Annotated[Optional[int], typer.Option(min=1, metavar="K", help="Keep the lowest K modes per speed (default: all).")] = None,
    out: Annotated[Optional[Path], typer.Option(metavar="FILE", help="Write the mode table (.parquet or .csv).")] = None,
    campbell: Annotated[Optional[Path], typer.Option(metavar="FILE", help="Write the Campbell table, one column per mode (.parquet or .csv).")] = None,
    show: Annotated[int, typer.Option(metavar="N", help="Modes per speed to print.")] = 6,
    quiet: Annotated[bool, typer.Option("--quiet", "-q", help="Print only the threshold summary.")] = False,
    summary_json: Annotated[Optional[Path], typer.Option("--summary-json", metavar="FILE", help="Write a JSON summary (threshold speed and status) for CI.")] = None,
    jobs: Annotated[Optional[int], typer.Option("--jobs", "-j", min=1, metavar="N", help="Threads (default: every core; the results do not depend on it).")] = None,
    linearisation: Annotated[str, typer.Option(metavar="MODE", help="How a coupled configuration's isolators are linearised: stick, slide+ (the paper's, sgn = +1), slide- or free (no friction).")] = "slide+",
) -> None:
    """Eigenvalues, whirl, Campbell data and the threshold speed of instability.

    \b
    Examples:
      rfbi eigen --rpm 500:3000
      rfbi eigen --rpm 500:3000:25 --out modes.parquet --campbell campbell.csv
      rfbi eigen --rpm 880,1200,2300 \\
          --set machine.bearing_stiffness_scale=0.01
      rfbi eigen --rpm 500:3000 --configuration rotor-rfbi-structure
      rfbi eigen --rpm 500:3000 --quiet --summary-json eigen.json
      rfbi eigen --rpm 1500:2500 --configuration rotor-rfbi-structure \\
          --linearisation stick
    """
    import time

    from ..config import load_config
    from ..case.eigen_analysis import run_eigen

    from ..paths import check_output_file

    t0 = time.perf_counter()
    cfg = load_config(config or [], set_ or [])
    speeds = parse_rpm(rpm)
    check_output_file(out, "out", TABLE_SUFFIXES)  # before any work: nothing is computed for nothing
    check_output_file(campbell, "campbell", TABLE_SUFFIXES)
    check_output_file(summary_json, "summary_json")
    report = run_eigen(cfg, speeds, configuration, modes, jobs, linearisation)
    if out is not None:
        report.write_modes(out)
    if campbell is not None:
        report.write_campbell(campbell)
    if not quiet:
        typer.echo(report.text(show))
    typer.echo(report.summary())
    if summary_json is not None:
        from ..case.summary import eigen_payload
        from ..io import write_json

        write_json(summary_json, eigen_payload(report, time.perf_counter() - t0))


@app.command(short_help="The threshold speed in the time domain (bisection on boundedness).")
def threshold(
    rpm: Annotated[str, typer.Option(metavar="START:STOP", help="The speed range to bisect, START:STOP [rpm].")] = "1500:2600",
    config: ConfigOpt = None,
    set_: SetOpt = None,
    configuration: Annotated[str, typer.Option(metavar="NAME", help="Configuration to run.")] = "rotor-structure-rfbi",
    tolerance: Annotated[float, typer.Option(min=0.1, metavar="RPM", help="Bisect until the bracket is this narrow [rpm].")] = 10.0,
    tail: Annotated[float, typer.Option(min=0.5, metavar="SECONDS", help="Free decay after the record [s] (zero ground motion).")] = 10.0,
) -> None:
    """The threshold speed in the time domain: bisect on whether a run stays bounded.

    Each run is the case's record followed by a free-decay tail; it is bounded when it ends
    ok and the journals' excursion over the tail's last third is below that of its first
    third. No linearisation of friction is involved (compare `rfbi eigen --linearisation`).

    \b
    Examples:
      rfbi threshold --rpm 1500:2600
      rfbi threshold --configuration rotor-rfbi-structure --tolerance 5 --tail 20
    """
    from ..case.simulate import CONFIGURATIONS
    from ..case.threshold import configs_at, time_threshold
    from ..errors import InputError

    if configuration not in CONFIGURATIONS:
        raise InputError(f"expected one of {', '.join(CONFIGURATIONS)}, got {configuration!r}", param="configuration")
    parts = rpm.split(":")
    try:
        low, high = (float(p) for p in parts)
    except ValueError:
        raise InputError(f"expected START:STOP, got {rpm!r}", "--rpm") from None
    cfg_at = configs_at(config or [], set_ or [])

    def log(t) -> None:
        typer.echo(f"{t.rpm:8.1f} rpm: {'bounded' if t.bounded else 'unbounded'} ({t.status}; tail decay {t.decay:.3g})")

    typer.echo(time_threshold(cfg_at, configuration, low, high, tolerance=tolerance, tail=tail, log=log).summary())


def _spectra_settings(cfg, out: Optional[Path]):
    """The floor spectra ``rfbi run`` computes: the config's ``spectra`` section, or its
    defaults when only ``--spectra FILE`` asks (None: none); ``floor_K`` checked."""
    from ..config.schema import Spectra

    spec = cfg.spectra if cfg.spectra is not None else (Spectra() if out is not None else None)
    if spec is not None:
        from ..case.floor_spectra import check_locations  # (a run without spectra does not import them)

        try:
            check_locations(spec, cfg.building.storeys)
        except InputError as err:
            source, line = cfg.locate("spectra", "locations")
            raise InputError(err.message, source, err.key, line) from None
    return spec


def _case_suite(files: list, option: str | None) -> tuple[Optional[str], bool]:
    """The suite ``rfbi run`` runs: ``--suite`` (``option``) or a case file's ``suite:``
    section, and whether it is a case file's. One source only.

    Raises
    ------
    InputError
        Two sources: a second case file with a ``suite:``, or a case file's and ``--suite``.
    """
    from ..config.loader import read_yaml

    found: Optional[str] = None
    for f in files:
        raw, lines = read_yaml(f)
        if not isinstance(raw, dict) or "suite" not in raw:
            continue
        if found is not None or option is not None:
            other = f"the suite of {found}" if found is not None else "--suite"
            raise InputError(f"one suite per run: this suite: section and {other}", str(f), "suite",
                             lines.get(("suite",)))
        found = str(f)
    return (found, True) if found is not None else (option, False)


def _run_suite(cfg, suite: str, confs: list[str], out: Optional[Path], history: Optional[Path],
               spectra: Optional[Path], in_case: bool = False) -> None:
    """``rfbi run --suite``: the case once per record, the peaks and the statistics
    (:mod:`rfbi_cli.study.suite_case`)."""
    from ..study.suite_case import load_run_suite, run_suite_case

    if history is not None:
        raise InputError("histories over a suite are a study's: run a study with base:, suite: and histories: true "
                         "(docs/ground-motions.md)", param="history")
    spec = _spectra_settings(cfg, spectra)
    stats_path = None
    if spectra is not None:
        from ..paths import check_output_file

        stats_path = spectra.with_name(f"{spectra.stem}-stats{spectra.suffix}")
        check_output_file(stats_path, "spectra", TABLE_SUFFIXES)
    scaled, base_dir = load_run_suite(suite, cfg, in_case=in_case)
    for warning in scaled.warnings:
        typer.echo(f"rfbi: warning: {warning}", err=True)
    typer.echo(f"{cfg.machine.speed_rpm:g} rpm; T_s = {cfg.building.period:g} s; method {cfg.solver.method}; "
               f"window from {cfg.excitation.start:g} s of the records, " + (f"{cfg.excitation.duration:g} s" if cfg.excitation.duration else "to the end")
               + ("; times from the window's start" if cfg.excitation.start else ""))

    def log(i: int, n: int, name: str) -> None:
        typer.echo(f"record {i + 1}/{n}: {name}", err=True)

    result = run_suite_case(cfg, scaled, base_dir, confs, log, spectra=spec)
    typer.echo(result.text())
    if spec is not None:
        typer.echo("")
        typer.echo(result.spectra_text())
        if spectra is not None:
            from ..tables import write_table

            meta = {"package_version": __version__, "suite": scaled.metadata(), "spectra": spec.model_dump(mode="json")}
            write_table(result.spectra_frame(), spectra, meta)
            write_table(result.spectra_statistics(), stats_path, meta)
            typer.echo(f"wrote {spectra} and {stats_path}")
    if out is not None:
        from ..io import PUBLIC, write_json

        write_json(out, result.payload(cfg), mode=PUBLIC, newline=False)
    if result.failed:
        raise typer.Exit(1)


@app.command(short_help="One case: its time response and peaks.")
def run(
    case: Annotated[Optional[Path], typer.Argument(metavar="CASE", help="Case YAML (a config); more with --config.")] = None,
    config: ConfigOpt = None,
    set_: SetOpt = None,
    configuration: Annotated[
        Optional[list[str]],
        typer.Option("--configuration", metavar="NAME", help="Configuration(s) to run (repeatable; default: all four)."),
    ] = None,
    method: Annotated[Optional[str], typer.Option(metavar="METHOD", help="Integrator: exact (default) or newmark.")] = None,
    out: Annotated[Optional[Path], typer.Option(metavar="FILE", help="Write the peaks as JSON.")] = None,
    history: Annotated[Optional[Path], typer.Option(metavar="FILE", help="Write time histories (.parquet or .csv).")] = None,
    output_dt: Annotated[Optional[float], typer.Option(metavar="SECONDS", help="Step of the written histories [s] (solver.output_dt).")] = None,
    spectra: Annotated[Optional[Path], typer.Option(metavar="FILE", help="Write floor response spectra (.parquet or .csv; settings: the config's spectra section, or its defaults).")] = None,
    suite: Annotated[Optional[str], typer.Option(metavar="FILE|RECORDS", help="Run the case once per record of a suite: a YAML file with a study's suite: section (records, scale, target...), or records as rfbi spectra takes them (library, a folder or glob of .AT2 files; unscaled). A case file may hold the suite: section instead. Prints each record's peaks and the statistics over the records.")] = None,
) -> None:
    """Run one case: the seismic time response and its peaks (docs/model.md section 7).

    \b
    Examples:
      rfbi run
      rfbi run configs/paper.yaml --configuration fixed \\
          --configuration rotor-rfbi-structure
      rfbi run --set isolators.machine.mu=0.05 --set building.period=0.5 \\
          --out peaks.json
      rfbi run --set machine.speed_rpm=2300 --history history.parquet
      rfbi run --set spectra.damping=[0.02,0.05] --spectra floors.csv
      rfbi run case.yaml --suite my-suite.yaml --out suite-peaks.json
      rfbi run --suite library --configuration rotor-rfbi-structure
      rfbi run case-with-a-suite-section.yaml
    """
    from ..config import load_config
    from ..case.excitation import make_excitation
    from ..case.simulate import format_peaks, history_frame, run_case
    from ..model.system import CONFIGURATIONS

    files = ([case] if case else []) + list(config or [])
    sets = list(set_ or [])
    if method is not None:
        _check_method(method)
        sets.append(f"solver.method={method}")
    if output_dt is not None:
        sets.append(f"solver.output_dt={output_dt}")
    from ..paths import check_output_file

    suite, in_case = _case_suite(files, suite)  # --suite, or a case file's suite: section
    cfg = load_config(files, sets, sections=("suite",) if in_case else ())
    check_output_file(out, "out")  # before any work: nothing is computed for nothing
    check_output_file(history, "history", TABLE_SUFFIXES)
    check_output_file(spectra, "spectra", TABLE_SUFFIXES)
    confs = configuration or list(CONFIGURATIONS)
    if suite is not None:
        _run_suite(cfg, suite, confs, out, history, spectra, in_case)
        return
    spec = _spectra_settings(cfg, spectra)
    base_dir = case.parent if case else None
    exc = make_excitation(cfg, base_dir)
    cases = run_case(cfg, confs, history=history is not None or spec is not None, excitation=exc, base_dir=base_dir,
                     stability_beside=True)
    start = cfg.excitation.start  # (times are the window's: stated when it is not the record's start)
    window = f"{exc.duration:g} s" + (f" from {start:g} s of the records (times from the window's start)" if start else "")
    typer.echo(f"excitation: {exc.name}, {window}; {cfg.machine.speed_rpm:g} rpm; "
               f"T_s = {cfg.building.period:g} s; method {cfg.solver.method}")
    typer.echo(format_peaks(cases, exc))
    if spec is not None:
        from ..case.floor_spectra import floor_spectra, format_spectra, spectra_frame

        runs = [(c.configuration, floor_spectra(c.result.history, exc, spec)) for c in cases if c.row["status"] == "ok"]
        typer.echo(format_spectra(runs))
        if spectra is not None:
            from ..tables import write_table

            write_table(spectra_frame(runs), spectra, {"package_version": __version__, "excitation": exc.name,
                                                       "spectra": spec.model_dump(mode="json")})
    if out is not None:
        from ..case.summary import run_payload
        from ..io import PUBLIC, write_json

        write_json(out, run_payload(cfg, exc, cases), mode=PUBLIC, newline=False)
    if history is not None:
        from ..tables import write_table

        frame = history_frame(cases, exc, cfg.solver.output_dt)
        write_table(frame, history, {"package_version": __version__, "excitation": exc.name,
                                     "config": cfg.model_dump(mode="json")})
    if any(c.row["status"] == "failed" for c in cases):
        raise typer.Exit(1)
