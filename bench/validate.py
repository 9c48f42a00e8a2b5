"""Section ``validate``: what checking a large study costs (issue 13: a 1,000 x 1,000 grid
printed nothing for minutes).

A 100 x 100 grid (10,000 cases, 40,000 rows) of ``building.period`` x ``machine.speed_rpm``,
timed in three stages, each in wall time and in CPU time of this process
(``time.process_time``: the machine is shared, and CPU time is what another process's load
does not inflate):

- ``load``: :func:`~rfbi_cli.study.spec.load_study` (the file read, the sweep expanded,
  duplicates refused, the base config validated once, each case's overrides on shared
  sections, the cross-field checks, the gates);
- ``plan``: :func:`~rfbi_cli.study.sweep.plan` (every distinct record parsed, record
  checksums, case and unit ids, tasks and rows), as ``rfbi validate`` does;
- ``setup``: the rest of ``rfbi sweep`` up to its first run dispatched (the directory's
  lock, recovery, the table reconciled, its owner written, the runs ordered by cost),
  timed by an executor that stops at its first task (this stage plans the study again,
  as a sweep does: ``load + setup`` is everything before the first run).

Beside them: the whole ``rfbi validate`` command in a fresh interpreter (imports
included; wall and CPU time of the child), the preparation of the process executor's
workers (the solver's kernels loaded from numba's cache, once per sweep whatever its size,
in a fresh interpreter), and the whole validation of every case (the
former path, timed on 500 cases and scaled), so that the ratio reads side by side.
Target: a 10,000-case study through to its first run (``load + setup``) under 2 s.
"""

from __future__ import annotations

import os
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

from .context import ROOT, Context, log, sub_env
from .timing import summary

#: Cases per side of the grid (10,000 cases), and under --quick.
SIDE, QUICK_SIDE = 100, 50
#: Cases timed on the whole-validation path (then scaled to the study).
WHOLE_SAMPLE = 500


def _study(directory: Path, side: int) -> Path:
    f = directory / "validate.yaml"
    f.write_text(f"name: validate\nsweep:\n  grid:\n"
                 f"    building.period: {{start: 0.1, stop: 10, num: {side}}}\n"
                 f"    machine.speed_rpm: {{start: 500, stop: 3000, num: {side}}}\n")
    return f


class _Dispatched(Exception):
    """Raised by :class:`_StopAtFirst` when the sweep hands out its first run."""


class _StopAtFirst:
    """An executor that records the instant of the first run dispatched, and stops there."""

    def __init__(self, clock: dict[str, float]):
        self.clock = clock

    def run(self, tasks):  # noqa: ANN001, ANN201
        self.clock["wall"], self.clock["cpu"] = time.perf_counter(), time.process_time()
        raise _Dispatched
        yield  # pragma: no cover - a generator

    def close(self) -> None:
        pass


def _setup(st: Any, out: Path) -> tuple[float, float]:
    """Wall and CPU time of ``rfbi sweep`` from a loaded study to its first run dispatched."""
    import rfbi_cli.study.sweep as sweep

    clock: dict[str, float] = {}
    real = sweep.make_executor
    sweep.make_executor = lambda *a, **k: _StopAtFirst(clock)
    try:
        t0, c0 = time.perf_counter(), time.process_time()
        try:
            sweep.sweep_study(st, out, progress=False)
        except _Dispatched:
            pass
    finally:
        sweep.make_executor = real
    return clock["wall"] - t0, clock["cpu"] - c0


def _command(study: Path) -> tuple[float, float]:
    """Wall and CPU time (user + system) of ``python -m rfbi_cli validate STUDY`` in a child."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    subprocess.run([sys.executable, "-m", "rfbi_cli", "validate", str(study)], cwd=ROOT, env=sub_env(), check=True,
                   stdout=subprocess.DEVNULL)
    wall = time.perf_counter() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    return wall, (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)


_PREPARE = ("import time; from rfbi_cli.study.worker import prepare_worker; import rfbi_cli.solve; "
            "c, t = time.process_time(), time.perf_counter(); prepare_worker(); "
            "print(time.perf_counter() - t, time.process_time() - c)")


def _prepare() -> tuple[float, float]:
    """Wall and CPU time of the workers' preparation (the solver's kernels, from numba's
    cache) in a fresh interpreter: what a sweep's process executor does once before its
    first run, whatever the study's size (not in ``setup``, whose executor is a stub)."""
    out = subprocess.run([sys.executable, "-c", _PREPARE], cwd=ROOT, env=sub_env(), check=True, capture_output=True,
                         text=True).stdout.split()
    return float(out[0]), float(out[1])


def section_validate(ctx: Context) -> dict[str, Any]:
    from rfbi_cli.study.spec import load_study
    from rfbi_cli.study.sweep import plan

    side = QUICK_SIDE if ctx.quick else SIDE
    with tempfile.TemporaryDirectory() as tmp:
        f = _study(Path(tmp), side)
        load_study(f)  # warm-up (imports, caches of the records)
        t: dict[str, list[float]] = {k: [] for k in ("load", "plan", "setup", "load_cpu", "plan_cpu", "setup_cpu",
                                                     "command", "command_cpu", "whole", "prepare", "prepare_cpu")}
        for r in range(ctx.repeats):
            t0, c0 = time.perf_counter(), time.process_time()
            st = load_study(f)
            t1, c1 = time.perf_counter(), time.process_time()
            p = plan(st, Path(tmp) / "out")
            t2, c2 = time.perf_counter(), time.process_time()
            t["load"].append(t1 - t0)
            t["plan"].append(t2 - t1)
            t["load_cpu"].append(c1 - c0)
            t["plan_cpu"].append(c2 - c1)
            wall, cpu = _setup(load_study(f), Path(tmp) / f"out-{r}")
            t["setup"].append(wall)
            t["setup_cpu"].append(cpu)
            wall, cpu = _command(f)
            t["command"].append(wall)
            t["command_cpu"].append(cpu)
            wall, cpu = _prepare()
            t["prepare"].append(wall)
            t["prepare_cpu"].append(cpu)
            sample = st.cases[:WHOLE_SAMPLE]
            t3 = time.perf_counter()
            for case in sample:
                st.case_config(case)  # no base: the whole validation of one case
            t["whole"].append((time.perf_counter() - t3) / len(sample) * len(st.cases))
        n = len(st.cases)
    total = [a + b for a, b in zip(t["load"], t["setup"])]
    total_cpu = [a + b for a, b in zip(t["load_cpu"], t["setup_cpu"])]
    s = {k: summary(v) for k, v in t.items()}
    med, med_cpu = summary(total)["median"], summary(total_cpu)["median"]
    log(f"validate: {n} cases, load {s['load']['median']:.2f} s ({s['load_cpu']['median']:.2f} s CPU); plan "
        f"{s['plan']['median']:.2f} s ({s['plan_cpu']['median']:.2f}); sweep set-up with its plan "
        f"{s['setup']['median']:.2f} s ({s['setup_cpu']['median']:.2f}): load + set-up = {med:.2f} s "
        f"({med_cpu:.2f} s CPU); whole command "
        f"{s['command']['median']:.2f} s ({s['command_cpu']['median']:.2f} s CPU); whole validation of every case "
        f"{s['whole']['median']:.2f} s; workers' preparation {s['prepare']['median']:.2f} s "
        f"({s['prepare_cpu']['median']:.2f} s CPU); load average {os.getloadavg()[0]:.1f}")
    return {
        "cases": n, "rows": p.n_rows, "runs": len(p.tasks),
        "load_s": s["load"], "plan_s": s["plan"], "setup_s": s["setup"],
        "load_cpu_s": s["load_cpu"], "plan_cpu_s": s["plan_cpu"], "setup_cpu_s": s["setup_cpu"],
        "validate_s": summary([a + b for a, b in zip(t["load"], t["plan"])]),
        "validate_cpu_s": summary([a + b for a, b in zip(t["load_cpu"], t["plan_cpu"])]),
        "to_first_run_s": summary(total), "to_first_run_cpu_s": summary(total_cpu),
        "command_s": s["command"], "command_cpu_s": s["command_cpu"],
        "whole_validation_s": s["whole"], "prepare_s": s["prepare"], "prepare_cpu_s": s["prepare_cpu"],
        "ratio_whole_over_load": s["whole"]["median"] / s["load"]["median"],
        "per_case_us": med / n * 1e6,
        "target": "a 10,000-case study validated and set up to its first run (load + setup) in under 2 s",
        "met": None if ctx.quick else med < 2.0,
    }
