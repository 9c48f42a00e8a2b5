"""The benchmark cases (a configuration, T_s, mu) and what one fresh solve of a case costs and returns."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from rfbi_cli.case.build import build_parts
from rfbi_cli.units import rpm_to_rad_s
from rfbi_cli.case.excitation import make_excitation
from rfbi_cli.config import load_config
from rfbi_cli.case.simulate import coupled_system
from rfbi_cli.solve import METHODS, SolverOptions

FULL = "rotor-rfbi-structure-rfbi"
#: The peaks compared against the converged reference (channel names of SolveResult.peaks).
PEAKS = ["disk_acc", "machine_floor_acc", "slip_machine", "slip_building", "journal_0"]
#: The converged reference: the default integrator on a 4x finer sub-grid, tighter tolerance.
REFERENCE = {"substeps": 40, "check_points": 40, "tolerance": 1e-11}
#: Relative errors are taken only where the reference peak exceeds this (a slip of a locked isolator is 0).
ZERO = 1e-12


@dataclass(frozen=True)
class Case:
    """One benchmark case: a configuration, T_s and mu (both isolators)."""

    configuration: str
    period: float | None  # None: the default config's (with its mu: the default full case)
    mu: float | None = None  # None: the configuration has no isolator (fixed), or the default's
    duration: float | None = None  # None: the default, 20 s
    n_elements: int | None = None  # None: the default machine, 14 elements

    @property
    def name(self) -> str:
        if self.period is None:
            return f"{self.configuration} default"
        s = f"{self.configuration} Ts={self.period:g}"
        if self.mu is not None:
            s += f" mu={self.mu:g}"
        if self.duration is not None:
            s += f" dur={self.duration:g}"
        if self.n_elements is not None:
            s += f" ne={self.n_elements}"
        return s

    def sets(self) -> list[str]:
        s = [] if self.period is None else [f"building.period={self.period}"]
        if self.mu is not None:
            s += [f"isolators.machine.mu={self.mu}", f"isolators.building.mu={self.mu}"]
        if self.duration is not None:
            s.append(f"excitation.duration={self.duration}")
        if self.n_elements is not None:
            s.append(f"machine.shaft.n_elements={self.n_elements}")
        return s

    def prepare(self):
        """(cfg, excitation, parts, speed): everything but the coupled system."""
        cfg = load_config(sets=self.sets())
        return cfg, make_excitation(cfg), build_parts(cfg), rpm_to_rad_s(cfg.machine.speed_rpm)


def solve_fresh(case_data, configuration: str, method: str, options: SolverOptions):
    """Assemble a new coupled system and solve it: what one run of a sweep costs. The system
    is the one ``rfbi run`` integrates: the reduced rotor basis of ``solver.rotor_modes``
    (the default 24 modes; ``full`` through the case's sets), built afresh, not cached."""
    cfg, exc, parts, omega = case_data
    system = coupled_system(parts, configuration, omega, cfg.solver.rotor_modes)
    return METHODS[method](options).solve(system, exc)


def peaks_of(res) -> dict[str, list[float]]:
    return {k: [res.peaks[k][0], res.peaks[k][1]] for k in PEAKS if k in res.peaks}


def result_info(res) -> dict[str, Any]:
    return {"status": res.status, "message": res.message, "steps": res.steps, "events": res.events,
            "transitions": {k: c.total for k, c in res.transitions.items()}, "peaks": peaks_of(res)}


def bench_cases(quick: bool) -> list[Case]:
    """The per-case set: the default full case (the embedded config), the full model at T_s
    0.2 and 1.0 s, mu 0.01 and 0.20, the friction study's run with the most events (T_s
    0.1 s, mu 0.05; not under --quick), and fixed."""
    periods = [0.2] if quick else [0.2, 1.0]
    cases = [Case(FULL, None)]
    for ts in periods:
        cases += [Case(FULL, ts, 0.01), Case(FULL, ts, 0.20)]
    if not quick:  # the friction study's run with the most events (487): its worst full-model case
        cases.append(Case(FULL, 0.1, 0.05))
    cases += [Case("fixed", ts) for ts in periods]
    return cases
