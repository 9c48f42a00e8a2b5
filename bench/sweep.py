"""Section ``sweep``: sweep throughput at --jobs 1 and 2, the parallel efficiency, and the machine's own."""

from __future__ import annotations

import shutil
import statistics
import tempfile
import time
from pathlib import Path
from typing import Any

import numpy as np

from .context import Context, log
from .studies import command_walls, sweep_once, write_study
from .timing import paired_ratio, summary


ALL_CONFS = "[fixed, rotor-structure-rfbi, rotor-rfbi-structure, rotor-rfbi-structure-rfbi]"


def throughput_study(directory: Path, quick: bool) -> Path:
    """studies/friction.yaml restricted to T_s in {0.2, 1.0}: 10 cases, 40 rows, 32 runs.

    Under --quick: T_s in {0.2, 0.6, 1.0} and mu in {0.01, 0.20}: 6 cases, 24 rows, 21 runs.
    """
    mus = "[0.01, 0.20]" if quick else "[0.01, 0.05, 0.10, 0.15, 0.20]"
    periods = "[0.2, 0.6, 1.0]" if quick else "[0.2, 1.0]"
    grid = (f"    - building.period: {periods}\n"
            f"    - zip:\n        isolators.machine.mu: {mus}\n        isolators.building.mu: {mus}\n")
    return write_study(directory / "throughput.yaml", "throughput", grid, ALL_CONFS)


def _lapack_loop(_: int) -> float:
    """A fixed compute-bound load (60 eigen decompositions of a 130x130 matrix, one BLAS thread)."""
    from rfbi_cli.threads import one_blas_thread
    import scipy.linalg as sla

    a = np.random.default_rng(0).standard_normal((130, 130))
    with one_blas_thread():
        t0 = time.perf_counter()
        for _ in range(60):
            sla.eig(a, check_finite=False)
        return time.perf_counter() - t0


def machine_efficiency(repeats: int) -> dict[str, Any]:
    """What two cores give on pure computation: the same load alone and in two processes at once.

    ``2 t_alone / max(t_together)`` is the most a 2-job sweep can reach on this machine
    (cores that share a host's resources run slower when both are busy)."""
    import multiprocessing as mp

    ctx = mp.get_context("fork" if "fork" in mp.get_all_start_methods() else "spawn")
    alone, together = [], []
    with ctx.Pool(2) as pool:
        pool.map(_lapack_loop, range(2))  # warm-up
        for _ in range(repeats):
            alone.append(pool.apply(_lapack_loop, (0,)))
            together.append(max(pool.map(_lapack_loop, range(2), chunksize=1)))
    a, b = statistics.median(alone), statistics.median(together)
    return {"alone_s": summary(alone), "together_s": summary(together), "efficiency": 2 * a / b}


def command_efficiency(study: Path, tmp: Path, repeats: int) -> dict[str, Any]:
    """``python -m rfbi_cli sweep STUDY --jobs J --quiet`` in fresh interpreters, J = 1 and 2
    interleaved: the whole command's wall (imports, the kernels' load, planning, workers,
    Parquet, the checks) and its efficiency, as a user sees it."""
    walls = command_walls(study, tmp, repeats, "sweep")
    return {"what": "python -m rfbi_cli sweep STUDY --jobs J --quiet, a fresh interpreter and directory each",
            "jobs_1_s": summary(walls[1]), "jobs_2_s": summary(walls[2]),
            "efficiency": statistics.median(walls[1]) / statistics.median(walls[2]),
            "efficiency_per_pair": paired_ratio(walls[1], walls[2])}


def section_sweep(ctx: Context) -> dict[str, Any]:
    """Sweep throughput (runs/s) at --jobs 1 and 2 on a small study, and the parallel efficiency."""
    from rfbi_cli.study.spec import load_study

    tmp = Path(tempfile.mkdtemp(prefix="rfbi-bench-sweep-"))
    try:
        study = load_study(throughput_study(tmp, ctx.quick))
        warm = load_study(write_study(tmp / "warm.yaml", "warm", "    - building.period: [0.3, 0.4]\n",
                                      "[fixed]", "set:\n  excitation.duration: 1.0\n"))
        sweep_once(warm, tmp / "warm", 2)  # warm-up: fork, imports, record cache
        walls: dict[int, list[float]] = {1: [], 2: []}
        summ = {}
        for k in range(ctx.repeats):  # interleaved, so the lead's noise hits both alike
            for jobs in (1, 2):
                log(f"sweep: repeat {k + 1}/{ctx.repeats}, --jobs {jobs}")
                wall, summ[jobs] = sweep_once(study, tmp / f"out-{jobs}", jobs)
                walls[jobs].append(wall)
        runs, rows = summ[1].ran, summ[1].rows
        res: dict[str, Any] = {"what": "sweep_study into a fresh directory each repeat (plan, workers, Parquet "
                                       "included); runs = distinct solver runs (fixed once per T_s)",
                               "study": study.text, "cases": len(study.cases), "rows": rows, "runs": runs,
                               "statuses": summ[1].statuses}
        for jobs in (1, 2):
            st = summary(walls[jobs])
            res[f"jobs_{jobs}"] = {"wall_s": st, "runs_per_s": runs / st["median"],
                                   "rows_per_s": rows / st["median"], "cases_per_s": len(study.cases) / st["median"]}
        res["efficiency"] = res["jobs_2"]["runs_per_s"] / res["jobs_1"]["runs_per_s"]
        res["efficiency_per_pair"] = paired_ratio(walls[1], walls[2])
        res["command"] = command_efficiency(study.path, tmp, ctx.repeats)
        log("sweep: the machine's own 2-core efficiency on a LAPACK loop")
        res["machine"] = machine_efficiency(ctx.repeats)
        return res
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
