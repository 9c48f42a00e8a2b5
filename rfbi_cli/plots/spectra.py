"""Input response spectra of a suite against its target: the scaled records, their mean and
16-84 band, the target (``rfbi spectra --plot``)."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
from matplotlib.figure import Figure

from .common import legend_columns

if TYPE_CHECKING:
    from ..motions.suite_spectra import SuiteSpectra


def spectra_figure(result: SuiteSpectra, damping: float | None = None, logx: bool = True) -> Figure:
    """One panel: every scaled record (thin), the mean (thick), the 16-84 % band, the target
    (dashed), at one damping ratio (default the first)."""
    zetas = result.damping
    i = 0 if damping is None else int(np.argmin(np.abs(zetas - damping)))
    t = result.periods
    fig = Figure(figsize=(7.0, 4.5), layout="constrained")
    ax = fig.subplots()
    for record, spectrum, f in zip(result.suite.records, result.spectra, result.scaled.factors):
        ax.plot(t, spectrum.sa[i], lw=0.8, alpha=0.6, label=f"{record.name} (x{f:.3g})")
    st = result.statistics
    if len(result.spectra) > 1:
        ax.fill_between(t, st.p16[i], st.p84[i], color="0.8", alpha=0.6, label="16-84 %")
        ax.plot(t, st.mean[i], color="k", lw=2.0, label="mean")
    if result.target_sa is not None:
        ax.plot(t, result.target_sa, "k--", lw=1.5, label=result.target.name)
    rule = result.rule
    if rule.t_lo is not None and rule.t_hi is not None:
        ax.axvspan(rule.t_lo, rule.t_hi, color="tab:blue", alpha=0.07, label=f"{rule.rule} range")
    if logx:
        ax.set_xscale("log")
    ax.set_xlabel("period T [s]")
    ax.set_ylabel(f"Sa [g], {zetas[i]:.0%} damping")
    ax.grid(True, which="both", alpha=0.3)
    ax.set_title(f"{result.suite.name}: response spectra ({len(result.spectra)} record(s))", fontsize=9)
    handles, labels = ax.get_legend_handles_labels()
    # below the panel: a suite of 11 records' names never covers a spectrum or the target
    fig.legend(handles, labels, loc="outside lower center", fontsize=7,
               ncols=legend_columns(labels, fig.get_figwidth(), 7.0))
    return fig
