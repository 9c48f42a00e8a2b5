"""Section ``exact_accuracy``: the whole friction study against a converged reference.

The reference is the same bounded solver with a much tighter tolerance (``solver.tolerance``
1e-12 instead of 1e-9) on an 80x finer sub-grid (``solver.check_points`` 160 against the
default 2, and ``solver.substeps`` 160, where the sampled solver before the bounds had
converged: 160 and 640 agreed to 1e-6): its event location and
peak search are guaranteed between samples, so the sub-grid only decides where the bounds
are checked, and the tolerance how far the searches go. Reported: the
worst relative error of every guaranteed peak column (slips: absolute, in metres), the
runs above 0.05% (1e-6 m for slips), and the runs whose event or transition counts differ.
"""

from __future__ import annotations

import shutil
import tempfile
import time
from pathlib import Path
from typing import Any

from .context import ROOT, Context, log

#: The peaks the solver guarantees between samples and the least normal forces (relative error),
#: and the slips, peak and residual (absolute, m).
RELATIVE = ("peak_disk_acc_m_s2", "peak_floor_acc_m_s2", "peak_drift_m", "peak_journal_ratio",
            "min_normal_machine_n", "min_normal_building_n")
ABSOLUTE = ("peak_slip_machine_m", "peak_slip_building_m", "residual_slip_machine_m", "residual_slip_building_m")
COUNTS = ("events", "transitions_machine", "transitions_building")
#: The targets of issue 12.
REL_TARGET, ABS_TARGET = 5e-4, 1e-6
REFERENCE_SET = {"solver.substeps": 160, "solver.check_points": 160, "solver.tolerance": 1e-12}


def compare(test, ref) -> dict[str, Any]:
    """Worst errors and mismatches of two friction tables (aligned by case and configuration)."""
    import numpy as np

    keys = ["case_index", "configuration_index"]
    a = test.sort_values(keys).reset_index(drop=True)
    b = ref.sort_values(keys).reset_index(drop=True)
    ok = (a["status"] == "ok") & (b["status"] == "ok")
    out: dict[str, Any] = {"runs": int(len(a)), "both_ok": int(ok.sum())}
    over = np.zeros(len(a), dtype=bool)
    for c in RELATIVE:
        err = (np.abs(a[c] - b[c]) / np.maximum(np.abs(b[c]), 1e-300)).where(ok, 0.0).fillna(0.0)
        i = int(err.values.argmax())
        out[c] = {"worst_rel": float(err.max()), "p99_rel": float(np.quantile(err[ok], 0.99)),
                  "worst_case": str(a["case_id"][i]), "worst_configuration": str(a["configuration"][i])}
        over |= (err > REL_TARGET).values
    for c in ABSOLUTE:
        err = np.abs(a[c] - b[c]).where(ok, 0.0).fillna(0.0)
        out[c] = {"worst_abs_m": float(err.max())}
        over |= (err > ABS_TARGET).values
    mismatch = np.zeros(len(a), dtype=bool)
    for c in COUNTS:
        mismatch |= (a[c] != b[c]).values & ok.values
    out["over_target"] = [f"{a['case_id'][i]} {a['configuration'][i]}" for i in np.nonzero(over)[0][:20]]
    out["mismatched"] = [f"{a['case_id'][i]} {a['configuration'][i]}: "
                         + ", ".join(f"{c} {a[c][i]} vs {b[c][i]}" for c in COUNTS if a[c][i] != b[c][i])
                         for i in np.nonzero(mismatch)[0][:20]]
    out["runs_over_target"] = int(over.sum())
    out["count_mismatches"] = int(mismatch.sum())
    out["status_mismatches"] = int((a["status"] != b["status"]).sum())
    return out


def section_exact_accuracy(ctx: Context, keep: Path | None = None, only: tuple[str, ...] = ("default", "reference")) -> dict[str, Any]:
    """studies/friction.yaml (20 s, 624 runs) with the default solver and with the reference.

    ``keep``: the two results directories there, kept (and only the sweeps in ``only``
    recomputed, from scratch; the others compared as they are)."""
    from rfbi_cli.study.spec import load_study
    from rfbi_cli.study.store import ResultStore
    from rfbi_cli.study.sweep import sweep_study

    tmp = keep or Path(tempfile.mkdtemp(prefix="rfbi-bench-exact-accuracy-"))
    tmp.mkdir(parents=True, exist_ok=True)
    try:
        src = (ROOT / "studies" / "friction.yaml").read_text()
        ref_file = tmp / "reference.yaml"
        ref_file.write_text(src.replace("sweep:\n", "set:\n" + "".join(f"  {k}: {v}\n" for k, v in REFERENCE_SET.items())
                                        + "sweep:\n", 1))
        walls = {}
        for name, path in (("default", ROOT / "studies" / "friction.yaml"), ("reference", ref_file)):
            if name not in only:
                continue
            study = load_study(path)
            log(f"exact_accuracy: {name}, {len(study.cases)} cases, --jobs 2")
            t0 = time.perf_counter()
            sweep_study(study, tmp / name, jobs=2, progress=False, force=True)
            walls[name] = time.perf_counter() - t0
        out = compare(ResultStore(tmp / "default").read(), ResultStore(tmp / "reference").read())
        out.update({"what": "studies/friction.yaml (20 s) against the bounded solver at 160 check points per interval, tolerance 1e-12",
                    "reference": REFERENCE_SET, "targets": {"rel": REL_TARGET, "slip_abs_m": ABS_TARGET},
                    "wall_s": walls})
        return out
    finally:
        if keep is None:
            shutil.rmtree(tmp, ignore_errors=True)


def main() -> None:
    """``python -m bench.exact_accuracy [--keep DIR] [--only default|reference ...]``: the
    section alone, its summary printed."""
    import argparse
    import json

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--keep", type=Path, help="keep the two results directories here")
    ap.add_argument("--only", nargs="*", default=["default", "reference"], choices=["default", "reference"],
                    help="recompute only these sweeps (the others are compared as kept)")
    args = ap.parse_args()
    ctx = Context(quick=False, repeats=1, peaks={})
    out = section_exact_accuracy(ctx, args.keep, tuple(args.only))
    worst = max((out[c]["worst_rel"], c) for c in RELATIVE)
    print(f"runs {out['runs']} (both ok {out['both_ok']}), status mismatches {out['status_mismatches']}")
    print(f"worst relative peak error {worst[0]:.3g} ({worst[1]}); worst slip error "
          f"{max(out[c]['worst_abs_m'] for c in ABSOLUTE):.3g} m")
    print(f"runs over target (0.05%, 1e-6 m): {out['runs_over_target']}; event-count mismatches: {out['count_mismatches']}")
    print(json.dumps(out, indent=1))


if __name__ == "__main__":
    main()
