"""Section ``run_process``: ``rfbi run`` (the default case, four configurations) as a whole
process, and where its time goes (issue 12: <= 1.0 s)."""

from __future__ import annotations

import json
import resource
import subprocess
import sys
import time
from typing import Any

from .context import ROOT, Context, log, sub_env
from .timing import summary

#: A fresh interpreter doing what ``rfbi run`` does, in steps, each timed (wall and CPU): the
#: imports of the command line, of the solver (scipy.linalg, numba) and of the case modules,
#: the compiled kernels loaded from numba's cache, the config and the excitation, the run.
SPLIT = r"""
import json, time
t0, c0 = time.perf_counter(), time.process_time()
marks = []
def mark(what):
    marks.append([what, time.perf_counter() - t0, time.process_time() - c0])
import rfbi_cli.cli.app, rfbi_cli.cli
mark("imports: command line (typer, numpy)")
import rfbi_cli.config, rfbi_cli.case.excitation, rfbi_cli.case.simulate
mark("imports: config, case, solver (pydantic, scipy.linalg, numba)")
from rfbi_cli.solve.kernels import warm_up
warm_up()
mark("compiled kernels loaded (numba cache)")
from rfbi_cli.config import load_config
from rfbi_cli.case.excitation import make_excitation
cfg = load_config()
exc = make_excitation(cfg, None)
mark("config and excitation")
from rfbi_cli.case.simulate import run_case
run_case(cfg, excitation=exc, stability_beside=True)
mark("run_case: four configurations")
print(json.dumps(marks))
"""


def _child(argv: list[str]) -> tuple[float, float, str]:
    """Run ``argv`` from the checkout; (wall [s], the child's user + system CPU [s], stdout)."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    p = subprocess.run(argv, cwd=ROOT, env=sub_env(), capture_output=True, text=True)
    wall = time.perf_counter() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    if p.returncode != 0:
        raise RuntimeError(f"{' '.join(argv)} exited {p.returncode}: {p.stderr.strip()[-500:]}")
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return wall, cpu, p.stdout


def section_run_process(ctx: Context) -> dict[str, Any]:
    """``python -m rfbi_cli run`` in fresh interpreters: wall and CPU (medians), beside
    ``python -c pass``, and the split of a fresh interpreter's steps."""
    cmd = [sys.executable, "-m", "rfbi_cli", "run"]
    log("run_process: rfbi run, python -c pass and the split, interleaved")
    _child(cmd)  # warm-up: numba's cache and the record read once
    runs: dict[str, list[tuple[float, float]]] = {"run": [], "pass": []}
    splits = []
    for k in range(ctx.repeats):
        log(f"run_process: repeat {k + 1}/{ctx.repeats}")
        runs["run"].append(_child(cmd)[:2])
        runs["pass"].append(_child([sys.executable, "-c", "pass"])[:2])
        splits.append(json.loads(_child([sys.executable, "-c", SPLIT])[2]))
    steps = []
    for i, (what, _, _) in enumerate(splits[0]):
        wall = [s[i][1] - (s[i - 1][1] if i else 0.0) for s in splits]
        cpu = [s[i][2] - (s[i - 1][2] if i else 0.0) for s in splits]
        steps.append({"step": what, "wall_s": summary(wall), "cpu_s": summary(cpu)})
    return {"what": "python -m rfbi_cli run (default case, four configurations) in a fresh interpreter: wall "
                    "(perf_counter) and the child's user + system CPU (getrusage); the split: the same steps "
                    "timed inside one fresh interpreter",
            "command": "python -m rfbi_cli run",
            "wall_s": summary([w for w, _ in runs["run"]]), "cpu_s": summary([c for _, c in runs["run"]]),
            "python_start_s": summary([w for w, _ in runs["pass"]]),
            "python_start_cpu_s": summary([c for _, c in runs["pass"]]),
            "split": steps}
