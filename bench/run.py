#!/usr/bin/env python
"""The rfbi benchmark suite (issue 5): speed, accuracy, scaling, eigen and memory, side by side.

    python bench/run.py                      # everything (several minutes), -> bench/results.json
    python bench/run.py --quick              # a couple of minutes: fewer cases, long sections skipped
    python bench/run.py --only cases eigen   # rerun some sections; the others are kept from --out
    python bench/run.py --repeats 7 --out /tmp/results.json

Every figure is a median over ``--repeats`` timed repeats (5 by default) after one
untimed warm-up, timed with ``time.perf_counter``. A per-case repeat times a *fresh*
case: a new coupled system is assembled each time, so the per-phase set-up (state
matrices, their modal forms, the sub-grid factors) is paid again, as in a sweep. This
is a benchmark, not a test: nothing here asserts on a time; each target is reported
as met or not met. See bench/README.md.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path
from typing import Any, Callable

# `python bench/run.py` puts bench/ on the path, where its modules (eigen, sweep, ...) would stand
# for top-level modules of those names: the checkout goes there instead, and bench/ is a package.
_BENCH = Path(__file__).resolve().parent
sys.path[:] = [p for p in sys.path if Path(p or ".").resolve() != _BENCH]
if str(_BENCH.parent) not in sys.path:
    sys.path.insert(0, str(_BENCH.parent))

from bench.accuracy import section_accuracy  # noqa: E402  (bench imports rfbi_cli before numpy)
from bench.cases import section_cases  # noqa: E402
from bench.context import ROOT, Context, log  # noqa: E402
from bench.duration import section_duration  # noqa: E402
from bench.eigen import section_eigen  # noqa: E402
from bench.exact_accuracy import section_exact_accuracy  # noqa: E402
from bench.elements import section_elements  # noqa: E402
from bench.floor_spectra import section_floor_spectra  # noqa: E402
from bench.friction import section_friction  # noqa: E402
from bench.machine import loadavg, machine_info  # noqa: E402
from bench.memory_sweep import section_memory_sweep  # noqa: E402
from bench.memory_worker import section_memory_worker  # noqa: E402
from bench.results import read_results, write_results  # noqa: E402
from bench.rotor_basis import section_rotor_basis  # noqa: E402
from bench.run_process import section_run_process  # noqa: E402
from bench.suite import section_suite  # noqa: E402
from bench.sweep import section_sweep  # noqa: E402
from bench.tables import markdown, table  # noqa: E402
from bench.targets import targets  # noqa: E402
from bench.validate import section_validate  # noqa: E402


#: Section name -> (function, runs under --quick).
SECTIONS: dict[str, tuple[Callable[[Context], dict[str, Any]], bool]] = {
    "cases": (section_cases, True),
    "accuracy": (section_accuracy, True),
    "duration": (section_duration, True),
    "elements": (section_elements, True),
    "sweep": (section_sweep, True),
    "friction": (section_friction, False),
    "rotor_basis": (section_rotor_basis, False),
    "exact_accuracy": (section_exact_accuracy, False),
    "eigen": (section_eigen, True),
    "run_process": (section_run_process, True),
    "memory_worker": (section_memory_worker, True),
    "memory_sweep": (section_memory_sweep, False),
    "validate": (section_validate, True),
    "suite": (section_suite, False),
    "floor_spectra": (section_floor_spectra, True),
}


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter,
                                 epilog="sections: " + ", ".join(SECTIONS))
    ap.add_argument("--quick", action="store_true",
                    help="a couple of minutes: fewer cases, smaller sweep; friction and memory_sweep skipped")
    ap.add_argument("--repeats", type=int, default=5, help="timed repeats per figure (median; default 5)")
    ap.add_argument("--out", type=Path, default=ROOT / "bench" / "results.json", help="results file")
    ap.add_argument("--only", nargs="+", choices=list(SECTIONS), metavar="SECTION",
                    help="run only these sections (even those --quick skips); the others are kept from --out")
    ap.add_argument("--markdown", action="store_true",
                    help="measure nothing: print the README's performance tables from --out")
    args = ap.parse_args(argv)
    if args.markdown:
        print(markdown(read_results(args.out)))
        return 0
    if args.repeats < 1:
        ap.error("--repeats must be at least 1")
    if args.repeats < 5:
        log(f"warning: {args.repeats} repeats; the issue asks for medians of at least 5")

    names = args.only or [n for n, (_, in_quick) in SECTIONS.items() if in_quick or not args.quick]
    results: dict[str, Any] = {}
    if args.only and args.out.exists():
        results = read_results(args.out)
    results.setdefault("sections", {})
    results["machine"] = machine_info()
    results["run"] = {"quick": args.quick, "repeats": args.repeats, "only": args.only,
                      "argv": sys.argv[1:], "started": time.strftime("%Y-%m-%dT%H:%M:%S%z"),
                      "loadavg_start": loadavg()}
    ctx = Context(args.quick, args.repeats, {})
    t_all = time.perf_counter()
    for name in names:
        fn = SECTIONS[name][0]
        log(f"section {name}")
        t0 = time.perf_counter()
        la = loadavg()
        try:
            res = fn(ctx)
        except Exception as err:  # report and go on: one broken section must not lose the others
            import traceback

            traceback.print_exc()
            res = {"error": f"{type(err).__name__}: {err}"}
        res["section"] = {"quick": args.quick, "repeats": args.repeats, "elapsed_s": time.perf_counter() - t0,
                          "measured_at": time.strftime("%Y-%m-%dT%H:%M:%S%z"), "loadavg_start": la,
                          "loadavg_end": loadavg()}
        results["sections"][name] = res
        results["targets"] = targets(results["sections"])
        write_results(args.out, results)  # after each section
    results["run"]["elapsed_s"] = time.perf_counter() - t_all
    results["run"]["loadavg_end"] = loadavg()
    results["targets"] = targets(results["sections"])
    write_results(args.out, results)
    print(table(results))
    print(f"\nwrote {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
