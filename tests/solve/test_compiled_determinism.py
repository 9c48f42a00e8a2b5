"""The numbers do not depend on which process compiled the solver's kernels.

With fastmath reassociation on the sampling kernel (before model revision 4), a process that
had just compiled the kernels rounded differently (1e-12 relative) from one that loaded them
from numba's cache, so a table's last bits depended on which worker had compiled. The
kernels now round as IEEE arithmetic says wherever LLVM inlines them: a run in a fresh cache
directory (compiled there) and a second run loading that cache give the same peaks to the
last bit.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys

import pytest

from ..conftest import ROOT


def _run(cache, out):
    env = dict(os.environ, NUMBA_CACHE_DIR=str(cache))
    proc = subprocess.run([sys.executable, "-m", "rfbi_cli", "run", "--set", "excitation.duration=2",
                           "--set", "building.period=0.2", "--set", "isolators.machine.mu=0.01",
                           "--set", "isolators.building.mu=0.01", "--out", str(out)],
                          cwd=ROOT, env=env, capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stderr
    doc = json.loads(out.read_text())
    for case in doc["cases"].values():
        case.pop("wall_time_s")
    return doc["cases"]


@pytest.mark.slow
def test_compiled_here_and_loaded_from_the_cache_are_bit_identical(tmp_path):
    cache = tmp_path / "numba-cache"
    cold = _run(cache, tmp_path / "cold.json")
    assert any(cache.rglob("*.nbi")), "the first run compiled into the fresh cache"
    warm = _run(cache, tmp_path / "warm.json")
    assert cold["rotor-rfbi-structure-rfbi"]["events"] > 0  # the event loop ran
    assert cold == warm
