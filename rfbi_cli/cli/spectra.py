"""``rfbi spectra``: input response spectra of a record or a suite, scaled, against a target."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, Optional

import typer

from ..errors import InputError
from .app import app


def _floats(text: str, option: str) -> list[float]:
    try:
        values = [float(p) for p in text.split(",") if p.strip()]
    except ValueError:
        raise InputError(f"expected numbers separated by commas, got {text!r}", option) from None
    if not values:
        raise InputError(f"expected at least one number, got {text!r}", option)
    return values


def _periods(text: str) -> list[float]:
    """``LO:HI:N`` (N log-spaced periods) or a list ``A,B,C``
    (:func:`rfbi_cli.motions.suite_run.parse_periods`, as a study's ``suite.periods``)."""
    from ..motions.suite_run import parse_periods

    try:
        return parse_periods(text)
    except InputError as err:
        raise InputError(err.message, "--periods") from None


@app.command(short_help="Response spectra of a record or a suite, scaled, against a target.")
def spectra(
    suite: Annotated[str, typer.Argument(
        metavar="RECORD|FOLDER|GLOB|LIBRARY", help="A record (alias, library name or file), a folder or glob of PEER .AT2 files, or 'library'.")],
    target: Annotated[Optional[str], typer.Option(
        metavar="SPEC", help="Target spectrum: asce7:sds=G,sd1=G,tl=S[,mce=true], or "
             "ec8:ag=G[,ground=B][,type=1] (also importance=, damping=), gmm:m=M,r=KM,vs30=MS (a ground-motion "
             "model's scenario spectrum; needs pygmm), or a CSV file of T,Sa.")] = None,
    scale: Annotated[str, typer.Option(metavar="RULE", help="Scaling rule: none, pga, sa, lsq or suite.")] = "none",
    periods: Annotated[str, typer.Option(metavar="LO:HI:N|A,B,C", help="Periods: LO:HI:N (log-spaced) or A,B,C [s].")] = "0.01:10:100",
    damping: Annotated[str, typer.Option(metavar="Z[,Z...]", help="Damping ratios, e.g. 0.05 or 0.02,0.05.")] = "0.05",
    period: Annotated[Optional[float], typer.Option(metavar="T", help="The period of --scale sa [s].")] = None,
    period_range: Annotated[Optional[str], typer.Option(
        "--range", metavar="T_LO,T_HI", help="T_LO,T_HI [s] of --scale lsq / suite.")] = None,
    fraction: Annotated[float, typer.Option(
        metavar="F", help="--scale suite: the mean spectrum is not below this fraction of the target "
             "(0.9: ASCE 7-22 16.2.3; 1.0: Chapter 17).")] = 0.9,
    pga: Annotated[Optional[float], typer.Option(metavar="G", help="--scale pga: the target PGA [g] (default: the target's Sa at T=0).")] = None,
    bounds: Annotated[str, typer.Option(metavar="LO,HI", help="Allowed scale factors LO,HI.")] = "0.25,4",
    clip: Annotated[bool, typer.Option("--clip", help="Clip a factor outside --bounds (warned) instead of failing.")] = False,
    out: Annotated[Optional[Path], typer.Option(metavar="FILE", help="Write the tidy table: .csv or .parquet.")] = None,
    plot: Annotated[Optional[Path], typer.Option(metavar="FILE", help="Draw the spectra: .png or .svg.")] = None,
) -> None:
    """Pseudo-acceleration response spectra of a record or a suite (exact for the
    piecewise-linear records), scaled by a rule, with the suite's mean, median and 16/84 %
    and the target.

    \b
    Examples:
      rfbi spectra elcentro-ns
      rfbi spectra library --target asce7:sds=1.0,sd1=0.6,tl=8 --scale lsq
      rfbi spectra 'PEER/*.AT2' --target ec8:ag=0.3,ground=C --scale suite
      rfbi spectra library --scale lsq --range 0.2,3 --out spectra.csv
    """
    from ..motions.scaling import ScalingRule
    from ..motions.suite import load_suite
    from ..motions.suite_spectra import suite_spectra
    from ..motions.targets import parse_target

    lo_hi = _floats(period_range, "--range") if period_range else [None, None]
    if len(lo_hi) != 2:
        raise InputError(f"expected T_LO,T_HI, got {period_range!r}", "--range")
    b = _floats(bounds, "--bounds")
    if len(b) != 2:
        raise InputError(f"expected LO,HI, got {bounds!r}", "--bounds")
    rule = ScalingRule(scale, pga=pga, period=period, t_lo=lo_hi[0], t_hi=lo_hi[1], fraction=fraction,
                       bounds=(b[0], b[1]), clip=clip)
    if out is not None and out.suffix.lower() not in (".csv", ".parquet"):
        raise InputError(f"expected a .csv or .parquet file, got {out.name!r}", "--out")
    if plot is not None and plot.suffix.lower() not in (".png", ".svg"):
        raise InputError(f"expected a .png or .svg file, got {plot.name!r}", "--plot")
    goal = parse_target(target) if target else None
    records = load_suite(suite)
    result = suite_spectra(records, _periods(periods), _floats(damping, "--damping"), goal, rule)
    for warning in result.scaled.warnings:
        typer.echo(f"rfbi: warning: {warning}", err=True)
    _print(result)
    if out is not None:
        import pandas as pd

        from ..tables import write_table

        write_table(pd.DataFrame(result.rows()), out, {"suite": records.name, "scale": scale,
                                                       "target": goal.name if goal else None})
        typer.echo(f"wrote {out}")
    if plot is not None:
        from ..plots.common import save_figure
        from ..plots.spectra import spectra_figure

        save_figure(spectra_figure(result), plot)
        typer.echo(f"wrote {plot}")


def _print(result) -> None:  # noqa: ANN001 - a SuiteSpectra
    """The scale factors, then Sa at a few periods per record, mean and target."""
    import numpy as np

    typer.echo(f"suite {result.suite.name}: {len(result.spectra)} record(s)"
               + (f", target {result.target.name}" if result.target else ""))
    shown = [p for p in (0.0, 0.1, 0.2, 0.5, 1.0, 2.0, 3.0, 5.0)
             if np.any(np.isclose(result.periods, p, rtol=0.02))] or list(result.periods[:8])
    cols = [int(np.argmin(np.abs(result.periods - p))) for p in shown]
    z = result.damping[0]
    head = " ".join(f"{'Sa' + format(result.periods[j], '.3g') + 's':>8}" for j in cols)
    typer.echo(f"{'record':<32} {'factor':>7} {head}   [g, {z:.0%} damping]")
    for record, spectrum, f in zip(result.suite.records, result.spectra, result.scaled.factors):
        flag = "  (!) " + record.remark if record.remark else ""
        typer.echo(f"{record.name:<32} {f:>7.3f} " + " ".join(f"{spectrum.sa[0, j]:>8.3f}" for j in cols) + flag)
    if len(result.spectra) > 1:
        typer.echo(f"{'mean':<32} {'':>7} " + " ".join(f"{result.statistics.mean[0, j]:>8.3f}" for j in cols))
    if result.target_sa is not None:
        typer.echo(f"{'target':<32} {'':>7} " + " ".join(f"{result.target_sa[j]:>8.3f}" for j in cols))
