"""Section ``suite``: the cost of studies/suite.yaml (the friction study over 8 records).

The whole study is 4,992 runs; this section times a measured subset and extrapolates. The
subset is one shard of the study (``--shard 1/N``, :mod:`rfbi_cli.study.shard`: a
cost-balanced slice, so it holds every configuration and record in proportion), swept
with ``--jobs 2`` into an empty directory. The whole study's time is extrapolated by the
expected cost (the shard's share of the study's summed expected cost), and by the count of
runs as a second estimate; both are printed, with the load average of the machine.
"""

from __future__ import annotations

import os
import shutil
import tempfile
import time
from pathlib import Path
from typing import Any

from .context import ROOT, Context, log

#: The shard timed: 1 of this many (1 of 32 with --quick, when the section is asked for).
SHARDS, QUICK_SHARDS = 8, 32


def section_suite(ctx: Context) -> dict[str, Any]:
    """One shard of studies/suite.yaml with --jobs 2, timed, and the whole study extrapolated."""
    from rfbi_cli.study.shard import task_costs
    from rfbi_cli.study.spec import load_study
    from rfbi_cli.study.sweep import plan, sweep_study

    n = QUICK_SHARDS if ctx.quick else SHARDS
    tmp = Path(tempfile.mkdtemp(prefix="rfbi-bench-suite-"))
    try:
        study = load_study(ROOT / "studies" / "suite.yaml")
        whole = plan(study, tmp / "plan")
        part = plan(study, tmp / "plan", (1, n))
        costs = task_costs(whole.tasks)
        share = sum(costs[u] for u in part.tasks) / sum(costs.values())
        log(f"suite: shard 1/{n} of {len(whole.tasks)} runs ({len(part.tasks)} runs, {100 * share:.1f}% of the "
            "expected cost), --jobs 2")
        out = tmp / "suite"
        load = os.getloadavg()[0]
        t0 = time.perf_counter()
        summ = sweep_study(study, out, jobs=2, progress=False, shard=(1, n))
        wall = time.perf_counter() - t0
        return {"what": f"studies/suite.yaml, shard 1/{n} (a cost-balanced slice) with --jobs 2 via sweep_study, "
                        "one run; the whole study extrapolated from it",
                "shard": [1, n], "runs": summ.ran, "failed": summ.failed, "wall_s": wall,
                "runs_per_s": summ.ran / wall, "study_runs": len(whole.tasks), "study_rows": whole.n_rows,
                "cost_share": share, "load_average_1min": load,
                "extrapolated_whole_s_by_cost": wall / share,
                "extrapolated_whole_s_by_runs": wall * len(whole.tasks) / max(summ.ran, 1)}
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
