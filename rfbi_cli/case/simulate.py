"""One case: config -> excitation and coupled system -> integrator -> the peaks of docs/model.md section 7.

This is what ``rfbi run`` calls, and what a sweep's worker will call for each case.
"""

from __future__ import annotations

import time
from collections.abc import Mapping, MutableMapping, Sequence
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from types import MappingProxyType

import numpy as np

from ..config import Config
from ..digest import digest, evict_oldest
from ..errors import InputError
from ..model.reduction import reduce_system, rotor_basis
from ..model.system import CONFIGURATIONS, ISOLATOR_NAMES, CoupledSystem, Parts, assemble
from ..motions import G
from ..outputs import equipment_columns, history_column, output_columns, run_table
from ..solve import METHODS, SolverOptions
from ..solve.base import Excitation, SolveResult
from ..threads import one_blas_thread
from ..units import rpm_to_rad_s
from .build import build_parts
from .excitation import make_excitation


def solver_options(cfg: Config, history: bool = False) -> SolverOptions:
    s = cfg.solver
    return SolverOptions(dt=s.dt, tolerance=s.tolerance, substeps=s.substeps, check_points=s.check_points,
                         divergence_ratio=s.divergence_ratio, history=history)


@dataclass
class CaseResult:
    """The peaks of one configuration of one case, and the raw solver result."""

    configuration: str
    row: dict
    result: SolveResult
    system: CoupledSystem


def _system_key(cfg: Config, configuration: str) -> str:
    """What a coupled system depends on: everything but the excitation and the solver,
    except the solver's rotor basis (``solver.rotor_modes``)."""
    dump = cfg.model_dump(mode="json")
    dump.pop("excitation")
    dump.pop("solver")
    dump.pop("spectra", None)
    return digest({"configuration": configuration, "config": dump, "rotor_modes": cfg.solver.rotor_modes})


def _basis_key(cfg: Config) -> str:
    """What a rotor basis depends on: the machine (rotor and speed) and ``solver.rotor_modes``."""
    return digest({"rotor_basis": cfg.machine.model_dump(mode="json"), "rotor_modes": cfg.solver.rotor_modes})


def coupled_system(parts: Parts, configuration: str, omega: float, rotor_modes: int | str,
                   basis_cache: "MutableMapping | None" = None, basis_key: str = "",
                   full: CoupledSystem | None = None) -> CoupledSystem:
    """The coupled system a run integrates: the full one of :func:`~rfbi_cli.model.system.assemble`,
    or, for ``rotor_modes`` = k below the rotor's DOF count, its projection on the reduced
    rotor basis (:mod:`rfbi_cli.model.reduction`). The basis is computed once per
    ``basis_key`` in ``basis_cache`` (a rotor and its speed). ``full``: the full system when
    the caller has assembled it already."""
    full = full if full is not None else assemble(parts, configuration, omega)
    rotor = parts.rotor
    if rotor_modes == "full" or rotor is None or int(rotor_modes) >= rotor.n_dof:
        return full
    basis = basis_cache.get(basis_key) if basis_cache is not None else None
    if basis is None:
        _, _, KR = rotor.matrices(omega)
        basis = rotor_basis(rotor.mass_matrix, KR, rotor.r_x, rotor.r_y, int(rotor_modes))
        if basis_cache is not None:
            basis_cache[basis_key] = basis
    return reduce_system(full, basis)


#: How many linearised systems a stability cache (:func:`linear_stability`) keeps.
STABILITY_CACHE_SIZE = 4096


def linear_stability(parts: Parts, configuration: str, omega: float,
                     cache: "MutableMapping[str, float] | None" = None, full: CoupledSystem | None = None) -> dict:
    """Whether the linearised coupled system is stable at the operating speed ``omega``
    [rad/s] (docs/model.md section 9): the largest real part of its eigenvalues over every
    linearisation of its isolators (``stick``, ``slide+``, ``slide-``, ``free``; one when it
    has none that slides) and the linearisation that gave it. NaN and "" without a rotor model.

    The values are those of the eigen analysis (:func:`~rfbi_cli.model.eigen.modes_at` on
    :func:`~rfbi_cli.model.system.eigen_model`), bit for bit, from the eigenvalues alone
    (:func:`~rfbi_cli.model.eigen.linear_max_real`). ``cache`` (a mapping owned by the
    caller: a sweep's worker, the configurations of one ``rfbi run``) keeps each
    linearisation's largest real part by the digest of its matrices ``(M, C, K)``, which is
    all it depends on: cases that differ only in what those do not hold share it (the
    ``stick`` and ``free`` linearisations of every friction coefficient, ``stick`` of every
    configuration and ``fixed``; a sliding one carries ``mu`` in its mass row and is its own).
    ``full``: the full system of ``configuration`` at ``omega`` when the caller has assembled it.
    """
    from ..digest import arrays_digest
    from ..model.eigen import linear_max_real
    from ..model.isolators import LINEARISATIONS
    from ..model.system import linearised_matrices

    if parts.rotor is None:
        return {"linear_stable": False, "linear_max_real_1_s": np.nan, "linear_linearisation": ""}
    full = full if full is not None else assemble(parts, configuration, omega)
    sliding = any(iso.switching for iso in full.isolators)
    worst, which = -np.inf, ""
    for lin in (LINEARISATIONS if sliding else ("slide+",)):
        matrices = linearised_matrices(full, lin)
        key = arrays_digest(*matrices) if cache is not None else ""
        real = cache.get(key) if cache is not None else None
        if real is None:
            real = linear_max_real(*matrices)
            if cache is not None:
                cache[key] = real
                evict_oldest(cache, STABILITY_CACHE_SIZE)
        if real > worst:
            worst, which = real, (lin if sliding else "none")
    return {"linear_stable": bool(worst <= 0.0), "linear_max_real_1_s": worst, "linear_linearisation": which}


def peaks_row(res: SolveResult, system: CoupledSystem, cfg: Config, wall: float,
              stability: "Mapping | None" = None) -> dict:
    """The peak table's row (docs/model.md section 7): the columns of :data:`rfbi_cli.outputs.OUTPUT_COLUMNS`,
    with the per-disk and per-bearing ones for the config's machine (:func:`equipment_counts`);
    ``stability``: the system's :func:`linear_stability` when already known."""
    pk, fin = res.peaks, res.final

    def peak(name: str) -> float:
        return pk[name][0] if name in pk else 0.0

    parts = system.parts
    drifts = [(peak(f"drift_{i}"), i) for i in range(1, parts.building.storeys + 1)]
    drift, storey = max(drifts) if drifts else (0.0, 0)
    journal = np.nan
    if parts.rotor is not None:
        ratios = [pk[f"journal_{k}"][0] / b.clearance for k, b in enumerate(parts.rotor.bearings)
                  if b.clearance and f"journal_{k}" in pk]
        journal = max(ratios) if ratios else np.nan
    values = {
        "peak_disk_acc": peak("disk_acc"),
        "peak_disk_acc_g": peak("disk_acc") / G,
        "peak_disk_acc_time_s": pk["disk_acc"][1],
        "peak_floor_acc": peak("machine_floor_acc"),
        "peak_floor_acc_g": peak("machine_floor_acc") / G,
        "peak_drift_m": drift,
        "peak_drift_storey": storey,
        "peak_drift_ratio": drift / cfg.building.storey_height if cfg.building.storey_height else np.nan,
        "peak_journal_ratio": journal,
        "journal_contact": bool(np.isfinite(journal) and journal > 1.0),
        **equipment_peaks(pk, parts, equipment_counts(cfg)),
        **(stability if stability is not None else
           linear_stability(parts, system.configuration, rpm_to_rad_s(cfg.machine.speed_rpm))),
        "bounded": res.bounded,
        "status": res.status,
        "message": res.message,
        "steps": res.steps,
        "events": res.events,
        "wall_time_s": wall,
    }
    per_isolator = {}
    for name in ISOLATOR_NAMES:
        c = res.transitions.get(name)
        nmin = res.min_normal.get(name, np.nan)
        per_isolator[name] = {
            "peak_slip": peak(f"slip_{name}"),
            "residual_slip": fin.get(f"slip_{name}", 0.0),
            "transitions": c.total if c else 0,
            "stick_to_slip": c.stick_to_slip if c else 0,
            "slip_to_stick": c.slip_to_stick if c else 0,
            "reversals": c.reversals if c else 0,
            "min_normal": nmin,
            "uplift": bool(nmin <= 0.0) if np.isfinite(nmin) else False,
        }
    # the schema's columns, in its order
    return {col.name: per_isolator[col.isolator][col.quantity] if col.isolator else values[col.quantity]
            for col in output_columns(equipment=equipment_counts(cfg))}


def equipment_counts(cfg: Config) -> tuple[int, int]:
    """The numbers of disks and bearings a config's rows have columns for."""
    return len(cfg.machine.disks), len(cfg.machine.bearings)


def equipment_peaks(pk: Mapping[str, tuple[float, float]], parts: Parts, counts: tuple[int, int]) -> dict:
    """The per-disk and per-bearing columns (:func:`~rfbi_cli.outputs.equipment_columns`)
    from the peaks of the channels ``disk_K_acc``, ``bearing_K_force`` and ``journal_K``
    (the solver's channels count K from 0, the columns from 1); NaN for a rigid machine, and for the ratio of a bearing without clearance."""
    rotor = parts.rotor
    out: dict = {}
    for col in equipment_columns(*counts):
        out[col.name] = np.nan
    if rotor is None:
        return out
    for k in range(min(counts[0], len(rotor.disks))):
        acc = pk.get(f"disk_{k}_acc", (np.nan, 0.0))[0]
        out[f"peak_disk{k + 1}_acc_m_s2"], out[f"peak_disk{k + 1}_acc_g"] = acc, acc / G
    for k, b in enumerate(rotor.bearings[:counts[1]]):
        journal = pk.get(f"journal_{k}", (np.nan, 0.0))[0]
        out[f"peak_bearing{k + 1}_force_n"] = pk.get(f"bearing_{k}_force", (np.nan, 0.0))[0]
        out[f"peak_bearing{k + 1}_journal_m"] = journal
        out[f"peak_bearing{k + 1}_journal_ratio"] = journal / b.clearance if b.clearance else np.nan
    return out


def run_case(cfg: Config, configurations: Sequence[str] = tuple(CONFIGURATIONS), *, history: bool = False,
             excitation: Excitation | None = None, parts: Parts | None = None,
             base_dir: Path | None = None, time_limit: float | None = None,
             system_cache: "MutableMapping | None" = None,
             phase_cache: "MutableMapping | None" = None,
             stability_cache: "MutableMapping | None" = None,
             stability_beside: bool = False,
             basis_cache: "MutableMapping | None" = None,
             rotor_cache: "MutableMapping | None" = None) -> list[CaseResult]:
    """Run every configuration of one case and return their peaks.

    ``system_cache`` (a mapping owned by the caller, e.g. a sweep's worker) keeps the
    coupled systems, with their per-phase decompositions, of cases whose machine,
    building, isolators and speed are the same (a sweep over the record's scale, say);
    the rotor basis of ``solver.rotor_modes`` is kept there too (:func:`coupled_system`),
    or in ``basis_cache`` when given (a worker's, so that its systems do not push its bases
    out); ``rotor_cache`` keeps the rotors built, with their matrices (:func:`~.build.cached_rotor`);
    ``phase_cache`` lends the exact integrator the decomposition of any phase it has met
    with the same matrices in another case; ``stability_cache`` keeps the linear stability
    of every linearised system met (:func:`linear_stability`; without one, the
    configurations of this call share theirs). With ``stability_beside`` the linear
    stability is computed on a second thread while the solver runs (numpy's LAPACK releases
    the GIL: ``rfbi run`` on an idle core; the same numbers).
    """
    for c in configurations:
        if c not in CONFIGURATIONS:
            raise InputError(f"expected one of {', '.join(CONFIGURATIONS)}, got {c!r}", param="configuration")
    exc = excitation if excitation is not None else make_excitation(cfg, base_dir)
    parts = parts if parts is not None else build_parts(cfg, rotor_cache)
    opts = solver_options(cfg, history)
    if time_limit is not None:
        from dataclasses import replace

        opts = replace(opts, time_limit=time_limit)
    method = METHODS[cfg.solver.method](opts)
    if phase_cache is not None and hasattr(method, "shared_phases"):
        method.shared_phases = phase_cache
    omega = rpm_to_rad_s(cfg.machine.speed_rpm)
    # the rotor basis, once per rotor and speed: kept with the systems when the caller keeps them
    bases = basis_cache if basis_cache is not None else system_cache if system_cache is not None else {}
    cache = stability_cache if stability_cache is not None else {}
    out = []
    with one_blas_thread(), _beside(stability_beside) as pool:
        pending = {c: pool.submit(linear_stability, parts, c, omega, cache) for c in configurations} if pool else {}
        for conf in configurations:
            system = full = None
            if system_cache is not None:
                key = _system_key(cfg, conf)
                system = system_cache.get(key)
            if system is None:
                full = assemble(parts, conf, omega)  # integrated (or reduced) and linearised
                system = coupled_system(parts, conf, omega, cfg.solver.rotor_modes, bases, _basis_key(cfg), full)
                if system_cache is not None:
                    system_cache[key] = system
            t0 = time.perf_counter()
            res = method.solve(system, exc)
            wall = time.perf_counter() - t0
            stability = pending[conf].result() if pool else linear_stability(parts, conf, omega, cache, full)
            out.append(CaseResult(conf, peaks_row(res, system, cfg, wall, stability), res, system))
    return out


@contextmanager
def _beside(wanted: bool):
    """A one-thread pool (None unless ``wanted``), shut down on leaving."""
    if not wanted:
        yield None
        return
    from concurrent.futures import ThreadPoolExecutor

    with ThreadPoolExecutor(max_workers=1, thread_name_prefix="rfbi-stability") as pool:
        yield pool


#: History columns beyond the output channels: the ground input and the isolators' phases.
def history_frame(cases: Sequence[CaseResult], excitation: Excitation, output_dt: float):
    """Time histories of every configuration on one output grid (long format).

    Columns (:data:`~rfbi_cli.outputs.HISTORY_COLUMNS`: each solver channel's name with its
    unit): ``configuration``, ``time_s``, ``ground_acc_x_m_s2``, ``ground_acc_y_m_s2``,
    ``slip_machine_m``, ``slip_machine_vel_m_s``, ``phase_machine`` (and the same for the
    building; stick/slip+/slip-/free/locked), ``floor_K_acc_m_s2`` (absolute),
    ``disk_acc_m_s2``, ``diskK_acc_m_s2``, ``bearingK_journal_x_m``, ``_y_m``, ``bearingK_force_x_n``
    (K = 1..: the solver's ``journal_{K-1}_x``), ``normal_*_n``.
    """
    import pandas as pd

    from ..model.isolators import PHASE_NAMES

    frames = []
    grid = np.arange(0.0, excitation.duration + 0.5 * output_dt, output_dt)
    grid = grid[grid <= excitation.duration + 1e-12]
    for case in cases:
        h = case.result.history
        if h is None:
            continue
        t = h["time"]
        order = np.argsort(t, kind="stable")
        t = t[order]
        data = {"configuration": case.configuration, "time_s": grid,
                history_column("ground_acc_x"): np.interp(grid, excitation.t, excitation.ax),
                history_column("ground_acc_y"): np.interp(grid, excitation.t, excitation.ay)}
        skip = ("stick_force_",)
        for name, values in h.items():
            if name == "time" or name.startswith(skip) or name.startswith("phase_"):
                continue
            data[history_column(name)] = np.interp(grid, t, values[order])
        for iso in ISOLATOR_NAMES:
            if f"phase_{iso}" in h:
                ph = h[f"phase_{iso}"][order]
                at = np.clip(np.searchsorted(t, grid, side="right") - 1, 0, len(t) - 1)
                data[f"phase_{iso}"] = [PHASE_NAMES[int(p)] for p in ph[at]]
            else:
                data[f"phase_{iso}"] = "locked"  # the configuration has no such isolator
        frames.append(pd.DataFrame(data))
    return pd.concat(frames, ignore_index=True) if frames else pd.DataFrame()


#: Rows ``rfbi run`` prints only when some configuration has a value (not NaN).
SHOWN_WHEN_SET: frozenset[str] = frozenset({"peak_drift_ratio"})
#: After the row of the first key, each configuration's value of the second over the
#: fixed configuration's (the peak disk acceleration's ratio under its time).
RATIO_TO_FIXED: Mapping[str, str] = MappingProxyType({"peak_disk_acc_time_s": "peak_disk_acc_g",
                                                      "peak_floor_acc_g": "peak_floor_acc_g"})


def input_pga(excitation: Excitation) -> str:
    """The line of the ground input's peaks: horizontal PGA [g] (and when), vertical [g]."""
    k = int(np.argmax(np.abs(excitation.ax)))
    return (f"input PGA: horizontal {abs(excitation.ax[k]) / G:.4f} g at {excitation.t[k]:.3f} s, "
            f"vertical {np.max(np.abs(excitation.ay)) / G:.4f} g")


def journal_nan_reason(case: CaseResult) -> str | None:
    """Why ``peak_journal_ratio`` is NaN for ``case`` (None when it is a number)."""
    if np.isfinite(case.row["peak_journal_ratio"]):
        return None
    rotor = case.system.parts.rotor
    if rotor is None:
        return "the machine is rigid: it has no journals"
    if not any(b.clearance for b in rotor.bearings):
        return "the bearings are linear: none has a clearance to measure a journal's excursion by"
    return "no journal's excursion was recorded"


def format_peaks(cases: Sequence[CaseResult], excitation: Excitation | None = None) -> str:
    """A readable table: one column per configuration, one row per reported peak.

    With the ``excitation``, a first line gives its PGA. Under the peak accelerations,
    ``ratio to fixed`` rows give each configuration's ratio to the fixed one (when it ran); the
    drift ratio shows when ``building.storey_height`` is set; a NaN journal ratio is
    explained below the table, as are failures and uplifts.
    """
    width = max(len(c.configuration) for c in cases) + 2
    lines = [input_pga(excitation)] if excitation is not None else []
    lines.append(f"{'':32}" + "".join(f"{c.configuration:>{width}}" for c in cases))
    fixed = next((c for c in cases if c.configuration == "fixed"), None)
    for label, key, fmt in run_table():
        values = [c.row[key] for c in cases]
        if key in SHOWN_WHEN_SET and all(isinstance(v, float) and np.isnan(v) for v in values):
            continue
        lines.append(f"{label:32}" + "".join(f"{fmt.format(v):>{width}}" for v in values))
        if key in RATIO_TO_FIXED and fixed is not None and len(cases) > 1:
            of = RATIO_TO_FIXED[key]
            ref = fixed.row[of]
            ratios = [c.row[of] / ref if ref else np.nan for c in cases]
            lines.append(f"{'  ratio to fixed [-]':32}" + "".join(f"{r:>{width}.4f}" for r in ratios))
    reasons = {r for r in map(journal_nan_reason, cases) if r}
    for reason in sorted(reasons):
        lines.append(f"peak journal / clearance is nan: {reason}")
    for c in cases:
        if c.row["status"] != "ok":
            lines.append(f"{c.configuration}: {c.row['status']}: {c.row['message']}")
        for iso in ISOLATOR_NAMES:
            if c.row[f"uplift_{iso}"]:
                lines.append(f"{c.configuration}: uplift of the {iso} isolator (normal force <= 0): friction lost")
        if c.row["journal_contact"]:
            lines.append(f"{c.configuration}: journal contact: a journal reached {c.row['peak_journal_ratio']:.3g} "
                         "bearing clearances; the linear bearing coefficients are not valid beyond one")
        if c.row["linear_linearisation"] and not c.row["linear_stable"]:
            lines.append(f"{c.configuration}: linearly unstable at this speed (largest real part "
                         f"{c.row['linear_max_real_1_s']:.3g} 1/s, isolators {c.row['linear_linearisation']})")
    return "\n".join(lines)
