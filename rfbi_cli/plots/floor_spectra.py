"""Floor response spectra of a study (``rfbi plot-spectra``): one panel per configuration and
location, one curve per value of a swept parameter (T_s by default), the input's spectrum
dashed for reference.

With several records per point (a suite, or a swept record), each curve is a statistic
over the records (:func:`~rfbi_cli.study.spectra_table.spectra_statistics`: the mean by
default, or the median) with its 16-84 % band.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
import pandas as pd
from matplotlib.figure import Figure

from ..errors import InputError
from ..study.spectra_table import RECORD_COLUMNS, spectra_statistics
from .common import legend_columns, value_label

#: The largest number of curves per panel before values of the hue are thinned out.
MAX_CURVES = 8
#: Statistics a curve may show.
STATISTICS = ("mean", "median", "max")
#: Panel titles by location (``floor_K`` is titled "floor K").
LOCATION_TITLES = {"floor": "floor N (the machine's)", "mat": "machine mat", "ground": "ground (input)"}


def _title(location: str) -> str:
    if location.startswith("floor_"):
        return f"floor {location[len('floor_'):]}"
    return LOCATION_TITLES.get(location, location)


def _pick(values: Sequence[Any], n: int) -> list[Any]:
    """``n`` values spread evenly over the sorted ``values`` (all when there are few)."""
    values = sorted(values)
    if len(values) <= n:
        return list(values)
    return [values[int(round(i))] for i in np.linspace(0, len(values) - 1, n)]


def floor_spectra_figure(frame: pd.DataFrame, *, parameters: Sequence[str], damping: float | None = None,
                         hue: str | None = None, statistic: str = "mean", locations: Sequence[str] | None = None,
                         logx: bool = True, title: str = "", source: str = "") -> tuple[Figure, list[str]]:
    """The figure, and notes of what was chosen for the user (values fixed, curves thinned).

    ``frame`` is :func:`~rfbi_cli.study.spectra_table.read_spectra`'s; ``parameters`` the
    study's swept parameters. Every parameter other than ``hue`` (and the record's) with
    several values is held at its first (a note says so; ``--where`` chooses).
    """
    if statistic not in STATISTICS:
        raise InputError(f"expected one of {', '.join(STATISTICS)}, got {statistic!r}", param="stat")
    notes: list[str] = []
    zetas = sorted(frame["damping"].unique())
    zeta = zetas[0] if damping is None else min(zetas, key=lambda z: abs(z - damping))
    if damping is not None and abs(zeta - damping) > 1e-9:
        raise InputError(f"expected a damping ratio of the table ({', '.join(f'{z:g}' for z in zetas)}), got "
                         f"{damping:g}", source, param="damping")
    frame = frame[np.isclose(frame["damping"], zeta)]
    stats = spectra_statistics(frame)
    params = [p for p in parameters if p in stats.columns]
    if hue is None:
        hue = next((p for p in params if stats[p].nunique() > 1), None)
    elif hue not in stats.columns:
        raise InputError(f"expected a swept parameter ({', '.join(params) or 'none'}), got {hue!r}", source,
                         param="hue")
    for p in params:
        if p != hue and stats[p].nunique() > 1:
            first = sorted(stats[p].dropna().unique())[0]
            stats = stats[stats[p] == first]
            notes.append(f"{p} = {first:g}" if isinstance(first, float) else f"{p} = {first}")
    hues = [None] if hue is None else _pick(stats[hue].dropna().unique(), MAX_CURVES)
    if hue is not None and len(hues) < stats[hue].nunique():
        notes.append(f"{len(hues)} of {stats[hue].nunique()} values of {hue}")
    stats = stats if hue is None else stats[stats[hue].isin(hues)]
    all_locs = list(dict.fromkeys(stats["location"]))
    locs = [loc for loc in (locations or [loc for loc in all_locs if loc != "ground"] or all_locs)]
    for loc in locs:
        if loc not in all_locs:
            raise InputError(f"expected a location of the table ({', '.join(all_locs)}), got {loc!r}", source,
                             param="location")
    confs = list(dict.fromkeys(stats["configuration"]))
    fig = Figure(figsize=(3.4 * len(locs) + 0.6, 2.7 * len(confs) + 1.2), layout="constrained")
    axes = np.atleast_2d(fig.subplots(len(confs), len(locs), sharex=True, sharey=True, squeeze=False))
    colours = {h: c for h, c in zip(hues, _palette(len(hues)))}
    several = bool((stats["n"] > 1).any())
    col = {"mean": "mean_g", "median": "median_g", "max": "max_g"}[statistic]
    for i, conf in enumerate(confs):
        for j, loc in enumerate(locs):
            ax = axes[i, j]
            for h in hues:
                rows = stats[(stats.configuration == conf) & (stats.location == loc)]
                ground = stats[(stats.configuration == conf) & (stats.location == "ground")]
                if h is not None:
                    rows, ground = rows[rows[hue] == h], ground[ground[hue] == h]
                rows, ground = rows.sort_values("period_s"), ground.sort_values("period_s")
                label = statistic if h is None else value_label(hue, h)
                ax.plot(rows["period_s"], rows[col], color=colours[h], lw=1.4, label=label)
                if several:
                    ax.fill_between(rows["period_s"], rows["p16_g"], rows["p84_g"], color=colours[h], alpha=0.15)
                per_hue = hue in RECORD_COLUMNS  # the input differs per curve only when the record does
                if loc != "ground" and len(ground) and (h == hues[0] or per_hue):
                    ax.plot(ground["period_s"], ground[col], "--", color=colours[h] if per_hue else "k", lw=1.0,
                            label="ground (input)" if h == hues[0] else None)
            if logx:
                ax.set_xscale("log")
            ax.grid(True, which="both", alpha=0.3)
            ax.set_title(f"{conf}: {_title(loc)}", fontsize=8)
            if i == len(confs) - 1:
                ax.set_xlabel("period T [s]")
            if j == 0:
                ax.set_ylabel(f"Sa [g], {zeta:.0%} damping")
    handles, labels = axes[0, 0].get_legend_handles_labels()
    order = sorted(range(len(labels)), key=lambda k: labels[k] == "ground (input)")  # the input last
    handles, labels = [handles[k] for k in order], [labels[k] for k in order]
    if labels:  # below the panels: it never covers a curve or the title
        fig.legend(handles, labels, loc="outside lower center", fontsize=8,
                   ncols=legend_columns(labels, fig.get_figwidth(), 8.0))
    what = f"{statistic} over the records, 16-84 % band" if several else "one record"
    head = f"{title}: floor response spectra ({what})" if title else f"floor response spectra ({what})"
    import textwrap

    # wrapped to the figure's width: a study's long description does not widen the figure
    per_line = max(40, int(fig.get_figwidth() * 72.0 / (0.55 * 9.0)))
    fig.suptitle(textwrap.fill(head + (f" ({'; '.join(notes)})" if notes else ""), per_line), fontsize=9)
    return fig, notes


def _palette(n: int) -> list[Any]:
    from matplotlib import colormaps

    cmap = colormaps["viridis"]
    return [cmap(x) for x in (np.linspace(0.0, 0.9, n) if n > 1 else [0.0])]
