"""Publication quality: resolution and formats, mathtext labels, legends that cover no
axes, shared y limits, Campbell labels that do not overlap, building modes told apart,
and the mode shapes of ``rfbi plot-modes``."""

from __future__ import annotations

import dataclasses
import warnings

import numpy as np
import pandas as pd
import pytest

from rfbi_cli.model.eigen import CriticalSpeed
from rfbi_cli.plots import eigen_figure, history_figure, results_figure, save_figure
from rfbi_cli.plots.common import DPI, axis_label, legend_columns
from rfbi_cli.plots.eigen import LABEL_WIDTH, label_levels
from rfbi_cli.plots.history import runs_from_frame

from .test_plot import CONFS, TS, eigen_frame, history_frame

RECORDS = ["RSN6_IMPVALL.I_I-ELC180-hor1", "RSN1690_NORTH151_SYL360-hor2", "loma_prieta_gilroy_array_1_000"]


def _drawn(fig):
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    FigureCanvasAgg(fig).draw()
    return fig


def _extent(artist, fig):
    return artist.get_window_extent(fig.canvas.get_renderer())


def _overlap(a, b) -> bool:
    return a.x0 < b.x1 and b.x0 < a.x1 and a.y0 < b.y1 and b.y0 < a.y1


def test_png_at_300_dpi_pdf_and_svg(tmp_path):
    from PIL import Image
    from matplotlib.figure import Figure

    fig = Figure(figsize=(2, 1))
    fig.add_subplot().plot([0, 1], [0, 1])
    png = save_figure(fig, tmp_path / "f.png")
    with Image.open(png) as im:
        assert DPI == 300 and im.info["dpi"] == pytest.approx((300, 300), abs=0.5)
        assert im.size[0] >= 2 * 300 * 0.8  # 2 in wide (tight box), at 300 dpi
    assert save_figure(fig, tmp_path / "f.pdf").read_bytes()[:5] == b"%PDF-"
    assert b"<svg" in save_figure(fig, tmp_path / "f.svg").read_bytes()[:500]


def test_labels_are_mathtext_and_render():
    for key, sym in [("building.period", "$T_s$"), ("peak_slip_machine_m", "$s_{R}$"),
                     ("building.total_mass_ratio", "m_{bs}"), ("isolators.machine.mu", r"$\mu_{R}$")]:
        assert sym in axis_label(key), key
        assert "μ" not in axis_label(key) and "ξ" not in axis_label(key)
    from matplotlib.mathtext import MathTextParser

    parser = MathTextParser("path")
    for key in ("building.period", "building.total_mass_ratio", "isolators.machine.mu", "building.damping"):
        parser.parse(axis_label(key))  # raises on bad mathtext


def _records_frame() -> pd.DataFrame:
    rows, case = [], 0
    rng = np.random.default_rng(1)
    for rec in RECORDS:
        for t in (0.2, 0.5, 1.0):
            for ci, conf in enumerate(CONFS):
                rows.append({"case_index": case, "case_id": f"c{case}", "configuration": conf,
                             "configuration_index": ci, "excitation.horizontal.record": rec, TS: t,
                             "peak_disk_acc_g": rng.random(), "status": "ok"})
            case += 1
    return pd.DataFrame(rows)


def test_a_legend_of_long_text_hues_covers_no_axes_and_no_title():
    frame = _records_frame()
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # matplotlib's "constrained layout not applied" and the like
        fig = results_figure(frame, x=TS, y="peak_disk_acc_g", hue="excitation.horizontal.record",
                             facet="configuration", reference="fixed",
                             parameters=["excitation.horizontal.record", TS],
                             title="records: the effect of the record on the peak disk acceleration")
        _drawn(fig)
    legend = _extent(fig.legends[0], fig)
    for ax in fig.get_axes():
        assert not _overlap(legend, _extent(ax, fig)), ax.get_title()
    assert not _overlap(legend, _extent(fig._suptitle, fig))
    # the panels compare: one y range
    assert len({ax.get_ylim() for ax in fig.get_axes()}) == 1


def test_legend_columns_fit_the_figure():
    assert legend_columns(["short"] * 8, 12.0) == 8
    assert legend_columns(["x" * 60] * 8, 12.0) == 2 and legend_columns(["x" * 150] * 8, 12.0) == 1
    assert legend_columns([], 5.0) == 1


def test_history_panels_of_a_row_share_their_y_limits():
    fig = history_figure(runs_from_frame(history_frame(), {}, "h.parquet"))
    axes = np.array(fig.get_axes()).reshape(3, 2)
    for row in axes[:2]:
        assert row[0].get_ylim() == row[1].get_ylim()
    # the fixed run's slip is zero: without sharing its panel would not show the isolated run's range
    assert 0.019 <= axes[1, 0].get_ylim()[1] < 0.05  # the empty panel (no isolator) does not widen it to 1


def test_label_levels_stack_close_labels_only():
    assert label_levels([2611.0, 2630.0], 150.0) == [0, 1]
    assert label_levels([1159.0, 1418.0, 1480.0, 2611.0, 2630.0, 2700.0], 150.0) == [0, 0, 1, 0, 1, 2]
    assert label_levels([500.0, 1000.0, 1500.0], 150.0) == [0, 0, 0]
    assert label_levels([], 1.0) == []


def test_campbell_labels_of_close_critical_speeds_do_not_overlap():
    from rfbi_cli.plots import eigen_results_from_frame

    table = eigen_results_from_frame(eigen_frame("fixed", 2150.0), {}, "x")[0]
    close = [CriticalSpeed(2611.0, 3, 2611.0 / 60, "forward", 1.0), CriticalSpeed(2630.0, 4, 2630.0 / 60, "backward", 1.0),
             CriticalSpeed(1200.0, 2, 20.0, "forward", 0.01)]  # the last: a building mode
    table = dataclasses.replace(table, critical_speeds=close)
    fig = _drawn(eigen_figure([table]))
    ax = fig.get_axes()[0]
    labels = [t for t in ax.texts if t.get_gid() == "critical-speed-label"]
    assert sorted(t.get_text() for t in labels) == ["2611", "2630"]  # the building mode is no critical speed
    boxes = [_extent(t, fig) for t in labels]
    assert not _overlap(boxes[0], boxes[1])
    circled = next(line for line in ax.get_lines() if line.get_label() == "critical speed")
    assert sorted(circled.get_xdata()) == [2611.0, 2630.0]
    assert 0 < LABEL_WIDTH < 0.5


def test_building_modes_drawn_apart_from_the_rotors(tmp_path):
    from rfbi_cli.case.eigen_analysis import run_eigen
    from rfbi_cli.config import load_config
    from rfbi_cli.plots.eigen import OTHER_MODE_STYLE

    res = run_eigen(load_config([], []), np.arange(500.0, 3001.0, 250.0), "rotor-structure-rfbi", jobs=1)
    fig = eigen_figure([res])
    ax = fig.get_axes()[0]
    grey = [line for line in ax.get_lines() if line.get_marker() == OTHER_MODE_STYLE["marker"]]
    assert len(grey) == 1
    frame = res.to_frame()
    shown = frame[(frame["whirl"] != "overdamped") & (frame["damped_frequency_hz"] <= ax.get_ylim()[1])]
    n_other = int((shown["rotor_energy_fraction"] < 0.5).sum())
    assert n_other > 0 and len(grey[0].get_xdata()) == n_other
    # the rotor's points: as many as the rotor's modes shown, coloured by their log decrement
    coloured = sum(len(c.get_offsets()) for c in ax.collections)
    assert coloured == len(shown) - n_other
    values = np.concatenate([c.get_array() for c in ax.collections])
    assert np.allclose(np.sort(values), np.sort(shown.loc[shown["rotor_energy_fraction"] >= 0.5, "log_decrement"]))


# ------------------------------------------------------------------- rfbi plot-modes


def test_mode_shapes_data_stiff_bearings_pin_the_shaft_ends():
    """Very stiff linear bearings at the ends: the shaft is pinned there. Its symmetric
    bending mode is largest at the (central) disk, nearly the pinned-pinned beam's sine;
    its conical (antisymmetric) mode, where the disk tilts, does not move the disk."""
    from rfbi_cli.case.eigen_analysis import MODE_SHAPE_COLUMNS, mode_shapes
    from rfbi_cli.config import load_config
    from rfbi_cli.model.eigen import modes_at
    from rfbi_cli.case.eigen_analysis import eigen_model
    from rfbi_cli.units import rpm_to_rad_s

    stiff = {"type": "linear", "kxx": 1e13, "kyy": 1e13, "cxx": 1e4, "cyy": 1e4}
    cfg = load_config([], [])
    dump = cfg.model_dump()
    dump["machine"]["bearings"] = [{**stiff, "node": 0}, {**stiff, "node": -1}]
    cfg = type(cfg).model_validate(dump)
    frame = mode_shapes(cfg, 880.0, "rotor", 4)
    assert list(frame.columns) == list(MODE_SHAPE_COLUMNS)
    assert frame["mode"].nunique() == 4
    for _, rows in frame.groupby("mode"):
        assert rows["amplitude"].max() == pytest.approx(1.0)
        assert np.allclose(rows["amplitude"], np.hypot(np.hypot(rows.ux_real, rows.ux_imag),
                                                       np.hypot(rows.uy_real, rows.uy_imag)))
    at_disk = frame[frame["feature"] == "disk"].set_index("mode")["amplitude"]
    bending = frame[frame["mode"] == at_disk.idxmax()].sort_values("position_m")
    z = bending["position_m"].to_numpy()
    amp = bending["amplitude"].to_numpy()
    assert amp[0] < 1e-3 and amp[-1] < 1e-3  # pinned at the bearings
    assert z[np.argmax(amp)] == pytest.approx(z[-1] / 2, abs=z[-1] / 20)
    assert np.allclose(amp, amp[::-1], atol=1e-3)  # symmetric disk and bearings
    assert np.corrcoef(amp, np.sin(np.pi * z / z[-1]))[0, 1] > 0.98
    conical = frame[frame["mode"] == at_disk.idxmin()].sort_values("position_m")
    assert at_disk.min() < 1e-3 and conical["amplitude"].max() == pytest.approx(1.0)
    assert np.allclose(conical["amplitude"].to_numpy(), conical["amplitude"].to_numpy()[::-1], atol=1e-3)
    assert set(bending["feature"]) == {"", "disk", "bearing"}
    # the frequencies are the eigen analysis's
    m = modes_at(eigen_model(cfg, "rotor"), rpm_to_rad_s(880.0))
    assert frame.groupby("mode")["damped_frequency_hz"].first().tolist() == pytest.approx(
        [m.damped_frequency_hz[k - 1] for k in frame["mode"].unique()])


def test_plot_modes_cli_writes_the_figure_and_the_table(tmp_path, cli):
    out, table = tmp_path / "modes.pdf", tmp_path / "modes.csv"
    proc = cli("plot-modes", "--rpm", "2300", "--modes", "3", "--out", str(out), "--table", str(table))
    assert proc.returncode == 0, proc.stderr
    assert out.read_bytes()[:5] == b"%PDF-"
    frame = pd.read_csv(table)
    assert frame["mode"].nunique() == 3 and (frame["rpm"] == 2300).all()
    from rfbi_cli.plots import mode_shapes_figure

    fig = mode_shapes_figure(frame)
    axes = fig.get_axes()
    assert len(axes) == 3 and len({ax.get_ylim() for ax in axes}) == 1
    assert all(ax.get_title().startswith(f"mode {k}:") for ax, k in zip(axes, frame["mode"].unique()))


def test_input_spectra_legend_of_a_suite_covers_no_spectrum():
    """rfbi spectra --plot: the legend of a whole suite (8 long record names, the band, the
    mean, the target, the range) below the panel, clear of the axes and the title."""
    from rfbi_cli.motions.scaling import ScalingRule
    from rfbi_cli.motions.suite import library_suite
    from rfbi_cli.motions.suite_spectra import suite_spectra
    from rfbi_cli.motions.targets import parse_target
    from rfbi_cli.plots.spectra import spectra_figure

    result = suite_spectra(library_suite(), [0.05, 0.1, 0.2, 0.5, 1.0, 2.0, 4.0], [0.05],
                           parse_target("asce7:sds=1.0,sd1=0.6,tl=8"),
                           ScalingRule("lsq", t_lo=0.1, t_hi=2.0, bounds=(0.25, 15.0)))
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        fig = spectra_figure(result)
        _drawn(fig)
    legend = _extent(fig.legends[0], fig)
    assert len(fig.legends[0].get_texts()) == 8 + 4
    (ax,) = fig.get_axes()
    assert not _overlap(legend, _extent(ax, fig)) and not _overlap(legend, _extent(ax.title, fig))
