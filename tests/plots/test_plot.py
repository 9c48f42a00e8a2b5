"""The plots: figures inspected as matplotlib objects, files written, bad input refused."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pandas as pd
import pyarrow as pa
import pytest
from matplotlib.collections import PolyCollection

from rfbi_cli.cli.app import main
from rfbi_cli.errors import InputError
from rfbi_cli.plots import (
    axis_label, eigen_figure, eigen_results_from_frame, history_figure, load_results, results_figure, save_figure,
)
from rfbi_cli.model.eigen import critical_from_table, threshold_from_table
from rfbi_cli.plots.history import runs_from_frame, stop_time
from rfbi_cli.study.store import ResultStore

from ..conftest import assert_input_error

CONFS = ["fixed", "rotor-structure-rfbi", "rotor-rfbi-structure", "rotor-rfbi-structure-rfbi"]
TS, MU, MUS = "building.period", "isolators.machine.mu", "isolators.building.mu"


def friction_frame(periods=(0.1, 0.5, 1.0, 2.0), mus=(0.01, 0.1, 0.2)) -> pd.DataFrame:
    """A small friction-like table: mu_R = mu_s zipped, fixed independent of mu."""
    rows, case = [], 0
    for t in periods:
        for m in mus:
            for ci, conf in enumerate(CONFS):
                fixed = 1.0 / (1.0 + t)
                peak = fixed if conf == "fixed" else fixed * (0.2 + 2.0 * m)
                rows.append({"case_index": case, "case_id": f"c{case}", "configuration": conf,
                             "configuration_index": ci, "unit_id": f"u{case}-{ci}", TS: t, MU: m, MUS: m,
                             "peak_disk_acc_g": peak, "peak_slip_machine_m": 0.05 / (1 + 10 * m) if "rfbi-structure" in conf else 0.0,
                             "bounded": True, "status": "ok", "message": ""})
            case += 1
    return pd.DataFrame(rows)


def write_store(path, frame: pd.DataFrame, name: str = "friction", parameters=(TS, MU, MUS)) -> None:
    schema = pa.Schema.from_pandas(frame, preserve_index=False)
    meta = {"study_name": name, "study_text": f"name: {name}\ndescription: a test study\n",
            "parameters": list(parameters), "configurations": CONFS}
    ResultStore(path).write(frame.to_dict("records"), schema, meta)


@pytest.fixture
def rfbi(capsys):
    """``rfbi ARGS`` through the console entry point, in this process (fast; the exit code
    and stderr as a user sees them)."""
    def run(*args: str) -> subprocess.CompletedProcess:
        capsys.readouterr()
        old, sys.argv = sys.argv, ["rfbi", *args]
        code = 0
        try:
            main()
        except SystemExit as exc:
            code = exc.code if isinstance(exc.code, int) else 1
        finally:
            sys.argv = old
        out, err = capsys.readouterr()
        return subprocess.CompletedProcess(args, code, out, err)

    return run


def line_labels(ax) -> list[str]:
    return [ln.get_label() for ln in ax.get_lines()]


# ------------------------------------------------------------------- rfbi plot

def test_spectrum_has_a_panel_per_isolated_configuration_with_fixed_in_each():
    fig = results_figure(friction_frame(), x=TS, y="peak_disk_acc_g", hue=MU, parameters=[TS, MU, MUS],
                         title="friction: a test")
    axes = fig.get_axes()
    assert [ax.get_title() for ax in axes] == CONFS[1:]
    for ax in axes:
        labels = line_labels(ax)
        assert labels.count("fixed") == 1            # one dashed reference: fixed does not depend on mu
        assert len(labels) == 1 + 3                  # fixed + one curve per mu
        ref = ax.get_lines()[labels.index("fixed")]
        assert ref.get_linestyle() == "--"
        assert ax.get_xlabel() == "building period $T_s$ [s]"
        np.testing.assert_allclose(ref.get_xdata(), [0.1, 0.5, 1.0, 2.0])
    assert axes[0].get_ylabel() == "peak disk acceleration [g]"
    legend = [t.get_text() for t in fig.legends[0].get_texts()]
    assert legend[0] == "fixed"
    assert "$\\mu_{R}$ = 0.01, $\\mu_{s}$ = 0.01" in legend      # the zipped parameter is named too
    assert fig._suptitle.get_text() == "friction: a test"


def test_reference_drawn_per_hue_when_it_depends_on_it():
    frame = friction_frame()
    frame.loc[frame["configuration"] == "fixed", "peak_disk_acc_g"] *= 1 + frame[MU]
    fig = results_figure(frame, x=TS, y="peak_disk_acc_g", hue=MU, parameters=[TS, MU, MUS])
    labels = line_labels(fig.get_axes()[0])
    assert sum(lab.startswith("fixed, $\\mu_{R}$") for lab in labels) == 3


def test_no_reference_and_one_panel_options():
    frame = friction_frame()
    fig = results_figure(frame, x=TS, y="peak_disk_acc_g", hue=MU, reference=None, parameters=[TS, MU, MUS])
    assert len(fig.get_axes()) == 4 and "fixed" not in line_labels(fig.get_axes()[0])
    one = results_figure(frame[frame["configuration"] == "fixed"], x=TS, y="peak_disk_acc_g", hue=MU,
                         facet=None, parameters=[TS, MU, MUS])
    assert len(one.get_axes()) == 1


def test_axis_labels_take_units_from_the_names():
    assert axis_label("peak_slip_machine_m") == "peak machine slip $s_{R}$ [m]"
    assert axis_label("peak_disk_acc_m_s2") == "peak disk acceleration [m/s²]"
    assert axis_label("isolators.machine.mu") == "$\\mu_{R}$"
    assert axis_label("machine.speed_rpm") == "speed [rpm]"


def test_a_varying_parameter_not_plotted_is_refused():
    frame = friction_frame()
    with pytest.raises(InputError, match=r"varies isolators.machine.mu .*--where"):
        results_figure(frame, x=TS, y="peak_disk_acc_g", hue=None, parameters=[TS, MU, MUS])


def test_plot_cli_writes_png_and_svg(tmp_path, cli):
    write_store(tmp_path / "friction", friction_frame())
    png, svg = tmp_path / "f.png", tmp_path / "f.svg"
    p = cli("plot", str(tmp_path / "friction"), "--hue", MU, "--out", str(png))
    assert p.returncode == 0, p.stderr
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    p = cli("plot", str(tmp_path / "friction"), "--y", "peak_slip_machine_m", "--hue", MU, "--reference", "none",
            "--where", "configuration=rotor-rfbi-structure,rotor-rfbi-structure-rfbi", "--out", str(svg))
    assert p.returncode == 0, p.stderr
    assert b"<svg" in svg.read_bytes()[:400]


def test_plot_bad_input_is_one_line_exit_2(tmp_path, rfbi):
    write_store(tmp_path / "friction", friction_frame())
    assert_input_error(rfbi("plot", str(tmp_path / "nothing")), "nothing", "no such results")
    (tmp_path / "empty").mkdir()
    assert_input_error(rfbi("plot", str(tmp_path / "empty")), "no results table")
    assert_input_error(rfbi("plot", str(tmp_path / "friction"), "--x", "building.perod", "--hue", MU),
                       "--x", "did you mean 'building.period'?")
    assert_input_error(rfbi("plot", str(tmp_path / "friction"), "--y", "peak_disk_ac_g", "--hue", MU),
                       "--y", "did you mean 'peak_disk_acc_g'?")
    assert_input_error(rfbi("plot", str(tmp_path / "friction"), "--hue", MU, "--out", str(tmp_path / "f.jpg")),
                       ".png, .pdf or .svg")
    assert_input_error(rfbi("plot", str(tmp_path / "friction"), "--hue", MU, "--where", "building.period=7"),
                       "no rows with building.period = 7")


def test_load_results_reads_a_directory_and_its_metadata(tmp_path):
    write_store(tmp_path / "friction", friction_frame())
    frame, meta = load_results(tmp_path / "friction")
    assert len(frame) == 48 and meta["study_name"] == "friction"


# ------------------------------------------------------------------- rfbi plot-eigen

def eigen_frame(configuration: str, threshold: float) -> pd.DataFrame:
    """A synthetic mode table: a forward mode rising, a backward one falling, max Re crossing 0."""
    rows = []
    for r in np.arange(500.0, 3001.0, 250.0):
        mr = (r - threshold) / 1000.0
        for k, (f, w) in enumerate([(12.0, "planar"), (20.0 + r / 200.0, "forward"), (30.0 - r / 300.0, "backward"),
                                    (0.0, "overdamped")], start=1):
            rows.append({"configuration": configuration, "rpm": r, "mode": k, "damped_frequency_hz": f,
                         "whirl": w, "max_real_part": mr, "one_x_hz": r / 60.0})
    return pd.DataFrame(rows)


def test_threshold_and_critical_speeds_from_a_table():
    t = eigen_results_from_frame(eigen_frame("fixed", 2150.0), {}, "x.parquet")[0]
    assert t.threshold.status == "found" and t.threshold.rpm == pytest.approx(2150.0)
    crit = critical_from_table(t.to_frame())
    assert [c["mode"] for c in crit] == [1, 3, 2]   # 12 Hz at 720 rpm, the backward mode, the forward one
    np.testing.assert_allclose([c["rpm"] for c in crit], [720.0, 1500.0, 12000.0 / 7.0])
    assert crit[0]["rpm"] == pytest.approx(720.0)
    assert threshold_from_table(pd.DataFrame({"rpm": [1.0, 2.0], "max_real_part": [-1.0, -0.5]})) == (None, "stable")


def test_eigen_figure_campbell_and_stability(tmp_path):
    tables = [eigen_results_from_frame(eigen_frame(c, thr), {}, "x")[0]
              for c, thr in [("fixed", 2150.0), ("rotor-rfbi-structure", 1990.0)]]
    fig = eigen_figure(tables)
    axes = fig.get_axes()
    assert len(axes) == 4  # two Campbell diagrams, the log decrement's colour bar, the stability plot
    assert [ax.get_title() for ax in axes[:2]] == ["fixed", "rotor-rfbi-structure"]
    assert "log decrement" in axes[2].get_ylabel()
    for ax in axes[:2]:
        labels = line_labels(ax)
        assert {"1X (rpm/60)", "critical speed"} <= set(labels)
        assert ax.get_xlabel() == "speed [rpm]"
        # the modes: one scatter per whirl direction, coloured by the log decrement
        assert len(ax.collections) >= 2 and all(c.get_array() is not None for c in ax.collections)
    stab = axes[3]
    assert stab.get_ylabel() == "largest $\\mathrm{Re}(\\lambda)$ [1/s]"
    labels = line_labels(stab)
    assert "fixed (threshold 2150 rpm)" in labels and "rotor-rfbi-structure (threshold 1990 rpm)" in labels
    assert "$\\mathrm{Re}(\\lambda) = 0$: stability limit" in labels
    legend = [t.get_text() for t in fig.legends[0].get_texts()]
    assert "threshold speed" in legend and "critical speed" in legend
    save_figure(fig, tmp_path / "e.svg")
    assert (tmp_path / "e.svg").stat().st_size > 1000


def test_plot_eigen_cli_from_rfbi_eigen(tmp_path, rfbi):
    modes = tmp_path / "rotor.parquet"
    p = rfbi("eigen", "--rpm", "500:3000:500", "--out", str(modes), "--quiet")
    assert p.returncode == 0, p.stderr
    p = rfbi("plot-eigen", str(modes), "--out", str(tmp_path / "rotor.png"))
    assert p.returncode == 0, p.stderr
    assert (tmp_path / "rotor.png").read_bytes()[:4] == b"\x89PNG"


def test_plot_eigen_refuses_a_table_without_the_columns(tmp_path, rfbi):
    bad = tmp_path / "bad.parquet"
    pd.DataFrame({"rpm": [1000.0], "something": [1.0]}).to_parquet(bad)
    assert_input_error(rfbi("plot-eigen", str(bad)), "bad.parquet", "not an eigen mode table",
                       "damped_frequency_hz", "max_real_part")
    assert_input_error(rfbi("plot-eigen", str(tmp_path / "missing.parquet")), "no such eigen table")


# ------------------------------------------------------------------- rfbi plot-history

#: The history columns named before they carried their units (an older file's).
OLD_HISTORY_NAMES = {"ground_acc_x_m_s2": "ground_acc_x", "disk_acc_m_s2": "disk_acc", "slip_machine_m": "slip_machine",
                     "slip_building_m": "slip_building"}


def history_frame(old_names: bool = False) -> pd.DataFrame:
    t = np.arange(0.0, 2.0 + 1e-9, 0.01)
    parts = []
    for conf, locked_m, locked_s in [("fixed", True, True), ("rotor-rfbi-structure-rfbi", False, False)]:
        phase = np.where(np.sin(7 * t) > 0, "slip+", "stick")
        parts.append(pd.DataFrame({
            "configuration": conf, "time_s": t, "ground_acc_x_m_s2": np.sin(5 * t), "disk_acc_m_s2": 3 * np.sin(5 * t),
            "slip_machine_m": 0.0 if locked_m else 0.01 * t, "slip_building_m": 0.0 if locked_s else -0.01 * t,
            "phase_machine": "locked" if locked_m else phase, "phase_building": "locked" if locked_s else "stick"}))
    frame = pd.concat(parts, ignore_index=True)
    return frame.rename(columns=OLD_HISTORY_NAMES) if old_names else frame


def test_history_figure_rows_and_columns():
    runs = runs_from_frame(history_frame(), {}, "h.parquet")
    fig = history_figure(runs)
    axes = fig.get_axes()
    assert len(axes) == 6                                    # 3 rows x 2 runs
    assert [axes[i].get_title() for i in (0, 1)] == ["fixed", "rotor-rfbi-structure-rfbi"]
    assert axes[0].get_ylabel() == "absolute acceleration [g]"
    assert set(line_labels(axes[0])) == {"disk", "ground"}
    np.testing.assert_allclose(axes[0].get_lines()[0].get_ydata().max(), 3 / 9.81, rtol=1e-3)
    assert line_labels(axes[3]) == ["machine $s_{R}$", "building $s_{s}$"]  # slips of the isolated run
    strip = axes[5]
    assert [t.get_text() for t in strip.get_yticklabels()] == ["machine $s_{R}$", "building $s_{s}$"]
    assert any(isinstance(c, PolyCollection) for c in strip.collections)
    assert axes[4].get_xlabel() == "time [s]"
    # one legend, the figure's, below the axes: the curves' entries and the phases
    assert len(fig.legends) == 1 and all(ax.get_legend() is None for ax in axes)
    assert {t.get_text() for t in fig.legends[0].get_texts()} == {
        "disk", "ground", "machine $s_{R}$", "building $s_{s}$", "stick", "slip+", "slip-", "free"}


def test_a_run_that_stopped_early_is_cut_and_marked():
    f = history_frame()
    f = f[f["configuration"] == "fixed"].reset_index(drop=True)
    f.loc[f["time_s"] > 1.5, "disk_acc_m_s2"] = 7.0
    assert stop_time(f) == pytest.approx(1.51)
    fig = history_figure(runs_from_frame(f, {}, "h"))
    disk = fig.get_axes()[0].get_lines()[0]
    assert disk.get_xdata().max() == pytest.approx(1.51)
    assert any("run stopped" in t.get_text() for t in fig.get_axes()[0].texts)


def test_plot_history_cli(tmp_path, rfbi):
    h = tmp_path / "h.parquet"
    history_frame().to_parquet(h)
    p = rfbi("plot-history", str(h), "--configuration", "rotor-rfbi-structure-rfbi", "--out", str(tmp_path / "h.png"))
    assert p.returncode == 0, p.stderr
    assert (tmp_path / "h.png").read_bytes()[:4] == b"\x89PNG"
    assert_input_error(rfbi("plot-history", str(h), "--configuration", "rotor-rfbi-structur"),
                       "--configuration", "did you mean 'rotor-rfbi-structure-rfbi'?")
    bad = tmp_path / "bad.parquet"
    pd.DataFrame({"time_s": [0.0]}).to_parquet(bad)
    assert_input_error(rfbi("plot-history", str(bad)), "not a history table", "disk_acc_m_s2")


def test_plot_history_reads_a_history_file_of_the_names_without_units(tmp_path, rfbi):
    old, new = history_frame(old_names=True), history_frame()
    assert "disk_acc" in old.columns and "disk_acc_m_s2" not in old.columns
    for a, b in zip(runs_from_frame(old, {}, "old.parquet"), runs_from_frame(new, {}, "new.parquet")):
        pd.testing.assert_frame_equal(a.frame, b.frame)
    h = tmp_path / "old.parquet"
    old.to_parquet(h)
    p = rfbi("plot-history", str(h), "--out", str(tmp_path / "h.png"))
    assert p.returncode == 0, p.stderr
    assert (tmp_path / "h.png").read_bytes()[:4] == b"\x89PNG"
