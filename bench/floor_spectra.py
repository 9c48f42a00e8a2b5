"""Section ``floor_spectra``: what floor response spectra cost a run (docs/ground-motions.md).

The default case (20 s of El Centro), each configuration: the run as a sweep makes it (no
history, the exact solver's compiled loop), the run with its output history (what spectra
need: the solver's Python path), and the spectra at the default settings (3 locations, 100
periods, 5 %) from that history. Medians side by side, and the ratio with history to without.
"""

from __future__ import annotations

from typing import Any

from .context import Context, log
from .timing import timed


def section_floor_spectra(ctx: Context) -> dict[str, Any]:
    from rfbi_cli.case.excitation import make_excitation
    from rfbi_cli.case.floor_spectra import floor_spectra
    from rfbi_cli.case.simulate import run_case
    from rfbi_cli.config import load_config
    from rfbi_cli.config.schema import Spectra
    from rfbi_cli.model.system import CONFIGURATIONS

    cfg = load_config()
    exc = make_excitation(cfg)
    spec = Spectra()
    out: dict[str, Any] = {"settings": spec.model_dump(mode="json"), "configurations": {}}
    for conf in CONFIGURATIONS:
        plain, _ = timed(lambda: run_case(cfg, [conf], excitation=exc), ctx.repeats)
        hist, cases = timed(lambda: run_case(cfg, [conf], history=True, excitation=exc), ctx.repeats)
        history = cases[0].result.history
        spectra, _ = timed(lambda: floor_spectra(history, exc, spec), ctx.repeats)
        row = {"run_s": plain, "run_with_history_s": hist, "spectra_s": spectra,
               "history_ratio": hist["median"] / plain["median"], "samples": int(len(history["time"]))}
        out["configurations"][conf] = row
        log(f"floor_spectra {conf}: run {plain['median']:.3f} s, with history {hist['median']:.3f} s "
            f"(x{row['history_ratio']:.2f}), spectra {spectra['median']:.3f} s ({row['samples']} samples)")
    return out
