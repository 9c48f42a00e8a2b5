"""A worker's per-case caches (rotors, rotor bases): a hit is the value a miss computes, bit
for bit, and no entry is ever another machine's."""

from __future__ import annotations

import numpy as np
import pytest

from rfbi_cli.case.build import build_parts, build_rotor, cached_rotor
from rfbi_cli.case.simulate import run_case
from rfbi_cli.config import load_config
from rfbi_cli.model.reduction import RotorBasis, rotor_basis
from rfbi_cli.study import worker
from rfbi_cli.threads import one_blas_thread
from rfbi_cli.units import rpm_to_rad_s

#: Configs that differ in the machine section (each its own rotor) and outside it (sharing one).
MACHINES = [[], ["machine.speed_rpm=1200"], ["machine.shaft.ei_scale=0.5"], ["machine.material.E=2.0e11"],
            ["machine.bearing_stiffness_scale=0.01"], ["machine.bearing_damping_scale=0.3333"],
            ["machine.shaft.rotary_inertia=false"], ["machine.shaft.n_elements=10"]]
OTHERS = [["building.period=1.5"], ["isolators.machine.mu=0.2"], ["excitation.duration=2"]]


def rotor_arrays(rotor, omega: float) -> list[np.ndarray]:
    return [rotor.mass_matrix, rotor.gyroscopic, rotor.shaft_stiffness, rotor.r_x, rotor.r_y,
            *rotor.matrices(omega), *rotor.bearing_matrices(omega)]


def test_a_cached_rotor_is_the_one_built_afresh_and_never_another_machines():
    cache: dict = {}
    for sets in MACHINES + [MACHINES[0] + o for o in OTHERS] + MACHINES:  # misses, hits, hits
        cfg = load_config(sets=sets)
        omega = rpm_to_rad_s(cfg.machine.speed_rpm)
        got, fresh = cached_rotor(cfg, cache), build_rotor(cfg)
        assert got == fresh  # the same elements, disks, bearings and scales
        for a, b in zip(rotor_arrays(got, omega), rotor_arrays(fresh, omega), strict=True):
            assert a.dtype == b.dtype and a.shape == b.shape and a.tobytes() == b.tobytes()
    assert len(cache) == len(MACHINES)  # one per machine section; the other sections share it
    # what a hit shares is read-only: no system built on it can change it for the next
    rotor = next(iter(cache.values()))
    for a in (rotor.mass_matrix, rotor.gyroscopic, rotor.shaft_stiffness, rotor.r_x, rotor.r_y, rotor.node_z):
        with pytest.raises(ValueError):
            a[0] = 1.0


def test_the_cache_keeps_a_bounded_number_of_rotors():
    from rfbi_cli.case.build import ROTOR_CACHE_SIZE

    cache: dict = {}
    for k in range(ROTOR_CACHE_SIZE + 3):
        cached_rotor(load_config(sets=[f"machine.shaft.ei_scale={1 + k / 10}"]), cache)
    assert len(cache) == ROTOR_CACHE_SIZE


def test_a_workers_rows_with_its_caches_are_those_without(monkeypatch):
    """Cases on the same machine and on others, through run_case with a worker's caches
    (rotors, bases, systems): every row is the uncached one in every column but the wall
    time; the basis of a machine and speed is computed once, and stays when more systems
    than the system cache holds were built since."""
    monkeypatch.setattr(worker, "_SYSTEMS", {})
    monkeypatch.setattr(worker, "_BASES", {})
    monkeypatch.setattr(worker, "_ROTORS", {})
    monkeypatch.setattr(worker, "_STABILITY", {})
    short = ["excitation.duration=0.3"]
    sets = [short + [f"building.period={0.2 + 0.1 * k}"] for k in range(18)]  # 18 systems, one machine
    sets += [short + ["machine.speed_rpm=1200"], short + ["machine.shaft.ei_scale=0.5"], sets[0]]
    first_basis = None
    with one_blas_thread():
        for i, s in enumerate(sets):
            cfg = load_config(sets=s)
            task = worker.UnitTask(f"u{i}", "rotor-rfbi-structure-rfbi", cfg)
            row = worker.run_unit(task)
            alone = run_case(cfg, ["rotor-rfbi-structure-rfbi"])[0].row
            assert row["status"] == "ok"
            for key, value in alone.items():
                if key != "wall_time_s":
                    assert row[key] == value or (value != value and row[key] != row[key]), key
            if i == 0:
                first_basis = next(v for v in worker._BASES.values() if isinstance(v, RotorBasis))
    assert len(worker._ROTORS) == 3 and len(worker._BASES) == 3  # default, 1200 rpm, soft shaft
    assert len(worker._SYSTEMS) == 16  # bounded; the systems did not push the bases out
    assert first_basis in worker._BASES.values()
    # and a basis kept is the one computed afresh for that rotor and speed
    cfg = load_config()
    rotor = build_parts(cfg).rotor
    _, _, KR = rotor.matrices(rpm_to_rad_s(cfg.machine.speed_rpm))
    fresh = rotor_basis(rotor.mass_matrix, KR, rotor.r_x, rotor.r_y, cfg.solver.rotor_modes)
    assert first_basis.Phi.tobytes() == fresh.Phi.tobytes()
