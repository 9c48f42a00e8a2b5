"""The golden numbers (``tests/data/golden/``) and the machines known to reproduce them.

The goldens hold every number of a small study and of a short ``rfbi run`` to the last bit.
The last bit is the machine's, not only the code's: another CPU makes OpenBLAS and numpy
pick other kernels and numba's LLVM emit other code, and the numbers of the same code move
in their last bits (measured: up to 3.9e-9 relative on the physical peaks between an Intel
Xeon with AVX-512 and an AMD EPYC with AVX2; no event count, status or text changed). So
the golden test holds two checks:

- on every machine, the numbers within :data:`RTOL` of the goldens, every count, status and
  name and the printout identical;
- on a machine whose arithmetic (:func:`fingerprint`: the libraries' versions, the BLAS
  kernels, numpy's vector extensions, the CPU numba compiles for) is recorded in
  ``machines.json``, the numbers bit-identical: their digest is the one recorded with it.

``python -m tests.golden_data`` records this machine's fingerprint and digest (after a
change that is meant to move numbers, rewrite the goldens first: ``--rewrite``).
"""

from __future__ import annotations

import argparse
import hashlib
import json
import subprocess
import sys
import tempfile
from pathlib import Path

import pandas as pd

ROOT = Path(__file__).resolve().parents[1]
GOLDEN = ROOT / "tests" / "data" / "golden"
MACHINES = GOLDEN / "machines.json"

#: The numbers of another machine against the goldens: relative, with a floor for zeros.
#: Measured across the two CPUs above: 3.9e-9 on the peaks, 1.6e-7 on the largest real
#: part of the linearised eigenvalues (a small difference of large imaginary parts).
RTOL, ATOL = 1e-6, 1e-12


def fingerprint() -> dict[str, object]:
    """What decides the last bits of this machine's numbers, besides the code."""
    import llvmlite
    import llvmlite.binding as llvm
    import numba
    import numpy as np
    import scipy
    import scipy.linalg  # noqa: F401  (loads scipy's BLAS for threadpoolctl to see)
    from numpy._core._multiarray_umath import __cpu_dispatch__, __cpu_features__
    from threadpoolctl import threadpool_info

    blas = sorted(f"{i['internal_api']} {i['version']} {i.get('architecture')}" for i in threadpool_info()
                  if i["user_api"] == "blas")
    return {"numpy": np.__version__, "scipy": scipy.__version__, "numba": numba.__version__,
            "llvmlite": llvmlite.__version__, "blas": blas,
            "numpy_dispatch": [k for k in __cpu_dispatch__ if __cpu_features__.get(k)],
            "llvm_cpu": llvm.get_host_cpu_name()}


def numbers_digest(table: pd.DataFrame, cases: dict) -> str:
    """SHA-256 of golden numbers: every column of the table but the run ids (which hold the
    revision) and the wall times, and the run's peaks (``cases`` of run.json)."""
    table = table.drop(columns=[c for c in ("unit_id", "wall_time_s") if c in table.columns])
    h = hashlib.sha256()
    for name in table.columns:
        h.update(name.encode())
        h.update(table[name].astype(str).str.cat(sep="\x1f").encode())
    h.update(json.dumps(cases, sort_keys=True).encode())
    return h.hexdigest()


def stored() -> tuple[pd.DataFrame, dict, str]:
    """The goldens: the table, run.json and the printout."""
    return (pd.read_parquet(GOLDEN / "sweep.parquet"), json.loads((GOLDEN / "run.json").read_text()),
            (GOLDEN / "run.txt").read_text())


def fresh(tmp: Path) -> tuple[pd.DataFrame, dict, str]:
    """The goldens' study and run computed here, in the goldens' form (rows in order, no wall
    times, no package version)."""
    rfbi = [sys.executable, "-m", "rfbi_cli"]
    out = tmp / "golden"
    proc = subprocess.run(rfbi + ["sweep", str(GOLDEN / "study.yaml"), "--out", str(out), "--jobs", "1", "--quiet"],
                          capture_output=True, text=True, cwd=ROOT)
    if proc.returncode != 0:
        raise RuntimeError(proc.stderr)
    table = pd.read_parquet(out).sort_values(["case_index", "configuration_index"]).reset_index(drop=True)
    table = table.drop(columns=["wall_time_s"])
    proc = subprocess.run(rfbi + ["run", "--set", "excitation.duration=3", "--out", str(tmp / "run.json")],
                          capture_output=True, text=True, cwd=ROOT)
    if proc.returncode != 0:
        raise RuntimeError(proc.stderr)
    run = json.loads((tmp / "run.json").read_text())
    run.pop("package_version")
    for case in run["cases"].values():
        case.pop("wall_time_s")
    return table, run, proc.stdout


def recorded_digest() -> str | None:
    """The digest recorded for this machine's fingerprint, or None (a machine not recorded)."""
    here = fingerprint()
    for entry in json.loads(MACHINES.read_text()):
        if entry["fingerprint"] == here:
            return entry["digest"]
    return None


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rewrite", action="store_true",
                    help="rewrite the goldens from this machine (a change meant to move numbers) and "
                         "forget every other machine's record")
    args = ap.parse_args(argv)
    with tempfile.TemporaryDirectory() as tmp:
        table, run, text = fresh(Path(tmp))
    entries = [] if args.rewrite or not MACHINES.exists() else json.loads(MACHINES.read_text())
    if args.rewrite:
        table.to_parquet(GOLDEN / "sweep.parquet", index=False)
        (GOLDEN / "run.json").write_text(json.dumps(run, indent=1) + "\n")
        (GOLDEN / "run.txt").write_text(text)
    here = fingerprint()
    entries = [e for e in entries if e["fingerprint"] != here]
    entries.append({"fingerprint": here, "digest": numbers_digest(table, run["cases"])})
    MACHINES.write_text(json.dumps(entries, indent=1) + "\n")
    print(f"recorded {here} in {MACHINES.relative_to(ROOT)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
