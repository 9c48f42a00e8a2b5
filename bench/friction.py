"""Section ``friction``: the whole studies/friction.yaml sweep, in process at --jobs 2 and as
a whole command at --jobs 1 and 2 (issue 12: <= 15 s at --jobs 2, parallel efficiency >= 1.8)."""

from __future__ import annotations

import shutil
import statistics
import tempfile
from pathlib import Path
from typing import Any

from .context import ROOT, Context, log
from .machine import loadavg
from .studies import command_walls, sweep_once
from .timing import paired_ratio, summary


def section_friction(ctx: Context) -> dict[str, Any]:
    """The whole studies/friction.yaml sweep: one in-process run at --jobs 2 (``wall_s``),
    then the command at --jobs 1 and 2 (``command``; one repeat under --quick, else 3):
    their medians and the parallel efficiency, the ratio of the medians and the median of
    the paired ratios."""
    from rfbi_cli.study.spec import load_study

    tmp = Path(tempfile.mkdtemp(prefix="rfbi-bench-friction-"))
    try:
        path = ROOT / "studies" / "friction.yaml"
        study = load_study(path)
        log(f"friction: {len(study.cases)} cases, --jobs 2 in process (one run)")
        wall, summ = sweep_once(study, tmp / "friction", 2)
        load_before = loadavg()
        walls = command_walls(path, tmp, 1 if ctx.quick else 3, "friction")
        m1, m2 = statistics.median(walls[1]), statistics.median(walls[2])
        return {"what": "rfbi sweep studies/friction.yaml: wall_s, sweep_study in process at --jobs 2, one run; "
                        "command: python -m rfbi_cli sweep ... --quiet in fresh interpreters, --jobs 1 and 2 "
                        "alternating",
                "wall_s": wall, "rows": summ.rows, "runs": summ.ran, "failed": summ.failed,
                "statuses": summ.statuses, "runs_per_s": summ.ran / wall,
                "command": {"jobs_1_s": summary(walls[1]), "jobs_2_s": summary(walls[2]),
                            "efficiency": m1 / m2, "efficiency_per_pair": paired_ratio(walls[1], walls[2]),
                            "load_before": load_before, "load_after": loadavg()}}
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
