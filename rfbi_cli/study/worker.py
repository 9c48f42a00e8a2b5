"""What a worker process does with one unit: build, solve, return the peak row.

``run_unit`` never raises: a case that fails is a row with ``status = "failed"`` and the
error's message. Excitations are cached per process (many cases share a record).

A task carries its config as the parent validated it (:func:`rfbi_cli.study.spec.load_study`:
the schema and the cross-field checks), pickled: the worker uses it as it is.
"""

from __future__ import annotations

import json
import os
import time
import traceback
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

from ..digest import evict_oldest
from ..outputs import OUTPUT_NAMES

if TYPE_CHECKING:
    from ..config import Config
    from ..config.schema import Spectra
    from ..solve.base import Excitation

#: Test aid: ``RFBI_TEST_FAULTS='{"machine.speed_rpm=1234": "kill"}'`` makes the worker
#: of a matching case die (``kill``) or raise (``raise``). Used by the failure-isolation
#: tests; unset in normal use.
FAULTS_ENV = "RFBI_TEST_FAULTS"


@dataclass(frozen=True)
class UnitTask:
    """One run: a configuration of one resolved config."""

    unit_id: str
    configuration: str
    config: Config  # the resolved config, validated by the parent (not again here)
    history_path: str | None = None
    time_limit: float = 600.0
    base_dir: str | None = None
    window_s: float | None = None  # the seconds of input it integrates (its expected cost), when known
    spectra: Spectra | None = None  # the floor spectra to compute (returned under SPECTRA_KEY)


#: Coupled systems (with their phase decompositions) this process has built, by what
#: they depend on (the machine, building, isolators and ``solver.rotor_modes``): cases that
#: share them share a system (the 16 most recently built).
_SYSTEMS: dict = {}
#: The rotor bases, by machine (its speed included) and ``solver.rotor_modes``
#: (:func:`rfbi_cli.case.simulate.coupled_system`): once per rotor and speed, whatever the
#: systems built since.
_BASES: dict = {}
#: The rotors, with their assembled matrices, by machine section (:func:`rfbi_cli.case.build.cached_rotor`).
_ROTORS: dict = {}
#: Phase decompositions by the phase's matrices (shared across cases that differ elsewhere).
_PHASES: dict = {}
#: The largest real part of every linearised system met, by its matrices
#: (:func:`rfbi_cli.case.simulate.linear_stability`: the stick and free linearisations of
#: every friction coefficient are one).
_STABILITY: dict = {}
#: Excitations by their ``excitation`` section (as JSON) and base directory: the 8 most
#: recently used.
_EXCITATIONS: dict = {}


def _excitation(cfg: Config, base_dir: str | None) -> Excitation:
    from ..case.excitation import make_excitation

    key = (json.dumps(cfg.excitation.model_dump(mode="json"), sort_keys=True), base_dir)
    exc = _EXCITATIONS.pop(key, None)
    if exc is None:
        exc = make_excitation(cfg, Path(base_dir) if base_dir else None)
    _EXCITATIONS[key] = exc  # now the most recent
    evict_oldest(_EXCITATIONS, 8)
    return exc


def prepare_worker() -> None:
    """Make a worker process ready for its first unit: the solver's kernels compiled (or
    loaded from numba's cache). The executors run it in every worker (and, forking, once
    in the parent, so that the workers inherit the compiled code)."""
    from ..solve.event_kernels import warm_up as warm_up_events
    from ..solve.kernels import warm_up

    warm_up()
    warm_up_events()  # the compiled event path


def _fault(cfg: Config) -> str | None:
    spec = os.environ.get(FAULTS_ENV)
    if not spec:
        return None
    cfg_dump = cfg.model_dump(mode="json")
    for selector, action in json.loads(spec).items():
        key, _, want = selector.partition("=")
        node: Any = cfg_dump
        for part in key.split("."):
            node = node.get(part) if isinstance(node, dict) else None
        if node is not None and str(node) == want:
            return action
    return None


def failed_row(status: str, message: str, wall: float = 0.0) -> dict[str, Any]:
    """The row of a run that gave no result: every output column, empty but what became of it."""
    row: dict[str, Any] = {k: None for k in OUTPUT_NAMES}
    row.update(status=status, message=message, bounded=False, wall_time_s=wall)
    return row


def run_unit(task: UnitTask) -> dict[str, Any]:
    """Solve one unit; the peak row (see :data:`rfbi_cli.outputs.OUTPUT_COLUMNS`), never an exception."""
    t0 = time.perf_counter()
    try:
        from ..case.simulate import history_frame, run_case

        cfg = task.config
        action = _fault(cfg)
        if action == "kill":
            os._exit(137)
        if action == "raise":
            raise RuntimeError("fault injected by RFBI_TEST_FAULTS")
        if action and action.startswith("sleep:"):  # a slow run, so that a test can interrupt it
            time.sleep(float(action.partition(":")[2]))
        exc = _excitation(cfg, task.base_dir)
        history = task.history_path is not None or task.spectra is not None
        cases = run_case(cfg, [task.configuration], history=history, excitation=exc,
                         time_limit=task.time_limit, system_cache=_SYSTEMS, phase_cache=_PHASES,
                         stability_cache=_STABILITY, basis_cache=_BASES, rotor_cache=_ROTORS)
        evict_oldest(_SYSTEMS, 16)
        evict_oldest(_BASES, 16)
        row = cases[0].row
        if task.spectra is not None and row["status"] == "ok":  # a run that did not end ok has none
            from ..case.floor_spectra import floor_spectra
            from .spectra_table import SPECTRA_KEY

            row[SPECTRA_KEY] = floor_spectra(cases[0].result.history, exc, task.spectra).columns()
        if task.history_path is not None:
            from ..tables import write_table

            write_table(history_frame(cases, exc, cfg.solver.output_dt), task.history_path,
                        {"unit_id": task.unit_id, "configuration": task.configuration})
        row["wall_time_s"] = time.perf_counter() - t0
        return row
    except Exception as exc:  # recorded, and the study goes on
        msg = f"{type(exc).__name__}: {exc}"
        tb = traceback.extract_tb(exc.__traceback__)
        if tb:
            msg += f" (at {Path(tb[-1].filename).name}:{tb[-1].lineno})"
        return failed_row("failed", msg, time.perf_counter() - t0)
