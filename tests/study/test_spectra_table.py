"""The floor spectra table of a sweep (rfbi_cli/study/spectra_table.py): as trustworthy as the peaks."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time

import numpy as np
import pandas as pd
import pytest

from rfbi_cli.case.excitation import make_excitation
from rfbi_cli.case.floor_spectra import floor_spectra
from rfbi_cli.case.simulate import run_case
from rfbi_cli.config.schema import Spectra
from rfbi_cli.errors import InputError
from rfbi_cli.study.spec import load_study
from rfbi_cli.study.spectra_table import (SPECTRA_DIR, read_spectra, schema, spectra_statistics, spectra_store,
                                          unit_table)
from rfbi_cli.study.store import ResultStore
from rfbi_cli.study.sweep import sweep_study

from ..conftest import ROOT, run_cli, write_study

STUDY = """\
name: floors
set:
  excitation.duration: 2.0
configurations: [fixed, rotor-rfbi-structure]
spectra:
  periods: "0.05:2:6"
  damping: [0.02, 0.05]
sweep:
  grid:
    - building.period: [0.3, 0.8]
    - isolators.machine.mu: [0.05, 0.2]
"""
N_SPEC = 3 * 2 * 6  # locations x damping x periods per run


def _spectra(out) -> pd.DataFrame:
    return read_spectra(out).drop(columns=["case_index", "configuration_index"])


def _sweep(f, out, **kw):
    return sweep_study(load_study(f), out, jobs=1, progress=False, **kw)


def test_a_sweep_stores_every_ok_runs_spectra_as_a_direct_run_computes_them(tmp_path):
    f = write_study(tmp_path, STUDY)
    out = tmp_path / "out"
    s = _sweep(f, out)
    peaks = ResultStore(out).read()
    raw = pd.read_parquet(out / SPECTRA_DIR)
    assert s.units == 6 and len(raw) == 6 * N_SPEC and not raw.duplicated(["unit_id", "location", "damping",
                                                                           "period_s"]).any()
    assert set(raw["unit_id"]) == set(peaks["unit_id"])
    assert list(pd.read_parquet(out).columns) == list(peaks.columns)  # a plain reader of DIR sees the peaks only
    joined = read_spectra(out)
    assert len(joined) == len(peaks) * N_SPEC  # every row, with the spectra of its run (fixed's shared)
    np.testing.assert_allclose(joined["sa_m_s2"], joined["sa_g"] * 9.81, rtol=1e-15)
    # one run's spectra recomputed directly
    st = load_study(f)
    i = 3
    cfg = st.configs[i]
    exc = make_excitation(cfg)
    case = run_case(cfg, ["rotor-rfbi-structure"], history=True, excitation=exc)[0]
    direct = floor_spectra(case.result.history, exc, Spectra(periods="0.05:2:6", damping=[0.02, 0.05])).columns()
    mine = joined[(joined.case_index == i) & (joined.configuration == "rotor-rfbi-structure")]
    assert list(mine["location"]) == sorted(mine["location"])  # (sorted by location)
    ref = pd.DataFrame(direct).sort_values(["location", "damping", "period_s"], kind="stable")
    np.testing.assert_allclose(mine["sa_g"].to_numpy(), ref["sa_g"].to_numpy(), rtol=1e-12)
    again = _sweep(f, out)
    assert again.ran == 0 and again.reused == 6
    pd.testing.assert_frame_equal(read_spectra(out), joined)


def test_an_edited_study_keeps_and_drops_spectra_with_their_peak_rows(tmp_path):
    f = write_study(tmp_path, STUDY)
    out = tmp_path / "out"
    _sweep(f, out)
    before = _spectra(out)
    f.write_text(STUDY.replace("[0.3, 0.8]", "[0.8, 1.5]"))  # 0.3 dropped, 1.5 added
    s = _sweep(f, out)
    assert s.ran == 3 and s.reused == 3
    after = _spectra(out)
    raw = pd.read_parquet(out / SPECTRA_DIR)
    assert set(raw["unit_id"]) == set(ResultStore(out).read()["unit_id"])  # nothing of the dropped runs
    assert sorted(after["building.period"].unique()) == [0.8, 1.5]
    keep = before[before["building.period"] == 0.8].drop(columns=["case_id"]).reset_index(drop=True)
    pd.testing.assert_frame_equal(after[after["building.period"] == 0.8].drop(columns=["case_id"])
                                  .reset_index(drop=True), keep)


def test_other_spectra_settings_run_the_runs_again_and_no_spectra_keeps_the_table(tmp_path):
    f = write_study(tmp_path, STUDY)
    out = tmp_path / "out"
    _sweep(f, out)
    peaks = ResultStore(out).read()
    f.write_text(STUDY.replace("[0.02, 0.05]", "[0.05]"))
    s = _sweep(f, out)
    assert s.ran == 6  # every ok run again, for its spectra; the peak rows are those of before
    pd.testing.assert_frame_equal(ResultStore(out).read().drop(columns=["wall_time_s"]),
                                  peaks.drop(columns=["wall_time_s"]))
    assert sorted(pd.read_parquet(out / SPECTRA_DIR)["damping"].unique()) == [0.05]
    f.write_text(STUDY.replace("spectra:\n  periods: \"0.05:2:6\"\n  damping: [0.02, 0.05]\n", ""))
    s = _sweep(f, out)
    assert s.ran == 0 and len(pd.read_parquet(out / SPECTRA_DIR)) == 6 * 3 * 6


def test_a_failed_run_records_no_spectra_and_the_study_goes_on(tmp_path, monkeypatch):
    f = write_study(tmp_path, STUDY)
    out = tmp_path / "out"
    monkeypatch.setenv("RFBI_TEST_FAULTS", json.dumps({"building.period=0.8": "raise"}))
    s = _sweep(f, out)
    peaks = ResultStore(out).read()
    assert s.failed == 3 and (peaks[peaks["building.period"] == 0.8]["status"] == "failed").all()
    raw = pd.read_parquet(out / SPECTRA_DIR)
    assert set(raw["unit_id"]) == set(peaks[peaks.status == "ok"]["unit_id"]) and len(raw) == 3 * N_SPEC
    monkeypatch.delenv("RFBI_TEST_FAULTS")
    s = _sweep(f, out)
    assert s.ran == 3 and len(pd.read_parquet(out / SPECTRA_DIR)) == 6 * N_SPEC


def test_spectra_of_runs_without_peak_rows_are_not_read_and_are_removed(tmp_path):
    """A kill between a batch's spectra and its peak rows leaves spectra of runs the peaks
    table does not hold: made here by hand (a part of spectra of an unknown run, and of a
    run whose row is then removed, as the part a killed sweep wrote last)."""
    f = write_study(tmp_path, STUDY)
    out = tmp_path / "out"
    _sweep(f, out)
    good = read_spectra(out)
    store = ResultStore(out)
    peaks = store.read()
    victim = peaks.iloc[-1]["unit_id"]
    meta = store.metadata()
    kept = peaks[peaks.unit_id != victim]
    import pyarrow as pa

    store.replace(pa.Table.from_pandas(kept, schema=store.schema(), preserve_index=False), store.schema(), meta)
    cols = {"location": np.array(["floor"]), "damping": np.array([0.05]), "period_s": np.array([1.0]),
            "sa_g": np.array([9.0]), "sa_m_s2": np.array([9.0 * 9.81])}
    spectra_store(out).write(unit_table("0123456789abcdef", "fixed", cols), schema(), {"table_id": meta["table_id"]})
    seen = read_spectra(out)
    assert victim not in set(seen["unit_id"]) and "0123456789abcdef" not in set(seen["unit_id"])
    s = _sweep(f, out)
    assert s.ran == 1
    raw = pd.read_parquet(out / SPECTRA_DIR)
    assert "0123456789abcdef" not in set(raw["unit_id"]) and len(raw) == 6 * N_SPEC
    pd.testing.assert_frame_equal(read_spectra(out), good)


def test_a_damaged_spectra_part_is_set_aside_and_its_runs_computed_again(tmp_path, capsys):
    f = write_study(tmp_path, STUDY)
    out = tmp_path / "out"
    _sweep(f, out)
    good = read_spectra(out)
    (part,) = spectra_store(out).parts()
    part.write_bytes(part.read_bytes()[: part.stat().st_size // 2])
    with pytest.raises(InputError, match="damaged"):
        read_spectra(out)
    s = _sweep(f, out)
    assert s.ran == 6 and "moved to" in capsys.readouterr().err
    assert list((out / SPECTRA_DIR / "_damaged").iterdir())
    pd.testing.assert_frame_equal(read_spectra(out), good)


SLOW = {**os.environ, "RFBI_TEST_FAULTS": '{"building.period=0.8": "sleep:2"}'}


def test_a_kill_leaves_peaks_and_spectra_consistent_and_a_rerun_completes_them(tmp_path):
    f = write_study(tmp_path, STUDY)
    ref = tmp_path / "ref"
    _sweep(f, ref)
    out = tmp_path / "res"
    proc = subprocess.Popen([sys.executable, "-m", "rfbi_cli", "sweep", str(f), "--out", str(out), "--jobs", "1",
                             "--quiet"], cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            start_new_session=True, env=SLOW)
    deadline = time.time() + 120
    while time.time() < deadline and not list(out.glob("part-*.parquet")):
        time.sleep(0.02)
    os.killpg(proc.pid, signal.SIGKILL)
    proc.wait()
    peaks = ResultStore(out).read()
    assert 0 < len(peaks) < 8
    seen = read_spectra(out, peaks)
    ok = set(peaks[peaks.status == "ok"]["unit_id"])
    assert set(seen["unit_id"]) == ok  # every row written has its spectra, no spectra without a row
    rerun = subprocess.run([sys.executable, "-m", "rfbi_cli", "sweep", str(f), "--out", str(out), "--jobs", "1",
                            "--quiet"], cwd=ROOT, capture_output=True, text=True)
    assert rerun.returncode == 0, rerun.stderr
    pd.testing.assert_frame_equal(read_spectra(out), read_spectra(ref))
    assert len(spectra_store(out).parts()) == 1  # compacted


def test_statistics_over_the_records_group_everything_else(tmp_path):
    text = """\
name: records
set:
  excitation.duration: 2.0
  excitation.vertical: null
configurations: [fixed]
spectra: {periods: [0.1, 0.5], damping: [0.05], locations: [ground, floor]}
sweep:
  grid:
    - building.period: [0.3, 0.8]
    - excitation.horizontal.record: [elcentro-ns, elcentro-ew]
"""
    out = tmp_path / "out"
    _sweep(write_study(tmp_path, text), out)
    frame = read_spectra(out)
    stats = spectra_statistics(frame)
    assert len(stats) == 2 * 2 * 2 and (stats["n"] == 2).all()
    assert "excitation.horizontal.record" not in stats.columns
    for _, s in stats.iterrows():
        sel = frame[(frame["building.period"] == s["building.period"]) & (frame.location == s.location)
                    & (frame.period_s == s.period_s)]["sa_g"].to_numpy()
        assert len(sel) == 2
        assert s.mean_g == pytest.approx(sel.mean()) and s.max_g == sel.max()
        assert s.median_g == pytest.approx(np.sqrt(sel[0] * sel[1]))
        beta = np.std(np.log(sel), ddof=1)
        assert s.beta == pytest.approx(beta) and s.p84_g == pytest.approx(s.median_g * np.exp(beta))
    # rfbi stats writes them beside the peaks' statistics (RESULTS-stats-spectra.parquet)
    proc = run_cli("stats", str(out))
    assert proc.returncode == 0, proc.stderr
    written = pd.read_parquet(tmp_path / "out-stats-spectra.parquet")
    pd.testing.assert_frame_equal(written, stats, check_dtype=False)
    one = spectra_statistics(frame, over=())  # one record per group: each its own statistics
    assert (one["n"] == 1).all() and np.allclose(one["mean_g"], one["median_g"]) and (one["beta"] == 0).all()


def test_a_studys_gates_and_outputs_may_name_any_disk_or_bearing_of_its_machine(tmp_path):
    text = f"""\
name: pump
base: [{ROOT / 'configs' / 'example-pump.yaml'}]
set:
  excitation.duration: 1.0
  excitation.taper: 0.5
configurations: [fixed]
sweep:
  building.period: [0.3]
checks:
  - max: {{peak_disk2_acc_g: 50.0, peak_bearing2_force_n: 1.0e9}}
"""
    st = load_study(write_study(tmp_path, text))
    out = tmp_path / "out"
    sweep_study(st, out, jobs=1, progress=False)
    row = ResultStore(out).read().iloc[0]
    assert row["peak_disk2_acc_g"] > 0 and row["peak_bearing2_force_n"] > 0
    with pytest.raises(InputError, match="peak_disk3_acc_g"):
        load_study(write_study(tmp_path, text.replace("peak_disk2_acc_g", "peak_disk3_acc_g")))
    kept = "outputs: [peak_disk2_acc_g, peak_bearing2_force_n]\nchecks:"
    assert load_study(write_study(tmp_path, text.replace("checks:", kept))).spec.outputs == [
        "peak_disk2_acc_g", "peak_bearing2_force_n"]
    with pytest.raises(InputError, match="unknown output"):
        load_study(write_study(tmp_path, text.replace("checks:", "outputs: [peak_disk2_acc_kg]\nchecks:")))


def test_spectra_of_another_table_are_set_aside_not_merged(tmp_path, capsys):
    """The peaks removed by hand (a new table), the spectra left: the sweep moves the old
    spectra aside (never deletes them) and computes the new table's."""
    f = write_study(tmp_path, STUDY)
    out = tmp_path / "out"
    _sweep(f, out)
    good = read_spectra(out)
    for p in list(out.glob("part-*.parquet")) + [out / ".rfbi-table.json"]:
        p.unlink()
    s = _sweep(f, out)
    assert s.ran == 6 and "spectra of another table" in capsys.readouterr().err
    assert list((out / SPECTRA_DIR / "_damaged").iterdir())
    pd.testing.assert_frame_equal(read_spectra(out).drop(columns=["case_id"]), good.drop(columns=["case_id"]))


def test_merged_shards_have_the_spectra_of_an_unsharded_sweep(tmp_path):
    from rfbi_cli.study.merge import merge_shards

    f = write_study(tmp_path, STUDY)
    st = load_study(f)
    sweep_study(st, tmp_path / "whole", jobs=1, progress=False)
    for k in (1, 2):
        sweep_study(st, tmp_path / f"s{k}", jobs=1, progress=False, shard=(k, 2))
    report = merge_shards(tmp_path / "m", [tmp_path / "s1", tmp_path / "s2"])
    assert report.complete
    pd.testing.assert_frame_equal(read_spectra(tmp_path / "m"), read_spectra(tmp_path / "whole"))
    assert len(spectra_store(tmp_path / "m").parts()) == 1
