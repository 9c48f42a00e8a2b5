"""Solver cost side by side with another checkout (issue 12: the compiled event path).

    python -m bench.side_by_side --other ../rfbi-base [--rounds 3] [--repeats 7] [--out FILE]

For each case, a fresh interpreter per checkout and round, the two checkouts alternating
round by round (this one first, then ``--other``): the case's config, parts and excitation
built once, one untimed solve (numba's kernels loaded), then ``--repeats`` solves, each on
a freshly assembled system (so that every phase is decomposed again, as in a sweep's
case), timed by the thread's CPU clock (``time.thread_time``) with one BLAS thread. The
figure per checkout is the median over all its rounds' repeats; the ratio, other / this.
The load average is recorded before and after. The same child code runs in both
checkouts (only their public ``rfbi_cli`` API: ``load_config``, ``build_parts``,
``coupled_system``, ``solver_options``, ``METHODS``). Last, Newmark on the bench's worst
full-model case in this checkout, on the same clock: the speed-up of either checkout's
exact solver over it.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
from pathlib import Path

from .context import ROOT
from .machine import loadavg

#: (label, --set overrides, configuration): the default full case, the friction study's
#: run with the most events (T_s 0.1 s, mu 0.05; 487 events) and the bench's worst
#: full-model case (section ``cases``: T_s 0.2 s, mu 0.01), the one the Newmark ratio is
#: taken on.
CASES = [
    ("default full case", [], "rotor-rfbi-structure-rfbi"),
    ("worst friction run (T_s 0.1 s, mu 0.05)",
     ["building.period=0.1", "isolators.machine.mu=0.05", "isolators.building.mu=0.05"], "rotor-rfbi-structure-rfbi"),
    ("bench case T_s 0.2 s, mu 0.01",
     ["building.period=0.2", "isolators.machine.mu=0.01", "isolators.building.mu=0.01"], "rotor-rfbi-structure-rfbi"),
]
#: The case whose Newmark time (this checkout, same clock) gives the speed-up.
NEWMARK_CASE = CASES[2]

CHILD = r"""
import json, sys, time
root, sets, configuration, repeats = sys.argv[1], json.loads(sys.argv[2]), sys.argv[3], int(sys.argv[4])
method = sys.argv[5]
sys.path.insert(0, root)
from rfbi_cli.case.build import build_parts
from rfbi_cli.case.excitation import make_excitation
from rfbi_cli.case.simulate import coupled_system, solver_options
from rfbi_cli.config import load_config
from rfbi_cli.solve import METHODS
from rfbi_cli.units import rpm_to_rad_s
import rfbi_cli
assert rfbi_cli.__file__.startswith(root), rfbi_cli.__file__
cfg = load_config(sets=sets)
parts, exc = build_parts(cfg), make_excitation(cfg, None)
speed = rpm_to_rad_s(cfg.machine.speed_rpm)
def once():
    system = coupled_system(parts, configuration, speed, cfg.solver.rotor_modes)
    t0 = time.thread_time()
    res = METHODS[method](solver_options(cfg)).solve(system, exc)
    return time.thread_time() - t0, res
_, res = once()
times = [once()[0] for _ in range(repeats)]
print(json.dumps({"times": times, "events": res.events, "status": res.status}))
"""


def child_env() -> dict[str, str]:
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    for name in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
        env[name] = "1"
    return env


def measure(root: Path, sets: list[str], configuration: str, repeats: int, method: str = "exact") -> dict:
    argv = [sys.executable, "-c", CHILD, str(root), json.dumps(sets), configuration, str(repeats), method]
    proc = subprocess.run(argv, cwd=root, env=child_env(), capture_output=True, text=True, check=True)
    return json.loads(proc.stdout.strip().splitlines()[-1])


def side_by_side(other: Path, rounds: int, repeats: int) -> dict:
    out = {"this": str(ROOT), "other": str(other), "rounds": rounds, "repeats": repeats,
           "loadavg_start": loadavg(), "cases": []}
    for label, sets, configuration in CASES:
        runs: dict[str, list[float]] = {"this": [], "other": []}
        events = {}
        for _ in range(rounds):
            for name, root in (("this", ROOT), ("other", other)):
                r = measure(root, sets, configuration, repeats)
                runs[name] += r["times"]
                events[name] = (r["events"], r["status"])
        med = {k: statistics.median(v) for k, v in runs.items()}
        out["cases"].append({"case": label, "sets": sets, "configuration": configuration,
                             "this_ms": 1e3 * med["this"], "other_ms": 1e3 * med["other"],
                             "ratio_other_over_this": med["other"] / med["this"], "events": events,
                             "this_s": runs["this"], "other_s": runs["other"]})
    label, sets, configuration = NEWMARK_CASE
    nm = measure(ROOT, sets, configuration, max(3, repeats // 2), "newmark")
    exact = next(c for c in out["cases"] if c["case"] == label)
    out["newmark"] = {"case": label, "newmark_ms": 1e3 * statistics.median(nm["times"]), "events": nm["events"],
                      "newmark_s": nm["times"]}
    out["newmark"]["over_this"] = out["newmark"]["newmark_ms"] / exact["this_ms"]
    out["newmark"]["over_other"] = out["newmark"]["newmark_ms"] / exact["other_ms"]
    out["loadavg_end"] = loadavg()
    return out


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--other", type=Path, required=True, help="the other checkout (e.g. ../rfbi-base, a git worktree of the commit to compare with)")
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--repeats", type=int, default=7)
    ap.add_argument("--out", type=Path, default=None, help="write the results as JSON here")
    args = ap.parse_args(argv)
    res = side_by_side(args.other.resolve(), args.rounds, args.repeats)
    if args.out:
        args.out.write_text(json.dumps(res, indent=1))
    print(f"load average {res['loadavg_start']} -> {res['loadavg_end']}")
    print("| case | other | this | ratio | events (this / other) |")
    print("|---|---|---|---|---|")
    for c in res["cases"]:
        print(f"| {c['case']} | {c['other_ms']:.1f} ms | {c['this_ms']:.1f} ms | {c['ratio_other_over_this']:.2f} | "
              f"{c['events']['this'][0]} / {c['events']['other'][0]} |")
    nm = res["newmark"]
    print(f"Newmark on {nm['case']}: {nm['newmark_ms']:.0f} ms: {nm['over_other']:.1f}x the other, "
          f"{nm['over_this']:.1f}x this")


if __name__ == "__main__":
    main()
