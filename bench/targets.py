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

    def solve_s(c: dict, method: str) -> float:  # the solve alone where measured (else with its assembly)
        return c[method].get("solve_s", c[method]["fresh_s"])["median"]

    default = [c for c in full if c.get("period") is None]
    if default:  # (issue 12's targets from here on; where one is stricter than issue 11's it replaces it)
        d = solve_s(default[0], "exact")
        add("default full case, exact, the solve (median)", "<= 35 ms", d * 1e3, d <= 0.035, "ms")
    else:
        add("default full case, exact, the solve (median)", "<= 35 ms", None, None, "ms")
    if full:
        worst = max(solve_s(c, "exact") for c in full)
        add("worst full-model case, exact, the solve (median)", "<= 50 ms", worst * 1e3, worst <= 0.050, "ms")
        ratio = min(solve_s(c, "newmark") / solve_s(c, "exact") for c in full)
        add("speed-up over Newmark (worst full-model case)", ">= 60x", ratio, ratio >= 60.0, "x")
    else:
        add("worst full-model case, exact, the solve (median)", "<= 50 ms", None, None, "ms")
        add("speed-up over Newmark (worst full-model case)", ">= 60x", None, None, "x")
    ea = sec.get("exact_accuracy")
    if ea and "runs_over_target" in ea:
        bad = ea["runs_over_target"] + ea["count_mismatches"] + ea["status_mismatches"]
        add("whole friction study vs converged reference", "0 over, 0 miscounted",
            f"{ea['runs_over_target']} over, {ea['count_mismatches']} count mismatches of {ea['runs']} rows", bad == 0)
    else:
        add("whole friction study vs converged reference", "0 over, 0 miscounted", None, None)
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
    cmd = (fr or {}).get("command")
    if cmd:  # the whole command, as a user runs it (issue 12)
        w = cmd["jobs_2_s"]["median"]
        add("rfbi sweep studies/friction.yaml --jobs 2, the command", "<= 15 s", w, w <= 15.0, "s")
    elif fr and "wall_s" in fr:
        add("studies/friction.yaml sweep, --jobs 2", "<= 15 s", fr["wall_s"], fr["wall_s"] <= 15.0, "s")
    else:
        add("studies/friction.yaml sweep, --jobs 2", "<= 15 s", None, None, "s")
    if cmd:
        eff = cmd["efficiency"]
        add("parallel efficiency, friction.yaml command, jobs 1 -> 2", ">= 1.8x", eff, eff >= 1.8, "x")
    else:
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
    add("cost vs rotor DOF count: fitted exponent", "<= 1.5", pe, None if pe is None else pe <= 1.5)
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
