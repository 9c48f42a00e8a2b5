"""The benchmark's printers and statistics, checked without timing anything.

``tests/data/bench/results-excerpt.json`` is a small excerpt of a ``bench/results.json``
(two cases, their accuracy, the duration and sweep figures, one section that raised, and
the targets recomputed from them); ``markdown.md`` and ``table.txt`` are what
``bench/run.py`` printed for it before ``bench/run.py`` was split into modules, with the
targets' rows as issue 12 states them. The printers must reproduce them byte for byte.
"""

from __future__ import annotations

import json
import math
import statistics
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from bench.results import clean, lookup, read_results, write_results
from bench.scaling import fit_affine, fit_exponent, local_exponents
from bench.tables import markdown, table
from bench.targets import targets
from bench.timing import paired_ratio, summary, timed

from .conftest import ROOT

DATA = ROOT / "tests" / "data" / "bench"
EXCERPT = DATA / "results-excerpt.json"


def test_markdown_reproduces_the_tables_printed_before_the_split():
    assert markdown(read_results(EXCERPT)) + "\n" == (DATA / "markdown.md").read_text()


def test_run_summary_table_reproduces_the_one_printed_before_the_split():
    assert table(read_results(EXCERPT)) + "\n" == (DATA / "table.txt").read_text()


def test_run_py_markdown_prints_the_tables_from_out():
    # the entry point `make bench` uses: a script that imports the bench package
    proc = subprocess.run([sys.executable, str(ROOT / "bench" / "run.py"), "--markdown", "--out", str(EXCERPT)],
                          capture_output=True, text=True, cwd=ROOT / "bench", timeout=120)
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout == (DATA / "markdown.md").read_text()


def test_targets_are_recomputed_from_the_sections():
    results = read_results(EXCERPT)
    got = clean(targets(results["sections"]))
    assert got == results["targets"]
    met = {t["target"]: t["met"] for t in got}
    assert met["worst full-model case, exact, the solve (median)"] is False  # 210 ms > 50 ms
    assert met["speed-up over Newmark (worst full-model case)"] is False  # 17x < 60x
    assert met["default full case, exact, the solve (median)"] is None  # no default case in the excerpt
    assert met["parallel efficiency, jobs 1 -> 2"] is True  # 1.96 >= 1.8 (the sweep section's: no friction command)
    assert met["studies/friction.yaml sweep, --jobs 2"] is None  # the section raised


def test_summary_keeps_every_repeat_and_takes_the_median():
    assert summary([3.0, 1.0, 2.0, 10.0]) == {"median": 2.5, "min": 1.0, "max": 10.0,
                                              "repeats": [3.0, 1.0, 2.0, 10.0]}


def test_paired_ratio_is_the_median_of_the_ratios_not_the_ratio_of_the_medians():
    num, den = [2.0, 4.0, 9.0], [1.0, 1.0, 3.0]  # ratios 2, 4, 3
    assert paired_ratio(num, den) == 3.0
    assert statistics.median(num) / statistics.median(den) == 4.0


def test_timed_calls_warm_up_then_repeats_and_returns_the_last_result():
    calls = []

    def fn():
        calls.append(len(calls))
        return len(calls)

    stats, last = timed(fn, repeats=3, warmup=2)
    assert len(calls) == 5 and last == 5
    assert len(stats["repeats"]) == 3
    assert stats["median"] == statistics.median(stats["repeats"])
    assert stats["cold"] is not None and stats["cold"] >= 0.0


def test_fits_recover_known_laws():
    x = [1.0, 2.0, 4.0, 8.0]
    power = fit_exponent(x, [3.0 * v ** 2 for v in x])
    assert power["exponent"] == pytest.approx(2.0, rel=1e-12)
    assert power["prefactor"] == pytest.approx(3.0, rel=1e-12)
    assert power["r2"] == pytest.approx(1.0, rel=1e-12)
    assert local_exponents([1.0, 2.0, 4.0], [1.0, 4.0, 8.0]) == pytest.approx([2.0, 1.0], rel=1e-12)
    affine = fit_affine(x, [0.5 + 2.0 * v for v in x])
    assert affine["fixed"] == pytest.approx(0.5, rel=1e-12)
    assert affine["per_unit"] == pytest.approx(2.0, rel=1e-12)


def test_results_are_written_json_safe_and_read_back(tmp_path):
    raw = {"a": np.float64(math.nan), "b": (1, np.int64(2)), "c": np.bool_(True), "d": Path("x"),
           "e": np.array([0.5, math.inf]), "f": {"g": {"h": 1}}}
    assert clean(raw) == {"a": None, "b": [1, 2], "c": True, "d": "x", "e": [0.5, None], "f": {"g": {"h": 1}}}
    assert type(clean(raw)["b"][1]) is int and type(clean(raw)["c"]) is bool
    out = tmp_path / "sub" / "results.json"
    write_results(out, raw)
    assert out.read_text() == json.dumps(clean(raw), indent=1) + "\n"
    back = read_results(out)
    assert lookup(back, "f", "g", "h") == 1
    assert lookup(back, "f", "missing", "h", default="-") == "-"


def test_perf_map_lines_and_names_are_what_perf_reads():
    """bench/perf_map.py: ``START SIZE NAME`` in hexadecimal without 0x, sorted, each size
    up to the next function (perf attributes a sample to the entry whose range holds it),
    and numba's mangled names cut to the Python name, wrappers told apart."""
    from bench.perf_map import map_lines, short_name

    lines = map_lines([(0x7F0000003000, "c"), (0x7F0000001000, "a"), (0x7F0000001800, "b"), (0x7F0000001000, "a")],
                      last_size=0x40)
    assert lines == ["7f0000001000 800 a", "7f0000001800 1800 b", "7f0000003000 40 c"]
    assert map_lines([]) == []
    mangled = ("_ZN8rfbi_cli5solve13event_kernels5marchB2v3B40c8tJTIeFIjxB2IKSgI4CrvQClQZ6FcpCShpgEU0AEx5ArrayIdLi1E1C"
               "7mutable7alignedE")
    assert short_name(mangled) == "march"
    assert short_name("_ZN7cpython" + mangled[3:]) == "march (cpython wrapper)"
    assert short_name("cfunc." + mangled) == "march (C entry)"
    assert short_name("_ZN8rfbi_cli5solve7kernels4_phiB3v75B40c8tJTIe") == "_phi"
    assert short_name("NRT_decref") == "NRT_decref"
