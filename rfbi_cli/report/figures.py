"""The report's figures: the paper's Figures 4-11 redrawn from this tool's results."""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import pandas as pd

from ..plots import HistoryRun, eigen_figure, history_figure, results_figure, save_figure
from ..plots.history import runs_from_frame
from ..plots.results import study_title
from .findings import MACHINE_ISOLATED, MU, PEAK, SLIP, TS


@dataclass
class FigureRef:
    """A figure written for the report."""

    file: str
    caption: str
    study: str


def _spectrum(run: Any, out: Path, name: str, caption: str, *, title_extra: str = "", where: Mapping[str, Any] | None = None,
              **kw: Any) -> FigureRef:
    frame = run.frame
    for key, values in (where or {}).items():
        frame = frame[frame[key].isin(values)]
    fig = results_figure(frame, parameters=run.metadata.get("parameters", []),
                         title=study_title(run.metadata, run.name) + title_extra, source=str(run.out_dir), **kw)
    save_figure(fig, out / name)
    return FigureRef(name, caption, run.name)


def _friction(run: Any, out: Path) -> list[FigureRef]:
    return [
        _spectrum(run, out, "friction-disk-acceleration.png",
                  "Figure 4: peak disk acceleration against T_s for mu_R = mu_s = 0.01-0.20; `fixed` dashed in every panel.",
                  x=TS, y=PEAK, hue=MU),
        _spectrum(run, out, "friction-machine-slip.png",
                  "Figure 5: peak machine slip s_R against T_s, the two configurations with a machine isolator.",
                  x=TS, y=SLIP, hue=MU, reference=None, where={"configuration": list(MACHINE_ISOLATED)}),
    ]


def _mass_ratio(prefix: str, basis: str) -> Callable[[Any, Path], list[FigureRef]]:
    def make(run: Any, out: Path) -> list[FigureRef]:
        refs = []
        for t in sorted(run.frame[TS].unique()):
            refs.append(_spectrum(run, out, f"{prefix}-Ts-{t:g}.png",
                                  f"Figure 6: peak disk acceleration against the mass ratio (m_bs + sum m_i)/m_R at "
                                  f"T_s = {t:g} s ({basis}).",
                                  title_extra=f" (T_s = {t:g} s)", where={TS: [t]}, x="building.total_mass_ratio",
                                  y=PEAK, hue=MU))
        return refs

    return make


def _scaled(param: str, name: str, caption: str) -> Callable[[Any, Path], list[FigureRef]]:
    """One figure per friction coefficient of the study (the paper's 0.01 and 0.20)."""
    def make(run: Any, out: Path) -> list[FigureRef]:
        mus = sorted(run.frame[MU].dropna().unique()) if MU in run.frame.columns else []
        if len(mus) <= 1:
            at = f" (mu = {mus[0]:g})" if mus else ""
            return [_spectrum(run, out, f"{name}.png", caption + at + ".", x=TS, y=PEAK, hue=param)]
        return [_spectrum(run, out, f"{name}-mu-{m:g}.png", f"{caption} (mu_R = mu_s = {m:g}).",
                          title_extra=f" (mu = {m:g})", where={MU: [m]}, x=TS, y=PEAK, hue=param) for m in mus]

    return make


def _speed(run: Any, out: Path) -> list[FigureRef]:
    runs: list[HistoryRun] = []
    for _, row in run.frame.sort_values("machine.speed_rpm").iterrows():
        path = run.out_dir / "histories" / f"{row['unit_id']}.parquet"
        if not path.is_file():
            continue
        label = f"{row['configuration']}, {row['machine.speed_rpm']:g} rpm"
        if row["status"] != "ok":
            label += f" ({row['status']})"
        runs += runs_from_frame(pd.read_parquet(path), {}, str(path), [row["configuration"]], label)
    if not runs:
        return []
    fig = history_figure(runs, title=study_title(run.metadata, run.name))
    save_figure(fig, out / "speed-histories.png")
    return [FigureRef("speed-histories.png", "Figure 11: disk acceleration, building slip and isolator phases against "
                      "time at 1200 and 2300 rpm (`rotor-structure-rfbi`, T_s = 0.2 s, mu_s = 0.1).", run.name)]


def _other_shaft(run: Any, out: Path) -> list[FigureRef]:
    return [_spectrum(run, out, "other-shaft-disk-acceleration.png",
                      "Figure 4 with a second shaft of the same threshold speed (0.30 m across, 2.945 m long): peak "
                      "disk acceleration against T_s for mu_R = mu_s = 0.01-0.20; `fixed` dashed in every panel.",
                      x=TS, y=PEAK, hue=MU)]


#: Study name -> the function drawing its figures.
STUDY_FIGURES: dict[str, Callable[[Any, Path], list[FigureRef]]] = {
    "friction": _friction,
    "mass_ratio": _mass_ratio("mass-ratio", "T_s of the bare building"),
    "mass_ratio_loaded": _mass_ratio("mass-ratio-loaded", "T_s of the building with the machine on board"),
    "shaft_flexibility": _scaled("machine.shaft.ei_scale", "shaft-flexibility",
                                 "Figure 7: peak disk acceleration with EI and EI/100"),
    "bearing_rigidity": _scaled("machine.bearing_stiffness_scale", "bearing-rigidity",
                                "Figure 8: peak disk acceleration with the bearing stiffness K and K/100"),
    "bearing_damping": _scaled("machine.bearing_damping_scale", "bearing-damping",
                               "Figure 9: peak disk acceleration with the bearing damping C and C/3"),
    "speed": _speed,
    "other_shaft": _other_shaft,
}


def study_figures(runs: Mapping[str, Any], out: Path) -> list[FigureRef]:
    """Every figure of the studies the report knows how to draw, in the paper's order."""
    refs: list[FigureRef] = []
    for name, make in STUDY_FIGURES.items():
        if name in runs:
            refs += make(runs[name], out)
    return refs


def eigen_figures(eigen: Mapping[str, Any], out: Path) -> list[FigureRef]:
    """Figure 10: Campbell diagrams and the stability plot of the five models."""
    if not eigen:
        return []
    fig = eigen_figure(list(eigen.values()), title="Eigen analysis at T_s = 0.2 s, mu = 0.1 (Figure 10)")
    save_figure(fig, out / "eigen-campbell-stability.png")
    return [FigureRef("eigen-campbell-stability.png",
                      "Figure 10: Campbell diagrams (whirl frequency against speed; forward red, backward blue, the 1X "
                      "line dashed, critical speeds circled, the threshold speed dotted) and the largest real part of "
                      "the eigenvalues against speed (the stability plot).", "eigen")]
