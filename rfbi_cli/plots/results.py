"""``rfbi plot``: any peak against any swept parameter, as the paper's Figures 4-9.

One panel per value of ``facet`` (by default per configuration); one curve per value of
``hue``. A table with a record axis (a study with a suite) gets, per curve, the median over
the records with a band from their 16th to their 84th percentile (lognormal, as ``rfbi
stats``: :mod:`rfbi_cli.study.stats`), unless ``record`` is plotted itself (``--hue record``). With ``facet = configuration`` the reference configuration (``fixed``) gets no
panel of its own: its curve is drawn, dashed, in every panel for comparison.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
from matplotlib import colormaps
from matplotlib.figure import Figure

from ..errors import InputError
from ..study.select import apply_where, format_value as _fmt, ordered as _ordered, parse_where, require_column
from .common import NAMES, axis_label, legend_columns, value_label


def load_results(path: str | Path) -> tuple[pd.DataFrame, dict[str, Any]]:
    """A results table and its metadata: a directory written by ``rfbi sweep``, or one Parquet file.

    Raises
    ------
    InputError
        When there is no table at ``path``.
    """
    from ..study.store import ResultStore
    from ..tables import read_metadata

    path = Path(path)
    if path.is_file():
        if path.suffix.lower() != ".parquet":
            raise InputError("expected a results directory or a .parquet file", str(path))
        try:
            return pd.read_parquet(path), read_metadata(path)
        except Exception as exc:  # pyarrow's errors vary: one line
            raise InputError(f"not a readable Parquet table ({type(exc).__name__})", str(path)) from None
    if not path.exists():
        raise InputError("no such results directory or file", str(path))
    store = ResultStore(path)
    return store.read(), store.metadata()


def study_title(meta: Mapping[str, Any], fallback: str = "results") -> str:
    """``name: description`` of the study a table came from."""
    import yaml

    name = meta.get("study_name") or fallback
    desc = ""
    try:
        desc = (yaml.safe_load(meta.get("study_text") or "") or {}).get("description", "")
    except Exception:  # a hand-made table: no description
        desc = ""
    return f"{name}: {desc}" if desc else str(name)


def _facet_order(frame: pd.DataFrame, facet: str) -> list[Any]:
    if facet == "configuration" and "configuration_index" in frame.columns:
        return list(frame.sort_values("configuration_index", kind="stable")["configuration"].unique())
    return _ordered(frame[facet].dropna().unique())


def _check_single_valued(frame: pd.DataFrame, parameters: Sequence[str], used: set[str], source: str) -> None:
    """Every other parameter must be fixed by the plotted ones (zipped parameters are)."""
    keys = [c for c in used if c is not None and c in frame.columns and not c.startswith("peak")]
    for p in parameters:
        if p in used or p not in frame.columns:
            continue
        varies = frame.groupby(keys, dropna=False)[p].nunique().max() > 1 if keys else frame[p].nunique() > 1
        if varies:
            vals = _ordered(frame[p].dropna().unique())
            shown = ", ".join(_fmt(v) for v in vals[:8]) + (", ..." if len(vals) > 8 else "")
            raise InputError(f"the table also varies {p} ({shown}): pick one with --where {p}=VALUE, "
                             f"or plot it with --hue/--facet", source, param="where")


def _colours(values: Sequence[Any]) -> dict[Any, Any]:
    if values and all(isinstance(v, (int, float, np.number)) for v in values):
        cmap = colormaps["viridis"]
        n = len(values)
        return {v: cmap(0.85 * i / max(n - 1, 1)) for i, v in enumerate(values)}
    cmap = colormaps["tab10"]
    return {v: cmap(i % 10) for i, v in enumerate(values)}


def _curve(rows: pd.DataFrame, x: str, y: str, band: bool = False) -> pd.Series:
    """One value per x: the largest (the peak), or with ``band`` the median over the
    records; NaN rows (failed cases) left out."""
    rows = rows[np.isfinite(rows[y].to_numpy(dtype=float))]
    if band:
        return _band(rows, x, y)["median"]
    return rows.groupby(x, sort=True)[y].max()


def _band(rows: pd.DataFrame, x: str, y: str) -> pd.DataFrame:
    """Per x, the median, 16th and 84th percentiles of ``y`` over the records."""
    from ..study.stats import statistics

    rows = rows[np.isfinite(rows[y].to_numpy(dtype=float))]
    out = {v: {k: st[k] for k in ("median", "p16", "p84")}
           for v, g in rows.groupby(x, sort=True) for st in [statistics(g[y].to_numpy(dtype=float))]}
    return pd.DataFrame.from_dict(out, orient="index", columns=["median", "p16", "p84"])


def results_figure(
    frame: pd.DataFrame,
    *,
    x: str,
    y: str,
    hue: str | None = None,
    facet: str | None = "configuration",
    reference: str | None = "fixed",
    parameters: Sequence[str] | None = None,
    title: str | None = None,
    logx: bool = False,
    logy: bool = False,
    source: str = "results",
) -> Figure:
    """A response spectrum: ``y`` against ``x``, a curve per ``hue``, a panel per ``facet``.

    Parameters
    ----------
    frame : DataFrame
        A results table (one row per case and configuration), already filtered.
    x, y : str
        The swept parameter on the horizontal axis and the peak on the vertical one.
    hue : str, optional
        A second parameter: one curve per value.
    facet : str, optional
        One panel per value (default ``configuration``; None for one panel).
    reference : str, optional
        With ``facet = configuration``: the configuration drawn dashed in every panel
        instead of in its own (default ``fixed``; None to give it a panel).
    parameters : sequence of str, optional
        The table's swept parameters; any other than x, hue and facet must take one
        value (an :class:`InputError` otherwise).
    title : str, optional
        The figure's title (the study).
    logx, logy : bool
        Logarithmic axes.
    source : str
        Names the table in error messages.

    Returns
    -------
    Figure
        One axes per panel, sharing their y axis, and a figure legend.
    """
    x = require_column(frame.columns, x, source, "x", "parameter")
    y = require_column(frame.columns, y, source, "y", "output")
    if hue is not None:
        hue = require_column(frame.columns, hue, source, "hue", "parameter")
    if facet is not None:
        facet = require_column(frame.columns, facet, source, "facet", "parameter")
    if not pd.api.types.is_numeric_dtype(frame[y]) or pd.api.types.is_bool_dtype(frame[y]):
        raise InputError(f"expected a numeric output, got {y!r} ({frame[y].dtype})", source, param="y")
    used = {x, hue, facet}
    params = list(parameters or []) + (["configuration"] if "configuration" in frame.columns else [])
    band = "record" in frame.columns and "record" not in used and frame["record"].nunique() > 1
    if band:  # the records are what a curve's band is taken over
        params = [p for p in params if p != "record"]
    _check_single_valued(frame, params, used, source)
    if frame.empty:
        raise InputError("no rows to plot", source)

    panels: list[Any] = _facet_order(frame, facet) if facet else [None]
    ref_rows = None
    if facet == "configuration" and reference is not None and reference in panels and len(panels) > 1:
        panels = [p for p in panels if p != reference]
        ref_rows = frame[frame[facet] == reference]
    hues: list[Any] = _ordered(frame[hue].dropna().unique()) if hue else [None]
    colours = _colours([h for h in hues if h is not None])
    labels = _hue_labels(frame, y, hue, hues, [p for p in params if p not in used and p != "configuration"])
    if band:
        n_rec = frame["record"].nunique()
        labels = {h: f"{t}: median of {n_rec} records, 16-84 %" for h, t in labels.items()}

    n = len(panels)
    ncols = min(n, 3)
    nrows = -(-n // ncols)
    fig = Figure(figsize=(4.3 * ncols + 1.8, 3.6 * nrows + 0.6), layout="constrained")
    axes = fig.subplots(nrows, ncols, sharex=True, sharey=True, squeeze=False).ravel()
    for ax in axes[n:]:
        ax.remove()
    for ax, panel in zip(axes, panels):
        rows = frame if panel is None else frame[frame[facet] == panel]
        if ref_rows is not None:
            _draw_reference(ax, ref_rows, x, y, hue, hues, colours, reference, labels, band)
        for h in hues:
            sub = rows if h is None else rows[rows[hue] == h]
            curve = _curve(sub, x, y, band)
            if curve.empty:
                continue
            colour = colours.get(h, "tab:blue")
            if band:
                spread = _band(sub, x, y)
                ax.fill_between(spread.index, spread["p16"].to_numpy(), spread["p84"].to_numpy(), color=colour,
                                alpha=0.18, lw=0)
            ax.plot(curve.index, curve.to_numpy(), marker="o", ms=3, lw=1.4, color=colour, label=labels[h])
        _mark_not_ok(ax, rows, x, y)
        if panel is not None:
            ax.set_title(panel if facet == "configuration" else value_label(facet, panel), fontsize=10)
        ax.grid(True, alpha=0.3)
        if logx:
            ax.set_xscale("log")
        if logy:
            ax.set_yscale("log")
    for ax in axes[:n]:
        ax.set_xlabel(axis_label(x))
    for i in range(0, n, ncols):
        axes[i].set_ylabel(axis_label(y))
    handles, labels = _legend_entries(axes[:n])
    if handles:  # below the panels: it never covers a curve or the title, however long the labels
        fig.legend(handles, labels, loc="outside lower center", fontsize=9,
                   ncols=legend_columns(labels, fig.get_figwidth()))
    fig.suptitle(title or y, fontsize=11)
    return fig


def _hue_labels(frame: pd.DataFrame, y: str, hue: str | None, hues: list[Any], others: Sequence[str]) -> dict[Any, str]:
    """Legend text per hue value, naming the parameters zipped with the hue (mu_R = mu_s)."""
    if hue is None:
        return {None: NAMES.get(y, y)}
    zipped = [p for p in others if p in frame.columns and frame[p].nunique() > 1
              and frame.groupby(hue)[p].nunique().max() == 1]
    out = {}
    for h in hues:
        rows = frame[frame[hue] == h]
        out[h] = ", ".join([value_label(hue, h)] + [value_label(p, rows[p].iloc[0]) for p in zipped])
    return out


def _draw_reference(ax, rows: pd.DataFrame, x: str, y: str, hue: str | None, hues: list[Any],
                    colours: dict[Any, Any], reference: str, labels: Mapping[Any, str], band: bool = False) -> None:
    curves = {h: _curve(rows if h is None else rows[rows[hue] == h], x, y, band) for h in hues}
    curves = {h: c for h, c in curves.items() if not c.empty}
    if not curves:
        return
    first = next(iter(curves.values()))
    same = all(c.index.equals(first.index) and np.allclose(c.to_numpy(), first.to_numpy(), rtol=1e-9, equal_nan=True)
               for c in curves.values())
    if same:
        ax.plot(first.index, first.to_numpy(), ls="--", lw=1.4, color="black", label=reference)
        return
    for h, c in curves.items():
        ax.plot(c.index, c.to_numpy(), ls="--", lw=1.1, color=colours.get(h, "black"),
                label=f"{reference}, {labels[h]}")


def _mark_not_ok(ax, rows: pd.DataFrame, x: str, y: str) -> None:
    if "status" not in rows.columns:
        return
    bad = rows[(rows["status"] != "ok") & np.isfinite(rows[y].to_numpy(dtype=float))]
    if len(bad):
        ax.plot(bad[x], bad[y], ls="none", marker="x", ms=7, color="red", label="diverged or failed")


def _legend_entries(axes) -> tuple[list, list[str]]:
    handles, labels, seen = [], [], set()
    for ax in axes:
        for h, lab in zip(*ax.get_legend_handles_labels()):
            if lab not in seen:
                seen.add(lab)
                handles.append(h)
                labels.append(lab)
    return handles, labels
