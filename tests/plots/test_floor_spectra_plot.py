"""rfbi plot-spectra: floor spectra per configuration and location (rfbi_cli/plots/floor_spectra.py)."""

from __future__ import annotations

import itertools

import numpy as np
import pandas as pd
import pytest

from rfbi_cli.errors import InputError
from rfbi_cli.plots.floor_spectra import floor_spectra_figure

from ..conftest import assert_input_error, run_cli

PERIODS = [0.1, 0.3, 1.0]


def _frame(records=("r1",)) -> pd.DataFrame:
    rows = []
    for k, (ts, conf, rec, loc, t) in enumerate(itertools.product(
            [0.2, 1.0], ["fixed", "rotor-rfbi-structure"], records, ["ground", "floor", "mat"], PERIODS)):
        sa = (0.3 if loc == "ground" else 1.0 + ts) * (1 + 0.1 * records.index(rec)) * (1 + t) * (
            1.0 if conf == "fixed" else 0.5)
        rows.append({"case_index": 0, "case_id": "c", "configuration_index": 0, "unit_id": f"{ts}{conf}{rec}",
                     "building.period": ts, "excitation.horizontal.record": rec, "configuration": conf,
                     "location": loc, "damping": 0.05, "period_s": t, "sa_g": sa, "sa_m_s2": sa * 9.81})
    return pd.DataFrame(rows)


def test_one_panel_per_configuration_and_location_a_curve_per_ts_and_the_input_dashed():
    frame = _frame()
    fig, notes = floor_spectra_figure(frame, parameters=["building.period"])
    axes = fig.axes
    assert len(axes) == 4 and not notes  # 2 configurations x (floor, mat): ground is the reference
    titles = [ax.get_title() for ax in axes]
    assert titles[0].startswith("fixed: floor") and titles[1].startswith("fixed: machine mat")
    for ax, (conf, loc) in zip(axes, itertools.product(["fixed", "rotor-rfbi-structure"], ["floor", "mat"])):
        solid = [ln for ln in ax.get_lines() if ln.get_linestyle() == "-"]
        dashed = [ln for ln in ax.get_lines() if ln.get_linestyle() == "--"]
        assert len(solid) == 2 and len(dashed) == 1
        for ln, ts in zip(solid, [0.2, 1.0]):
            want = frame[(frame.configuration == conf) & (frame.location == loc) & (frame["building.period"] == ts)]
            np.testing.assert_allclose(ln.get_ydata(), want.sort_values("period_s")["sa_g"])
        ground = frame[(frame.configuration == conf) & (frame.location == "ground") & (frame["building.period"] == 0.2)]
        np.testing.assert_allclose(dashed[0].get_ydata(), ground.sort_values("period_s")["sa_g"])
    assert fig.legends and fig.legends[0].get_texts()[-1].get_text() == "ground (input)"


def test_several_records_give_the_statistic_with_a_band_and_other_parameters_are_held():
    frame = _frame(("r1", "r2", "r3"))
    fig, _ = floor_spectra_figure(frame, parameters=["building.period", "excitation.horizontal.record"],
                                  statistic="median", locations=["floor"])
    ax = fig.axes[0]
    assert len(fig.axes) == 2 and len(ax.collections) == 2  # a 16-84 band per curve
    vals = frame[(frame.configuration == "fixed") & (frame.location == "floor") & (frame["building.period"] == 0.2)]
    median = vals.groupby("period_s")["sa_g"].apply(lambda s: float(np.exp(np.log(s).mean())))
    np.testing.assert_allclose(ax.get_lines()[0].get_ydata(), median.to_numpy())
    assert "median over the records" in fig._suptitle.get_text()
    # a second swept parameter held at its first value, said so
    two = pd.concat([frame, frame.assign(**{"building.damping": 0.05})]).fillna({"building.damping": 0.02})
    _, notes = floor_spectra_figure(two, parameters=["building.period", "building.damping"], locations=["floor"])
    assert notes == ["building.damping = 0.02"]


def test_bad_choices_are_one_error():
    frame = _frame()
    for kw, needle in (({"damping": 0.02}, "damping ratio of the table"), ({"hue": "nope"}, "swept parameter"),
                       ({"locations": ["roof"]}, "location of the table"), ({"statistic": "mode"}, "mean, median")):
        with pytest.raises(InputError, match=needle):
            floor_spectra_figure(frame, parameters=["building.period"], **kw)


def test_cli_writes_the_figure_and_refuses_a_table_without_spectra(tmp_path):
    from rfbi_cli.plots import save_figure
    from rfbi_cli.study.spec import load_study
    from rfbi_cli.study.spectra_table import read_spectra
    from rfbi_cli.study.sweep import sweep_study

    text = "name: s\nset:\n  excitation.duration: 1.0\nconfigurations: [fixed]\nsweep:\n  building.period: [0.2, 0.5]\n"
    (tmp_path / "bare.yaml").write_text(text)
    (tmp_path / "s.yaml").write_text(text + "spectra: {periods: [0.1, 0.5], locations: [ground, floor]}\n")
    sweep_study(load_study(tmp_path / "bare.yaml"), tmp_path / "bare", jobs=1, progress=False)
    sweep_study(load_study(tmp_path / "s.yaml"), tmp_path / "out", jobs=1, progress=False)
    assert_input_error(run_cli("plot-spectra", str(tmp_path / "bare"), "--out", str(tmp_path / "f.png")),
                       "no floor spectra")
    proc = run_cli("plot-spectra", str(tmp_path / "out"), "--out", str(tmp_path / "f.png"))
    assert proc.returncode == 0 and "wrote" in proc.stdout, proc.stderr
    assert (tmp_path / "f.png").stat().st_size > 1000
    fig, _ = floor_spectra_figure(read_spectra(tmp_path / "out"), parameters=["building.period"])
    for suffix in (".pdf", ".svg"):
        assert save_figure(fig, tmp_path / f"f{suffix}").stat().st_size > 1000


def test_a_long_title_is_wrapped_within_the_figure():
    """A study's long description (studies/suite_floor_spectra.yaml's) widened the figure
    by its one-line title; wrapped, the title stays within the panels' width."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    title = "suite-floor-spectra: " + "floor spectra (2 %, 5 %) at floor N, the mat and the ground " * 4
    fig, _ = floor_spectra_figure(_frame(), parameters=["building.period"], title=title)
    FigureCanvasAgg(fig).draw()
    renderer = fig.canvas.get_renderer()
    head = fig._suptitle.get_window_extent(renderer)
    assert head.width <= fig.bbox.width and "\n" in fig._suptitle.get_text()
