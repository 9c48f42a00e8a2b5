"""Section ``cases``: per-case time of the default integrator (exact) and the Newmark reference."""

from __future__ import annotations

import gc
import time
from typing import Any

from rfbi_cli.case.simulate import coupled_system
from rfbi_cli.solve import METHODS, SolverOptions
from rfbi_cli.threads import one_blas_thread

from .case_set import bench_cases, result_info, solve_fresh
from .context import Context, log
from .timing import summary, timed


def section_cases(ctx: Context) -> dict[str, Any]:
    """Per-case time of the default integrator (exact) and the Newmark reference, fresh and reused."""
    out = []
    with one_blas_thread():
        for case in bench_cases(ctx.quick):
            data = case.prepare()
            row: dict[str, Any] = {"case": case.name, "configuration": case.configuration,
                                   "period": case.period, "mu": case.mu}
            for method in ("exact", "newmark"):
                log(f"cases: {case.name}: {method} ({ctx.repeats} repeats after a warm-up)")
                stats, res = timed(lambda: solve_fresh(data, case.configuration, method, SolverOptions()),
                                   ctx.repeats)
                row[method] = {"fresh_s": stats, "solve_s": solve_only(data, case.configuration, method, ctx.repeats),
                               **result_info(res)}
            # the same system solved again: the per-phase set-up is cached on it
            system = coupled_system(data[2], case.configuration, data[3], data[0].solver.rotor_modes)
            integ = METHODS["exact"](SolverOptions())
            stats, _ = timed(lambda: integ.solve(system, data[1]), ctx.repeats)
            row["exact"]["reused_s"] = stats
            t_assemble, _ = timed(lambda: coupled_system(data[2], case.configuration, data[3], data[0].solver.rotor_modes),
                                  ctx.repeats)
            row["assemble_s"] = t_assemble
            e, n = row["exact"]["fresh_s"]["median"], row["newmark"]["fresh_s"]["median"]
            row["ratio_newmark_over_exact"] = n / e
            row["ratio_newmark_over_exact_solve"] = row["newmark"]["solve_s"]["median"] / row["exact"]["solve_s"]["median"]
            row["ratio_newmark_over_exact_reused"] = n / row["exact"]["reused_s"]["median"]
            log(f"cases: {case.name}: exact {e * 1e3:.1f} ms, newmark {n * 1e3:.1f} ms, ratio {n / e:.1f}")
            out.append(row)
            ctx.peaks[case.name] = {"exact": row["exact"]["peaks"], "newmark": row["newmark"]["peaks"]}
    return {"what": "median wall time of one case, assemble (the default reduced rotor basis, built afresh) + solve "
                    "(fresh system each repeat); solve_s: the solve alone, on a system assembled untimed before "
                    "each repeat; exact.reused_s: the same system solved again",
            "cases": out}


def solve_only(data, configuration: str, method: str, repeats: int) -> dict[str, Any]:
    """The solve alone (wall), each repeat on a system assembled afresh before it (untimed),
    so that every phase is decomposed again as in a sweep's case; one untimed solve first."""
    cfg, exc, parts, omega = data
    times = []
    for k in range(repeats + 1):
        system = coupled_system(parts, configuration, omega, cfg.solver.rotor_modes)
        integ = METHODS[method](SolverOptions())
        gc.collect()
        t0 = time.perf_counter()
        integ.solve(system, exc)
        if k:
            times.append(time.perf_counter() - t0)
    return summary(times)
