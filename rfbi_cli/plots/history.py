"""``rfbi plot-history``: disk acceleration, slips and isolator phases against time
(the paper's Figure 11), one column per run (a configuration of a history file)."""

from __future__ import annotations

import difflib
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
from matplotlib.figure import Figure
from matplotlib.patches import Patch

from ..errors import InputError
from ..model.system import ISOLATOR_NAMES
from ..motions import G
from ..outputs import history_column, history_renamed, subscript
from .common import math, read_table, shared_ylim

#: The history columns drawn (:func:`~rfbi_cli.outputs.history_column`: a channel's name
#: with its unit).
DISK, GROUND = history_column("disk_acc"), history_column("ground_acc_x")
SLIP = {iso: history_column(f"slip_{iso}") for iso in ISOLATOR_NAMES}
#: Columns a history table must have (those ``rfbi run --history`` writes); a table written
#: before the names carried their units (``disk_acc``, ``slip_machine``) is read too.
HISTORY_COLUMNS = ("time_s", DISK, *SLIP.values(), *(f"phase_{iso}" for iso in ISOLATOR_NAMES))
#: Colour of each isolator phase in the phase strip.
PHASE_COLOURS = {"stick": "0.78", "slip+": "tab:red", "slip-": "tab:blue", "free": "tab:orange"}
#: Each isolator site and the name of its slip (the paper's symbol).
ISOLATORS = tuple((iso, math(f"{iso} s_{subscript(iso)}")) for iso in ISOLATOR_NAMES)


@dataclass
class HistoryRun:
    """One configuration's time histories, with the label its column gets."""

    label: str
    configuration: str
    frame: pd.DataFrame


def _label(configuration: str, meta: Mapping[str, Any], path: Path, many_files: bool) -> str:
    speed = ((meta.get("config") or {}).get("machine") or {}).get("speed_rpm")
    if speed is not None:
        return f"{configuration}, {speed:g} rpm"
    return f"{configuration} ({path.stem})" if many_files else configuration


def runs_from_frame(frame: pd.DataFrame, meta: Mapping[str, Any], source: str,
                    configurations: Sequence[str] | None = None, label: str | None = None) -> list[HistoryRun]:
    """The runs of one history table, optionally only ``configurations``.

    Raises
    ------
    InputError
        When columns are missing, or a configuration asked for is not in the table.
    """
    frame = frame.rename(columns=history_renamed(list(frame.columns)))  # (an older table's names)
    missing = [c for c in HISTORY_COLUMNS if c not in frame.columns]
    if missing:
        raise InputError(f"not a history table: it lacks the column(s) {', '.join(missing)} "
                         f"(write one with rfbi run --history FILE.parquet)", source)
    if "configuration" not in frame.columns:
        frame = frame.assign(configuration=meta.get("configuration") or "run")
    have = list(dict.fromkeys(frame["configuration"]))
    wanted = list(configurations) if configurations else have
    runs = []
    for conf in wanted:
        if conf not in have:
            close = difflib.get_close_matches(conf, have, n=1, cutoff=0.4)
            hint = f"; did you mean '{close[0]}'?" if close else f"; it has {', '.join(have)}"
            raise InputError(f"the history has no configuration {conf!r}{hint}", source, param="configuration")
        rows = frame[frame["configuration"] == conf].sort_values("time_s", kind="stable").reset_index(drop=True)
        runs.append(HistoryRun(label or conf, conf, rows))
    return runs


def load_history(paths: Sequence[str | Path], configurations: Sequence[str] | None = None) -> list[HistoryRun]:
    """Read history tables (``.parquet`` or ``.csv``); every configuration that is asked for
    must be in at least one of them."""
    runs: list[HistoryRun] = []
    for p in paths:
        p = Path(p)
        frame, meta = read_table(p, "history table")
        confs = configurations
        if configurations and len(paths) > 1 and "configuration" in frame.columns:
            confs = [c for c in configurations if c in set(frame["configuration"])] or list(configurations)
        for run in runs_from_frame(frame, meta, str(p), confs):
            run.label = _label(run.configuration, meta, p, len(paths) > 1)
            runs.append(run)
    return runs


def _segments(time: np.ndarray, phases: np.ndarray) -> dict[str, list[tuple[float, float]]]:
    """Contiguous spans of each phase, as ``(start, width)`` pairs."""
    out: dict[str, list[tuple[float, float]]] = {}
    if len(time) == 0:
        return out
    edges = np.append(time, time[-1] + (time[-1] - time[-2] if len(time) > 1 else 0.0))
    start = 0
    for i in range(1, len(phases) + 1):
        if i == len(phases) or phases[i] != phases[start]:
            out.setdefault(str(phases[start]), []).append((float(edges[start]), float(edges[i] - edges[start])))
            start = i
    return out


def stop_time(frame: pd.DataFrame, min_tail: int = 3) -> float | None:
    """When a run stopped early: the start of a tail where the disk acceleration holds one
    non-zero value exactly (the written history repeats the last state), else None.

    Examples
    --------
    >>> stop_time(pd.DataFrame({"time_s": [0.0, 1.0, 2.0, 3.0, 4.0], "disk_acc_m_s2": [0.0, 1.0, 5.0, 5.0, 5.0]}))
    2.0
    """
    a = frame[DISK].to_numpy(dtype=float)
    if len(a) < min_tail + 1 or a[-1] == 0.0 or not np.all(a[-min_tail:] == a[-1]):
        return None
    i = len(a) - 1
    while i > 0 and a[i - 1] == a[-1]:
        i -= 1
    return float(frame["time_s"].iloc[i])


def history_figure(runs: Sequence[HistoryRun], title: str | None = None) -> Figure:
    """Three rows (disk acceleration [g], slips [m], phases) by one column per run.

    Returns
    -------
    Figure
        Axes in row-major order: for each row, one per run; the runs of a row share their
        y limits, so that they compare. The phase strip shows each isolator the
        configuration has (grey stick, red slip+, blue slip-, orange free). The legends
        are the figure's, below the axes: they cover no curve.
    """
    if not runs:
        raise InputError("expected at least one history")
    n = len(runs)
    fig = Figure(figsize=(5.2 * n + 0.6, 7.6), layout="constrained")
    axes = fig.subplots(3, n, sharex="col", squeeze=False, height_ratios=[1.0, 0.8, 0.45])
    for j, run in enumerate(runs):
        f = run.frame
        stop = stop_time(f)
        if stop is not None:  # the run ended early: the rest of the written history only repeats it
            f = f[f["time_s"] <= stop]
        t = f["time_s"].to_numpy(dtype=float)
        ax = axes[0, j]
        ax.plot(t, f[DISK].to_numpy(dtype=float) / G, lw=0.7, color="tab:red", label="disk")
        if GROUND in f.columns:
            ax.plot(t, f[GROUND].to_numpy(dtype=float) / G, lw=0.5, color="0.55", alpha=0.8, label="ground")
        ax.set_title(run.label, fontsize=10)
        ax.grid(True, alpha=0.3)
        ax = axes[1, j]
        for iso, name in ISOLATORS:
            if (f[f"phase_{iso}"] != "locked").any():
                ax.plot(t, f[SLIP[iso]].to_numpy(dtype=float), lw=0.9, label=name)
        ax.grid(True, alpha=0.3)
        if not ax.get_legend_handles_labels()[0]:
            ax.text(0.5, 0.5, "no isolator", ha="center", va="center", transform=ax.transAxes, color="0.4")
        _phase_strip(axes[2, j], f)
        axes[2, j].set_xlabel("time [s]")
        if stop is not None:
            for ax in axes[:, j]:
                ax.axvline(stop, color="black", lw=0.9, ls=":")
            axes[0, j].annotate(f"run stopped at {stop:.2f} s", (stop, 0.02), xycoords=("data", "axes fraction"),
                                ha="right", fontsize=8, xytext=(-4, 0), textcoords="offset points")
    axes[0, 0].set_ylabel("absolute acceleration [g]")
    axes[1, 0].set_ylabel("slip [m]")
    axes[2, 0].set_ylabel("phase")
    for row in axes[:2]:
        shared_ylim(row)
    handles: dict[str, Any] = {}
    for ax in axes[:2].ravel():
        for h, lab in zip(*ax.get_legend_handles_labels()):
            handles.setdefault(lab, h)
    phases = [Patch(color=c, label=p) for p, c in PHASE_COLOURS.items()]
    fig.legend(handles=list(handles.values()) + phases, labels=list(handles) + list(PHASE_COLOURS),
               loc="outside lower center", ncols=len(handles) + len(phases), fontsize=8)
    fig.suptitle(title or "time histories", fontsize=11)
    return fig


def _phase_strip(ax, f: pd.DataFrame) -> None:
    t = f["time_s"].to_numpy(dtype=float)
    ticks, names = [], []
    for iso, name in ISOLATORS:
        phases = f[f"phase_{iso}"].astype(str).to_numpy()
        if (phases == "locked").all():
            continue
        y = len(ticks)
        for phase, spans in _segments(t, phases).items():
            if phase in PHASE_COLOURS:
                ax.broken_barh(spans, (y - 0.35, 0.7), color=PHASE_COLOURS[phase])
        ticks.append(y)
        names.append(name)
    ax.set_yticks(ticks, names)
    ax.set_ylim(-0.6, max(len(ticks), 1) - 0.4)
    if not ticks:
        ax.text(0.5, 0.5, "no isolator", ha="center", va="center", transform=ax.transAxes, color="0.4")
