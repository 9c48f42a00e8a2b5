"""A sweep worker's cost per run outside the solver, side by side with another checkout.

    python -m bench.worker_overhead --other DIR [--shard 1/8] [--rounds 3] [--out FILE]

For each checkout and round (this one first, then ``--other``, alternating), a fresh
interpreter does what a sweep's worker does, in process: the study's plan
(``studies/friction.yaml``, the shard's runs, longest expected first as a sweep hands them
out), the worker prepared, then ``run_unit`` on every run in turn with the worker's
caches. Timed by the thread's CPU clock (``time.thread_time``, one BLAS thread): the whole
loop, the solver (``METHODS[...].solve``), the rows' linear stability
(``case.simulate.linear_stability``) and its eigenproblems (``model.eigen.linear_max_real``).
Per run: total, solver, outside the solver (total - solver), of which the stability and
its eigenproblems; the medians over the rounds. The load average is recorded before and
after. Only public functions of ``rfbi_cli`` are used, so the same child runs in both.
"""

from __future__ import annotations

import argparse
import json
import statistics
import subprocess
import sys
from pathlib import Path

from .context import ROOT
from .machine import loadavg
from .side_by_side import child_env

CHILD = r"""
import json, sys, time
root, study_path, shard = sys.argv[1], sys.argv[2], sys.argv[3]
sys.path.insert(0, root)
import rfbi_cli
assert rfbi_cli.__file__.startswith(root), rfbi_cli.__file__
from pathlib import Path
from rfbi_cli import solve
import rfbi_cli.case.simulate as simulate
import rfbi_cli.model.eigen as eigen
from rfbi_cli.study import worker
from rfbi_cli.study.shard import parse_shard, task_costs
from rfbi_cli.study.spec import load_study
from rfbi_cli.study.sweep import plan

p = plan(load_study(study_path), Path("unused"), parse_shard(shard) if shard != "all" else None)
todo = list(p.tasks.values())
cost = task_costs({t.unit_id: t for t in todo})
todo.sort(key=lambda t: -cost[t.unit_id])
t0 = time.thread_time()
worker.prepare_worker()
prepare = time.thread_time() - t0
spent = {"solve": 0.0, "stability": 0.0, "eigenproblems": 0.0}
calls = {"eigenproblems": 0}

def timed(name, fn):
    def wrapper(*a, **k):
        t0 = time.thread_time()
        try:
            return fn(*a, **k)
        finally:
            spent[name] += time.thread_time() - t0
            calls[name] = calls.get(name, 0) + 1
    return wrapper

for cls in solve.METHODS.values():
    cls.solve = timed("solve", cls.solve)
simulate.linear_stability = timed("stability", simulate.linear_stability)
eigen.linear_max_real = timed("eigenproblems", eigen.linear_max_real)
t0 = time.thread_time()
for task in todo:
    row = worker.run_unit(task)
    assert row["status"] == "ok", row
total = time.thread_time() - t0
n = len(todo)
print(json.dumps({"runs": n, "prepare_s": prepare, "total_ms": 1e3 * total / n, "solver_ms": 1e3 * spent["solve"] / n,
                  "outside_ms": 1e3 * (total - spent["solve"]) / n, "stability_ms": 1e3 * spent["stability"] / n,
                  "eigenproblems_ms": 1e3 * spent["eigenproblems"] / n, "eigenproblems": calls["eigenproblems"]}))
"""

FIELDS = ("total_ms", "solver_ms", "outside_ms", "stability_ms", "eigenproblems_ms")


def measure(root: Path, study: str, shard: str) -> dict:
    argv = [sys.executable, "-c", CHILD, str(root), study, shard]
    proc = subprocess.run(argv, cwd=root, env=child_env(), capture_output=True, text=True, check=True)
    return json.loads(proc.stdout.strip().splitlines()[-1])


def side_by_side(other: Path, study: str, shard: str, rounds: int) -> dict:
    out: dict = {"this": str(ROOT), "other": str(other), "study": study, "shard": shard, "rounds": rounds,
                 "loadavg_start": loadavg(), "runs": {"this": [], "other": []}}
    for _ in range(rounds):
        for name, root in (("this", ROOT), ("other", other)):
            out["runs"][name].append(measure(root, study, shard))
    out["loadavg_end"] = loadavg()
    out["median"] = {name: {f: statistics.median(r[f] for r in runs) for f in FIELDS}
                     for name, runs in out["runs"].items()}
    return out


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--other", type=Path, required=True, help="the other checkout")
    ap.add_argument("--study", default="studies/friction.yaml")
    ap.add_argument("--shard", default="1/8", help="K/N, or 'all'")
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--out", type=Path, default=None, help="write the results as JSON here")
    args = ap.parse_args(argv)
    res = side_by_side(args.other.resolve(), args.study, args.shard, args.rounds)
    if args.out:
        args.out.write_text(json.dumps(res, indent=1))
    first = res["runs"]["this"][0]
    print(f"{args.study}, shard {args.shard}: {first['runs']} runs; load average {res['loadavg_start']} -> "
          f"{res['loadavg_end']}; medians of {args.rounds} rounds, ms per run (thread CPU)")
    print("| | other | this |")
    print("|---|---|---|")
    for f in FIELDS:
        print(f"| {f[:-3]} | {res['median']['other'][f]:.2f} | {res['median']['this'][f]:.2f} |")
    print(f"| eigenproblems (count) | {res['runs']['other'][0]['eigenproblems']} | {first['eigenproblems']} |")


if __name__ == "__main__":
    main()
