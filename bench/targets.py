"""The issue's targets beside the measured values of the sections."""

from __future__ import annotations

from typing import Any

from .case_set import FULL
from .results import lookup


def targets(sec: dict[str, Any]) -> list[dict[str, Any]]:
    """The issue's targets beside the measured values; met is null when not measured."""
    rows: list[dict[str, Any]] = []

    def add(name: str, target: str, measured: Any, met: bool | None, unit: str = "") -> None:
        rows.append({"target": name, "wanted": target, "measured": measured, "unit": unit, "met": met})

    full = [c for c in lookup(sec, "cases", "cases", default=[]) if c["configuration"] == FULL]
    if full:
        worst = max(c["exact"]["fresh_s"]["median"] for c in full)
        add("full-model case, exact, median (worst case)", "<= 50 ms", worst * 1e3, worst <= 0.050, "ms")
        ratio = min(c["ratio_newmark_over_exact"] for c in full)
        add("speed-up over Newmark (worst full-model case)", ">= 50x", ratio, ratio >= 50.0, "x")
    else:
        add("full-model case, exact, median (worst case)", "<= 50 ms", None, None, "ms")
        add("speed-up over Newmark (worst full-model case)", ">= 50x", None, None, "x")
    acc = lookup(sec, "accuracy", "cases", default=[])
    if acc:
        e = max(c["exact"]["max_rel"] or 0.0 for c in acc)
        n = max(c["newmark"]["max_rel"] or 0.0 for c in acc)
        add("exact peaks vs converged (worst case and channel)", "<= 0.5 %", e * 100, e <= 0.005, "%")
        add("Newmark peaks vs converged (worst case and channel)", "<= 1 %", n * 100, n <= 0.01, "%")
    else:
        add("exact peaks vs converged (worst case and channel)", "<= 0.5 %", None, None, "%")
        add("Newmark peaks vs converged (worst case and channel)", "<= 1 %", None, None, "%")
    fr = sec.get("friction")
    if fr and "wall_s" in fr:
        add("studies/friction.yaml sweep, --jobs 2", "<= 60 s", fr["wall_s"], fr["wall_s"] <= 60.0, "s")
    else:
        add("studies/friction.yaml sweep, --jobs 2", "<= 60 s", None, None, "s")
    eff = lookup(sec, "sweep", "efficiency")
    add("parallel efficiency, jobs 1 -> 2", ">= 1.8x", eff, None if eff is None else eff >= 1.8, "x")
    ec = lookup(sec, "eigen", "compute_s", "median")
    add("eigen --rpm 500:3000, computation", "<= 0.3 s", ec, None if ec is None else ec <= 0.3, "s")
    ew = lookup(sec, "eigen", "command_s", "median")
    add("eigen --rpm 500:3000, whole command", "<= 2 s", ew, None if ew is None else ew <= 2.0, "s")
    rp = lookup(sec, "run_process", "wall_s", "median")
    if rp is not None:  # (issue 12's; listed once measured, so that older results files recompute as they were)
        add("rfbi run (default case, four configurations), whole process", "<= 1.0 s", rp, rp <= 1.0, "s")
    pd_ = lookup(sec, "duration", "fit", "exponent")
    add("cost vs duration: fitted exponent", "<= 1.1 (linear)", pd_, None if pd_ is None else pd_ <= 1.1)
    pe = lookup(sec, "elements", "fit_rotor_dof", "exponent")
    add("cost vs rotor DOF count: fitted exponent", "<= 2 (quadratic)", pe, None if pe is None else pe <= 2.0)
    mw = lookup(sec, "memory_worker", "peak_mb")
    ms = lookup(sec, "memory_sweep", "worker_peak_mb")
    peak = max([m for m in (mw, ms) if m is not None], default=None)
    add("worker peak memory", "<= 300 MB", peak, None if peak is None else peak <= 300.0, "MB")
    flat = lookup(sec, "memory_sweep", "flat")
    g = lookup(sec, "memory_sweep", "dispatcher_growth", "growth_mb")
    gw = lookup(sec, "memory_sweep", "worker_growth", "growth_mb")
    meas = None if g is None else f"dispatcher {g:+.1f} MB, worker {gw:+.1f} MB (10% -> 100%)"
    add("memory flat across a 10,000-case sweep", "flat", meas, flat)
    return rows
