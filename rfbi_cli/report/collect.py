"""What ``rfbi report`` runs: every study (resumed through ``sweep_study``) and the eigen analysis."""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
import pandas as pd

from ..case.eigen_analysis import EIGEN_CONFIGURATIONS
from ..errors import InputError
from ..model.eigen import EigenResult

#: The paper's Figure 10 case: T_s = 0.2 s, mu = 0.1.
EIGEN_SET = ("building.period=0.2", "isolators.machine.mu=0.1", "isolators.building.mu=0.1")
#: Parameters a study may fix with ``set`` that the findings read as columns.
CONSTANT_COLUMNS = ("isolators.machine.mu", "isolators.building.mu", "building.period", "machine.shaft.ei_scale")

#: Supplementary studies the report writes and runs beside the shipped ones (name -> study
#: text). None today: the shipped studies run the paper's own cases.
SUPPLEMENTARY: dict[str, str] = {}

#: Shipped studies the report reruns with the shaft of the ``other_shaft`` study (its ``set``
#: merged into theirs), as supplementary studies named ``other_shaft_<name>``: the secondary
#: reading of the finding F10-other-shaft.
OTHER_SHAFT_RERUNS = ("mass_ratio", "shaft_flexibility", "bearing_damping", "bearing_rigidity")
OTHER_SHAFT = "other_shaft"

Log = Callable[[str], None] | None

if TYPE_CHECKING:
    from ..study.sweep import SweepSummary


@dataclass
class StudyRun:
    """One study's table after its sweep, and what the sweep did."""

    name: str
    file: Path
    out_dir: Path
    frame: pd.DataFrame
    metadata: dict[str, Any]
    sweep: "SweepSummary"  # rows, units, ran, reused, failed, wall_time_s of the sweep
    statuses: dict[str, int] = field(default_factory=dict)  # of every row in the table
    supplementary: bool = False


def study_files(studies: Path) -> list[Path]:
    """The study files of a directory (sorted), or the one file given."""
    studies = Path(studies)
    if studies.is_file():
        return [studies]
    if not studies.is_dir():
        raise InputError("no such study directory or file", str(studies))
    files = sorted(p for p in studies.iterdir() if p.suffix in (".yaml", ".yml") and not p.name.startswith("."))
    if not files:
        raise InputError("no study files (*.yaml) here", str(studies))
    return files


def _with_constants(frame: pd.DataFrame, study: Any) -> pd.DataFrame:
    """Add the fixed (``set``) values the findings read as columns."""
    if not study.cases:
        return frame
    cfg = study.case_config(study.cases[0]).model_dump(mode="json")
    for key in CONSTANT_COLUMNS:
        if key in frame.columns:
            continue
        node: Any = cfg
        for part in key.split("."):
            node = node.get(part) if isinstance(node, dict) else None
        if isinstance(node, (int, float)):
            frame[key] = float(node)
    return frame


def run_studies(files: Sequence[Path], results_dir: Path, *, executor: str = "process", jobs: int | None = None,
                scheduler: str | None = None, force: bool = False, progress: bool = False,
                log: Log = None) -> tuple[dict[str, StudyRun], bool]:
    """Sweep (or resume) every study into ``results_dir/<name>``, then the supplementary ones.

    Returns
    -------
    runs : dict
        Study name -> :class:`StudyRun`.
    interrupted : bool
        True when a sweep was interrupted (the later ones did not run).
    """
    from ..study.spec import load_study
    from ..study.store import ResultStore
    from ..study.sweep import sweep_study

    studies = [(load_study(f), False) for f in files]  # every file checked before anything runs
    supp_dir = results_dir / "supplementary"
    for name, text in {**SUPPLEMENTARY, **other_shaft_reruns([s for s, _ in studies])}.items():
        path = supp_dir / f"{name}.yaml"
        if not path.exists() or path.read_text() != text:
            supp_dir.mkdir(parents=True, exist_ok=True)
            path.write_text(text)
        studies.append((load_study(path), True))
    runs: dict[str, StudyRun] = {}
    for study, supp in studies:
        out = results_dir / study.name
        if log:
            log(f"report: {study.name}: {len(study.cases)} cases -> {out}")
        s = sweep_study(study, out, executor=executor, jobs=jobs, scheduler=scheduler, force=force, progress=progress)
        if s.interrupted:
            return runs, True
        store = ResultStore(out)
        frame = _with_constants(store.read(), study)
        runs[study.name] = StudyRun(study.name, study.path, out, frame, store.metadata(), s,
                                    frame["status"].value_counts().to_dict(), supp)
    return runs, False


def other_shaft_reruns(studies: Sequence[Any]) -> dict[str, str]:
    """The texts of the studies of :data:`OTHER_SHAFT_RERUNS` with the ``set`` of the
    ``other_shaft`` study merged into theirs, named ``other_shaft_<name>`` (none without
    ``other_shaft``)."""
    import yaml

    by_name = {s.name: s for s in studies}
    if OTHER_SHAFT not in by_name:
        return {}
    shaft = dict(by_name[OTHER_SHAFT].spec.set)
    out = {}
    for name in OTHER_SHAFT_RERUNS:
        if name not in by_name:
            continue
        data = yaml.safe_load(by_name[name].text)
        data["name"] = f"{OTHER_SHAFT}_{name}"
        data["description"] = f"{data.get('description', name)}; the second shaft of the same threshold"
        data["set"] = {**(data.get("set") or {}), **shaft}
        out[data["name"]] = (f"# Written by rfbi report: studies/{by_name[name].path.name} with the shaft of "
                             f"studies/{by_name[OTHER_SHAFT].path.name}.\n" + yaml.safe_dump(data, sort_keys=False))
    return out


def _symmetric(model: Any) -> Any:
    """The same model with its stiffness symmetrised, (K + K^T)/2: the bearings' cross-coupled
    (circulatory) stiffness removed, everything else kept."""

    def matrices(omega: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        M, C, K = model.matrices(omega)
        return M, C, 0.5 * (K + K.T)

    return replace(model, matrices=matrices)


def run_eigen_set(results_dir: Path, rpm: np.ndarray, log: Log = None
                  ) -> tuple[dict[str, EigenResult], dict[str, EigenResult], dict[str, Any]]:
    """The eigen analysis of the rotor and the four configurations at T_s = 0.2 s, mu = 0.1,
    and of the same models with symmetrised stiffness; mode tables go to ``results_dir/eigen``.

    Returns
    -------
    eigen, symmetric : dict
        Configuration -> :class:`~rfbi_cli.model.eigen.EigenResult`.
    info : dict
        The overrides and the speed grid.
    """
    from ..config import load_config
    from ..case.eigen_analysis import analyse_case, eigen_model
    from ..threads import one_blas_thread

    cfg = load_config([], list(EIGEN_SET))
    eigen: dict[str, EigenResult] = {}
    symmetric: dict[str, EigenResult] = {}
    out = results_dir / "eigen"
    for conf in EIGEN_CONFIGURATIONS:
        if log:
            log(f"report: eigen {conf}: {len(rpm)} speeds")
        model = eigen_model(cfg, conf)
        with one_blas_thread():
            eigen[conf] = analyse_case(cfg, model, rpm)
            symmetric[conf] = analyse_case(cfg, _symmetric(model), rpm)
        eigen[conf].write_modes(out / f"{conf}.parquet")
        symmetric[conf].write_modes(out / f"{conf}-symmetric-stiffness.parquet")
    info = {"set": list(EIGEN_SET), "rpm": [float(rpm[0]), float(rpm[-1])], "n_speeds": len(rpm),
            "step_rpm": float(rpm[1] - rpm[0]) if len(rpm) > 1 else None}
    return eigen, symmetric, info


#: The time-domain threshold check of the report: range [rpm], bracket [rpm], free decay [s],
#: record length [s] (None: the config's, 20 s of El Centro).
TIME_THRESHOLD: dict[str, Any] = {"low": 1500.0, "high": 2600.0, "tolerance": 10.0, "tail": 10.0, "duration": None}


def run_stability_set(results_dir: Path, rpm: np.ndarray, log: Log = None,
                      time_check: Mapping[str, Any] | None = None) -> dict[str, Any]:
    """The threshold speed of each configuration at the Figure 10 case two other ways: the eigen
    analysis under every linearisation of the isolators, and the time-domain check (a run
    of the record and a free-decay tail, bisected in rpm). Cached in
    ``results_dir/eigen/stability.json`` (recomputed when its inputs change).

    Returns
    -------
    dict
        ``linearised``: {configuration: {linearisation: threshold rpm or status}};
        ``time``: {configuration: {"low", "high", "status", "runs"}}; ``settings``.
    """
    import json

    from ..case.eigen_analysis import analyse_case, eigen_model
    from ..case.threshold import configs_at, time_threshold
    from ..config import load_config
    from ..model.isolators import LINEARISATIONS
    from ..model.system import CONFIGURATIONS
    from ..threads import one_blas_thread

    check = {**TIME_THRESHOLD, **(time_check or {})}
    settings = {"set": list(EIGEN_SET), "rpm": [float(rpm[0]), float(rpm[-1]), len(rpm)], **check}
    path = results_dir / "eigen" / "stability.json"
    if path.is_file():
        cached = json.loads(path.read_text())
        if cached.get("settings") == settings:
            return cached
    cfg = load_config([], list(EIGEN_SET))
    linearised: dict[str, dict[str, Any]] = {}
    for conf in CONFIGURATIONS:
        if conf == "fixed":
            continue
        linearised[conf] = {}
        for lin in LINEARISATIONS:
            if log:
                log(f"report: eigen {conf} linearised {lin}")
            with one_blas_thread():
                t = analyse_case(cfg, eigen_model(cfg, conf, lin), rpm).threshold
            linearised[conf][lin] = t.rpm if t.rpm is not None else t.status
    timed: dict[str, Any] = {}
    extra = [] if check["duration"] is None else [f"excitation.duration={check['duration']:g}"]
    cfg_at = configs_at([], list(EIGEN_SET) + extra)
    for conf in CONFIGURATIONS:
        if log:
            log(f"report: time-domain threshold {conf}")
        r = time_threshold(cfg_at, conf, check["low"], check["high"], tolerance=check["tolerance"], tail=check["tail"])
        timed[conf] = {"low": r.low, "high": r.high, "status": r.status, "summary": r.summary(),
                       "runs": [[t.rpm, t.bounded, t.status, t.decay] for t in r.trials]}
    out = {"settings": settings, "linearised": linearised, "time": timed}
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(out, indent=1, default=float))
    return out


def shaft_checks(rpm: np.ndarray, overrides: Sequence[str] = ()) -> dict[str, Any]:
    """What the findings need to know about a shaft: the threshold of ``rotor-structure-rfbi`` at
    the Figure 10 case (linearised ``slide+``, the paper's) and the whirl frequencies of the
    rotor on a rigid base at its operating speed (``machine.speed_rpm``).

    Parameters
    ----------
    rpm : ndarray
        Speeds of the threshold search [rpm].
    overrides : sequence of str
        ``KEY=VALUE`` overrides of the shaft (a study's ``set``), over :data:`EIGEN_SET`.

    Returns
    -------
    dict
        ``threshold_rpm`` (None when stable over ``rpm``), ``rpm`` (the operating speed),
        ``frequencies_hz`` (the rotor's lowest eight whirl frequencies there, ascending,
        overdamped modes left out), ``overrides``.
    """
    from ..case.eigen_analysis import analyse_case, eigen_model
    from ..config import load_config
    from ..threads import one_blas_thread

    cfg = load_config([], list(EIGEN_SET) + list(overrides))
    speed = float(cfg.machine.speed_rpm)
    with one_blas_thread():
        thr = analyse_case(cfg, eigen_model(cfg, "rotor-structure-rfbi"), rpm).threshold
        rotor = analyse_case(cfg, eigen_model(cfg, "rotor"), np.array([speed]))
    f = np.asarray(rotor.modes[0].damped_frequency_hz, float)
    return {"threshold_rpm": thr.rpm, "rpm": speed, "frequencies_hz": sorted(float(v) for v in f[f > 0])[:8],
            "overrides": list(overrides)}


def study_overrides(run: StudyRun) -> list[str]:
    """The ``set`` of a study's file as ``KEY=VALUE`` overrides."""
    from ..study.spec import load_study

    return [f"{k}={v}" for k, v in load_study(run.file).spec.set.items()]
