"""Section ``rotor_basis``: the reduced rotor basis (``solver.rotor_modes``) against the full model.

Two parts:

- **convergence**: the friction study's runs (studies/friction.yaml; ``fixed`` once per T_s)
  for k in :data:`MODES` and ``full``, every peak of the row compared with the full model's.
  Both at a converged sampling (``solver.substeps`` and ``solver.check_points`` :data:`SUBSTEPS`, where 160 and 640
  agree to 1e-6), so that what is measured is the reduction, not where samples fall on
  the rotor's ringing. On 2 shared cores the runs are shortened to :data:`DURATION` s of
  El Centro, and ``--quick`` takes every other T_s (a subset: say so when quoting it).
- **timing**: the default case's full configuration (20 s, default sampling) per k, a fresh
  system (and basis) each repeat, as a sweep's first case pays it.

A run is within the contract (docs/model.md section 8) when every peak is within 0.05% of
the full model's (a slip within 1e-6 m) and its event count is the same.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from .context import ROOT, Context, log
from .timing import timed

#: The basis sizes compared with the full model.
MODES: tuple[int, ...] = (12, 16, 24, 32)
#: Converged sampling for the comparison (the default, 10, misses crests of the ringing).
SUBSTEPS = 160
#: Seconds of El Centro per run (20 in the study).
DURATION = 10.0
#: The row's peaks compared: (column, absolute floor: an error below it passes).
PEAKS: tuple[tuple[str, float], ...] = (
    ("peak_disk_acc_m_s2", 0.0), ("peak_floor_acc_m_s2", 0.0), ("peak_drift_m", 0.0), ("peak_journal_ratio", 0.0),
    ("peak_slip_machine_m", 1e-6), ("peak_slip_building_m", 1e-6),
)
#: The contract: relative error on a peak.
CONTRACT = 5e-4


def run_errors(full: dict, red: dict) -> dict[str, Any]:
    """One run's errors of ``red`` against ``full`` (two peak rows): the largest relative
    error over :data:`PEAKS`, whether each is within the contract, the event counts."""
    worst, worst_col, ok = 0.0, None, True
    for col, floor in PEAKS:
        a, b = full[col], red[col]
        if a is None or b is None or (isinstance(a, float) and math.isnan(a)):
            continue
        d = abs(b - a)
        rel = d / abs(a) if a else (0.0 if d == 0 else math.inf)
        if d > floor and rel > CONTRACT:
            ok = False
        if rel > worst and d > floor:
            worst, worst_col = rel, col
    same_events = full["events"] == red["events"]
    return {"worst": worst, "column": worst_col, "within": ok and same_events, "same_events": same_events}


def _study_runs(quick: bool):
    """(config, configuration) of every run of the friction study (fixed once per T_s)."""
    from rfbi_cli.study.spec import load_study

    study = load_study(ROOT / "studies" / "friction.yaml")
    periods = sorted({c["building.period"] for c in study.cases})
    keep = set(periods[::2]) if quick else set(periods)
    seen_fixed = set()
    for case, cfg in zip(study.cases, study.configs):
        ts = case["building.period"]
        if ts not in keep:
            continue
        for conf in study.spec.configurations:
            if conf == "fixed":
                if ts in seen_fixed:
                    continue
                seen_fixed.add(ts)
            yield case, cfg, conf


def convergence(quick: bool) -> dict[str, Any]:
    """Peaks of the friction study's runs for each k of :data:`MODES` against ``full``."""
    from rfbi_cli.case.build import build_parts
    from rfbi_cli.case.excitation import make_excitation
    from rfbi_cli.case.simulate import run_case

    exc = None
    per_k: dict[str, list[dict[str, Any]]] = {str(k): [] for k in MODES}
    runs = 0
    for case, cfg0, conf in _study_runs(quick):
        cfg = cfg0.model_copy(deep=True)
        cfg.excitation.duration = DURATION
        cfg.solver.substeps = SUBSTEPS
        cfg.solver.check_points = SUBSTEPS
        if exc is None:
            exc = make_excitation(cfg, ROOT / "studies")
        parts = build_parts(cfg)
        rows = {}
        for k in ("full", *MODES):
            cfg.solver.rotor_modes = k
            rows[str(k)] = run_case(cfg, [conf], excitation=exc, parts=parts)[0].row
        for k in MODES:
            e = run_errors(rows["full"], rows[str(k)])
            e.update(period=case["building.period"], mu=case["isolators.machine.mu"], configuration=conf,
                     events_full=rows["full"]["events"], events=rows[str(k)]["events"])
            per_k[str(k)].append(e)
        runs += 1
        if runs % 20 == 0:
            log(f"rotor_basis: {runs} runs")
    summary = {}
    for k, errs in per_k.items():
        w = np.array([e["worst"] for e in errs])
        worst = max(errs, key=lambda e: e["worst"])
        summary[k] = {"runs": len(errs), "worst": float(w.max()), "p99": float(np.percentile(w, 99)),
                      "median": float(np.median(w)), "within_contract": int(sum(e["within"] for e in errs)),
                      "event_counts_differ": int(sum(not e["same_events"] for e in errs)),
                      "worst_run": worst,
                      "outside": [e for e in errs if not e["within"]][:10]}
        log(f"rotor_basis: k={k}: worst {summary[k]['worst']:.2e}, p99 {summary[k]['p99']:.2e}, "
            f"{summary[k]['within_contract']}/{len(errs)} within 0.05%")
    return {"runs": runs, "duration_s": DURATION, "substeps": SUBSTEPS,
            "subset": "every other T_s" if quick else "all T_s", "modes": summary}


def timing(repeats: int) -> dict[str, Any]:
    """The default case's full configuration per k: a fresh system (and basis) each repeat."""
    from rfbi_cli.case.build import build_parts
    from rfbi_cli.case.excitation import make_excitation
    from rfbi_cli.case.simulate import run_case
    from rfbi_cli.config import load_config

    conf = "rotor-rfbi-structure-rfbi"
    out = {}
    for k in ("full", *MODES):
        cfg = load_config(sets=[f"solver.rotor_modes={k}"])
        exc, parts = make_excitation(cfg), build_parts(cfg)
        stats, res = timed(lambda: run_case(cfg, [conf], excitation=exc, parts=parts)[0], repeats)
        out[str(k)] = {"time_s": stats, "rotor_coordinates": res.system.layout.n_q, "state": 2 * res.system.n,
                       "events": res.row["events"], "peak_disk_acc_g": res.row["peak_disk_acc_g"]}
        log(f"rotor_basis: default {conf}, k={k}: {stats['median'] * 1e3:.1f} ms, state {2 * res.system.n}")
    full = out["full"]["time_s"]["median"]
    for k in MODES:
        out[str(k)]["ratio_full_over_reduced"] = full / out[str(k)]["time_s"]["median"]
    return {"configuration": conf, "per_k": out}


def section_rotor_basis(ctx: Context) -> dict[str, Any]:
    """The reduced rotor basis: convergence against the full model, and the default case's time per k."""
    from rfbi_cli.threads import one_blas_thread

    with one_blas_thread():
        t = timing(ctx.repeats)
        c = convergence(ctx.quick)
    return {"what": "solver.rotor_modes k vs full: peaks of the friction study's runs at converged sampling "
                    f"({SUBSTEPS} substeps, {DURATION:g} s), worst and p99 relative error, runs within 0.05% "
                    "with the same event count; the default full case's time per k (fresh system each repeat)",
            "timing": t, "convergence": c}
