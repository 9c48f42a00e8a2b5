"""``rfbi run --suite``: one case once per record, as real processes; every record's peaks
equal to running that record alone with its factor, the statistics equal to those computed
here from the lone runs."""

from __future__ import annotations

import json

import numpy as np
import pytest

from ..conftest import assert_input_error

CONF = "rotor-rfbi-structure"
WINDOW = ["--set", "excitation.duration=3", "--configuration", CONF,
          "--set", "spectra.periods=0.05:3:12", "--set", "spectra.damping=[0.02,0.05]"]
SUITE = """\
suite:
  records: [elcentro-ns, RSN77_SFERN_PUL164-hor1]
  scale: lsq
  target: asce7:sds=1.0,sd1=0.6,tl=8
  range: [0.1, 2.0]
  vertical_scale: 0.5
"""
VERTICALS = {"RSN6_IMPVALL.I_I-ELC180-hor1": "RSN6_IMPVALL.I_I-ELC-UP",
             "RSN77_SFERN_PUL164-hor1": "RSN77_SFERN_PULDWN-up"}
COMPARED = ("peak_disk_acc_g", "peak_floor_acc_g", "peak_slip_machine_m", "peak_journal_ratio",
            "peak_disk1_acc_g", "peak_bearing1_force_n", "transitions_machine")


@pytest.fixture(scope="module")
def suite_run(tmp_path_factory):
    from ..conftest import run_cli

    d = tmp_path_factory.mktemp("suite")
    (d / "suite.yaml").write_text(SUITE)
    proc = run_cli("run", *WINDOW, "--suite", str(d / "suite.yaml"), "--out", str(d / "peaks.json"),
                   "--spectra", str(d / "floors.csv"))
    assert proc.returncode == 0, proc.stderr
    return d, proc, json.loads((d / "peaks.json").read_text())


def test_every_record_equals_its_lone_run_and_the_statistics_are_rfbi_stats(suite_run, cli):
    d, proc, doc = suite_run
    records = doc["records"]
    assert [r["record"] for r in records] == list(VERTICALS)
    lone = {}
    for r, meta in zip(records, doc["suite"]["records"]):
        assert meta["vertical_scale_factor"] == 0.5  # vertical_scale fixes the verticals' factor
        assert r["scale_factor"] == meta["scale_factor"] and r["scale_factor"] != 1.0
        out = d / f"{r['record']}.json"
        alone = cli("run", *WINDOW, "--set", f"excitation.horizontal.record={r['record']}",
                    "--set", f"excitation.horizontal.scale={r['scale_factor']!r}",
                    "--set", f"excitation.vertical.record={VERTICALS[r['record']]}",
                    "--set", "excitation.vertical.scale=0.5", "--out", str(out),
                    "--spectra", str(d / f"{r['record']}-floors.csv"))
        assert alone.returncode == 0, alone.stderr
        lone[r["record"]] = json.loads(out.read_text())["cases"][CONF]
        assert r["excitation"] == json.loads(out.read_text())["excitation"]
        for col in COMPARED:
            assert r["cases"][CONF][col] == lone[r["record"]][col], col
    assert lone[records[0]["record"]]["peak_slip_machine_m"] > 0  # a response that slides
    stats = {s["configuration"]: s for s in doc["statistics"]}[CONF]
    assert stats["records"] == 2
    for col in COMPARED[:4]:
        x = np.array([lone[r][col] for r in VERTICALS])
        logs = np.log(x)
        expected = {"mean": x.mean(), "median": np.exp(logs.mean()), "beta": logs.std(ddof=1),
                    "p16": np.exp(logs.mean() - logs.std(ddof=1)), "p84": np.exp(logs.mean() + logs.std(ddof=1)),
                    "max": x.max(), "design": x.max()}  # 2 records, fewer than 7: the maximum
        for stat, value in expected.items():
            assert stats[f"{stat}:{col}"] == pytest.approx(value, rel=1e-12), (stat, col)
    # the printout: each record's factor and peak, then the statistics rows
    text = proc.stdout
    for r in records:
        line = next(ln for ln in text.splitlines() if ln.startswith(r["record"]))
        assert f"{r['scale_factor']:.3f}" in line and f"{lone[r['record']]['peak_disk_acc_g']:.4f}" in line
    for stat in ("mean", "median", "beta"):
        line = next(ln for ln in text.splitlines() if ln.startswith(stat + " "))
        fmt = ".4f"
        assert format(stats[f"{stat}:peak_disk_acc_g"], fmt) in line, (stat, line)
    assert "design (max, 2 rec.)" in text


def test_records_named_directly_run_unscaled(cli, tmp_path):
    proc = cli("run", "--set", "excitation.duration=1", "--configuration", "fixed", "--suite", "elcentro-ns",
               "--out", str(tmp_path / "p.json"))
    assert proc.returncode == 0, proc.stderr
    doc = json.loads((tmp_path / "p.json").read_text())
    assert [r["scale_factor"] for r in doc["records"]] == [1.0] and doc["suite"]["scale"] == "none"


@pytest.mark.parametrize("text,args,needles", [
    ("suite:\n  records: [elcentro-ns, nosuch]\n", [], ["suite.yaml:2:", "suite.records.1", "unknown record 'nosuch'"]),
    ("suite:\n  records: library\n  scale: lsq\n", [], ["suite.yaml:1:", "suite.range: the 'lsq' rule needs its period range"]),
    ("suite:\n  records: library\n  scael: lsq\n", [], ["suite.yaml:3:", "suite.scael"]),
    ("name: x\nsuite:\n  records: library\n", [], ["suite.yaml:1:", "name", "suite: section only"]),
    ("suite:\n  records: library\n", ["--set", "excitation.horizontal.scale=2"],
     ["--set", "excitation.horizontal.scale", "--suite takes the records"]),
    ("suite:\n  records: library\n", ["--history", "h.csv"], ["--history", "a study"]),
])
def test_bad_suites_are_one_line_before_any_run(cli, tmp_path, text, args, needles):
    f = tmp_path / "suite.yaml"
    f.write_text(text)
    out = tmp_path / "p.json"
    proc = cli("run", "--set", "excitation.duration=1", "--suite", str(f), "--out", str(out), *args)
    err = assert_input_error(proc, *needles)
    assert "record 1/" not in proc.stderr and not out.exists(), err


def test_an_unknown_record_spec_names_the_option(cli):
    assert_input_error(cli("run", "--suite", "no-such-record"), "--suite:", "unknown record 'no-such-record'")


def test_floor_spectra_of_every_record_are_its_lone_runs_and_their_statistics(suite_run):
    """--spectra with --suite: the table holds each record's floor spectra (those `rfbi run
    --spectra` computes for that record alone, written by the test above), and FILE-stats
    their statistics over the records, computed here from the lone runs' tables."""
    import pandas as pd

    d, proc, doc = suite_run
    floors = pd.read_csv(d / "floors.csv")
    stats = pd.read_csv(d / "floors-stats.csv")
    key = ["configuration", "location", "damping", "period_s"]
    lone = []
    for name in VERTICALS:
        alone = pd.read_csv(d / f"{name}-floors.csv")
        mine = floors[floors["record"] == name].drop(columns=["record", "event", "scale_factor"])
        pd.testing.assert_frame_equal(mine.reset_index(drop=True), alone[mine.columns].reset_index(drop=True))
        lone.append(alone.set_index(key)["sa_g"])
    assert set(floors["location"]) == {"ground", "floor", "mat"} and set(floors["damping"]) == {0.02, 0.05}
    x = np.vstack([s.to_numpy() for s in lone])
    got = stats.set_index(key).loc[lone[0].index]
    np.testing.assert_allclose(got["mean_g"], x.mean(axis=0), rtol=1e-12)
    np.testing.assert_allclose(got["median_g"], np.exp(np.log(x).mean(axis=0)), rtol=1e-12)
    np.testing.assert_allclose(got["beta"], np.log(x).std(axis=0, ddof=1), rtol=1e-9)
    np.testing.assert_allclose(got["max_g"], x.max(axis=0), rtol=1e-12)
    assert (got["n"] == 2).all()
    assert "floor spectra over the records, 2% damping" in proc.stdout


def test_a_window_longer_than_a_record_of_the_suite_names_the_record_and_the_window(cli):
    """The default 20 s window is longer than RSN1690 (19.98 s): one line naming the record,
    both lengths and the keys that set the window, before any run."""
    proc = cli("run", "--suite", "library", "--configuration", "fixed")
    err = assert_input_error(proc, "--suite:", "RSN1690_NORTH151_SYL090-hor1", "record length 19.98 s",
                             "excitation.duration", "duration: null")
    assert "record 1/" not in proc.stderr, err


def test_a_case_files_suite_section_runs_as_the_suite_option(suite_run, cli):
    """A case file may hold the suite: section beside its config: ``rfbi run case.yaml`` is
    ``rfbi run --suite suite.yaml`` with the rest of the file as the config (the same records,
    factors and peaks, to the last bit)."""
    d, _, doc = suite_run
    case = d / "case.yaml"
    case.write_text("excitation:\n  duration: 3\nspectra:\n  periods: 0.05:3:12\n  damping: [0.02, 0.05]\n" + SUITE)
    out = d / "case-peaks.json"
    proc = cli("run", str(case), "--configuration", CONF, "--out", str(out))
    assert proc.returncode == 0, proc.stderr
    got = json.loads(out.read_text())
    assert [r["record"] for r in got["records"]] == [r["record"] for r in doc["records"]]
    for a, b in zip(got["records"], doc["records"]):
        assert a["scale_factor"] == b["scale_factor"]
        for col in COMPARED:
            assert a["cases"][CONF][col] == b["cases"][CONF][col], col
    assert got["config"]["excitation"]["duration"] == 3  # the file's config, its suite: left out of it


def test_a_case_files_suite_and_the_suite_option_are_one_line(cli, tmp_path):
    case = tmp_path / "case.yaml"
    case.write_text("excitation:\n  duration: 1\n" + SUITE)
    assert_input_error(cli("run", str(case), "--suite", "library"), "case.yaml:3:", "suite",
                       "one suite per run")
    # elsewhere a suite: is not a config's key
    assert_input_error(cli("eigen", "--config", str(case), "--rpm", "880"), "case.yaml:3:", "unknown key")
