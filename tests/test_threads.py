"""One BLAS thread for the solvers, at the cost of one threadpoolctl inspection a process."""

from __future__ import annotations

import json
import os
import subprocess
import sys

from .conftest import ROOT

PROBE = """
import json, rfbi_cli, numpy
from threadpoolctl import threadpool_info
from rfbi_cli.threads import one_blas_thread
def blas():
    return [p["num_threads"] for p in threadpool_info() if p.get("user_api") == "blas"]
import rfbi_cli.threads as th
outside = blas()
with one_blas_thread() as a:
    inside = blas()
after = blas()
with one_blas_thread() as b:
    again = blas()
print(json.dumps({"outside": outside, "inside": inside, "after": after, "again": again,
                  "already_one": th._ALREADY_ONE, "cms": [a is None, b is None]}))
"""


def probe(**env) -> dict:
    e = {k: v for k, v in os.environ.items() if not k.endswith("_NUM_THREADS")}
    e.update(env, PYTHONPATH=str(ROOT))
    out = subprocess.run([sys.executable, "-c", PROBE], env=e, capture_output=True, text=True, check=True, cwd=ROOT)
    return json.loads(out.stdout)


def test_a_process_that_imported_rfbi_first_needs_no_limit_in_the_block():
    got = probe()
    assert got["outside"] and set(got["outside"]) == {1}
    assert got["inside"] == got["outside"]
    assert got["already_one"] is True and got["cms"] == [True, True]  # nullcontext: nothing done


def test_a_process_with_more_blas_threads_is_limited_in_the_block_only():
    got = probe(OPENBLAS_NUM_THREADS="2", OMP_NUM_THREADS="2", MKL_NUM_THREADS="2")
    assert got["outside"] and max(got["outside"]) == 2
    assert set(got["inside"]) == {1}
    assert got["after"] == got["outside"]
    assert set(got["again"]) == {1}
    assert got["already_one"] is False
