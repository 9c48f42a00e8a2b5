"""The rows' linear stability (case.simulate.linear_stability): the eigen analysis's values
bit for bit from the eigenvalues alone, and its cache keyed by exactly what they depend on."""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from rfbi_cli.case.build import build_parts
from rfbi_cli.case.simulate import linear_stability, run_case
from rfbi_cli.config import load_config
from rfbi_cli.model.eigen import modes_at
from rfbi_cli.model.isolators import LINEARISATIONS
from rfbi_cli.model.system import CONFIGURATIONS, assemble, eigen_model, linearised_matrices
from rfbi_cli.threads import one_blas_thread
from rfbi_cli.units import rpm_to_rad_s

from ..model.test_isolator_types import TYPE_SETS as TYPES
from ..model.test_isolator_types import both


@pytest.fixture(autouse=True)
def _one_blas_thread():
    """As a run computes them (and fast: these are 130 x 130 eigenproblems)."""
    with one_blas_thread():
        yield


def by_modes_at(parts, configuration: str, omega: float) -> dict:
    """The rows' stability as the eigen analysis gives it: every mode of every linearisation
    (:func:`modes_at` on :func:`eigen_model`), the largest real part over them."""
    sliding = any(iso.switching for iso in assemble(parts, configuration, omega).isolators)
    worst, which = -np.inf, ""
    for lin in (LINEARISATIONS if sliding else ("slide+",)):
        real = float(modes_at(eigen_model(parts, configuration, lin), omega).max_real)
        if real > worst:
            worst, which = real, (lin if sliding else "none")
    return {"linear_stable": bool(worst <= 0.0), "linear_max_real_1_s": worst, "linear_linearisation": which}


CASES = [[]] + [both(k, v) for k, v in TYPES.items()] + [
    ["building.period=1.85", "isolators.machine.mu=0.2", "isolators.building.mu=0.2"],
    ["machine.speed_rpm=2300", "machine.shaft.ei_scale=0.01"],  # unstable: a positive largest real part
    ["isolators.machine.mu=0"],  # a frictionless isolator: free whatever the linearisation
]


@pytest.mark.parametrize("sets", CASES, ids=lambda s: ",".join(s) or "default")
def test_the_rows_stability_is_the_eigen_analysis_bit_for_bit(sets):
    parts = build_parts(load_config(sets=sets))
    omega = rpm_to_rad_s(load_config(sets=sets).machine.speed_rpm)
    seen = set()
    for conf in CONFIGURATIONS:
        want = by_modes_at(parts, conf, omega)
        assert linear_stability(parts, conf, omega) == want  # every bit of the real part, the label, the flag
        assert linear_stability(parts, conf, omega, {}) == want
        seen.add(want["linear_stable"])
        # the matrices are eigen_model's at the speed, bit for bit
        full = assemble(parts, conf, omega)
        for lin in LINEARISATIONS:
            for a, b in zip(linearised_matrices(full, lin), eigen_model(parts, conf, lin).matrices(omega)):
                np.testing.assert_array_equal(a, b)
    if "machine.shaft.ei_scale=0.01" in sets:
        assert seen == {False}


def test_a_rigid_machine_has_no_linear_stability():
    parts = build_parts(load_config(sets=["machine.type=rigid"]))
    row = linear_stability(parts, "rotor-rfbi-structure", 92.0, {})
    assert np.isnan(row["linear_max_real_1_s"]) and row["linear_linearisation"] == "" and not row["linear_stable"]


def test_the_cache_key_separates_exactly_the_systems_whose_matrices_differ():
    """Over cases that differ in the friction coefficient, the building, the speed, a damper
    and the isolator type, one shared cache: every result is the uncached one, and the cache
    holds one entry per distinct (M, C, K), compared element by element here."""
    variants = [[f"isolators.machine.mu={mu}", f"isolators.building.mu={mu}"] for mu in (0.05, 0.1)]
    variants += [["building.period=1.5"], ["machine.speed_rpm=1200"], ["isolators.machine.damping=0.1"]]
    variants += [both(k, TYPES[k]) for k in ("edf", "lead_rubber")]
    variants += [both("edf", ["mu=0.08"])]
    cache: dict = {}
    distinct: list[tuple[np.ndarray, ...]] = []
    for sets in variants:
        cfg = load_config(sets=sets)
        parts, omega = build_parts(cfg), rpm_to_rad_s(cfg.machine.speed_rpm)
        for conf in CONFIGURATIONS:
            assert linear_stability(parts, conf, omega, cache) == linear_stability(parts, conf, omega)
            full = assemble(parts, conf, omega)
            lins = LINEARISATIONS if any(iso.switching for iso in full.isolators) else ("slide+",)
            for lin in lins:
                mats = linearised_matrices(full, lin)
                if not any(all(np.array_equal(a, b) for a, b in zip(mats, d)) for d in distinct):
                    distinct.append(mats)
    assert len(cache) == len(distinct)
    # what the cache is for: mu is in the sliding linearisations' mass row only (the RFBI's and,
    # since its plate slides at mu N(t), the EDF's); stick and free of every friction coefficient are one
    def matrices(sets, conf, lin):
        cfg = load_config(sets=sets)
        return linearised_matrices(assemble(build_parts(cfg), conf, rpm_to_rad_s(cfg.machine.speed_rpm)), lin)

    def same(x, y):
        return all(np.array_equal(a, b) for a, b in zip(x, y))

    conf = "rotor-rfbi-structure-rfbi"
    for lin in LINEARISATIONS:
        assert same(matrices(variants[0], conf, lin), matrices(variants[1], conf, lin)) == (lin in ("stick", "free"))
        assert same(matrices(both("edf", ["mu=0.03"]), conf, lin),
                    matrices(both("edf", ["mu=0.08"]), conf, lin)) == (lin in ("stick", "free"))
    # the all-stick system of every configuration is the fixed one
    for a, b in itertools.combinations(CONFIGURATIONS, 2):
        la = "stick" if a != "fixed" else "slide+"
        lb = "stick" if b != "fixed" else "slide+"
        assert same(matrices([], a, la), matrices([], b, lb))


def test_the_configurations_of_one_run_share_their_stability():
    """``run_case`` without a cache still shares one across its configurations: its rows are
    those of separate calls, each with its own; computed beside the solver (``rfbi run``),
    the same rows."""
    cfg = load_config(sets=["excitation.duration=0.5"])
    together = run_case(cfg)
    beside = run_case(cfg, stability_beside=True)
    for case, other in zip(together, beside):
        alone = run_case(cfg, [case.configuration])[0]
        for key in ("linear_stable", "linear_max_real_1_s", "linear_linearisation"):
            assert case.row[key] == alone.row[key] == other.row[key]
        assert {k: v for k, v in case.row.items() if k != "wall_time_s"} == \
            {k: v for k, v in other.row.items() if k != "wall_time_s"}
