"""rfbi records and rfbi spectra, run as a user runs them."""

from __future__ import annotations

import json
import shutil

import numpy as np
import pandas as pd
import pytest

from rfbi_cli.motions import find_record, load_record
from rfbi_cli.motions.measures import measures
from rfbi_cli.motions.scaling import ScalingRule, scale_factors
from rfbi_cli.motions.spectra import response_spectrum
from rfbi_cli.motions.targets import parse_target
from tests.conftest import ROOT, assert_input_error, run_cli


def test_records_json_rows_are_the_measures_and_flag_the_aftershock():
    proc = run_cli("records", "--json")
    assert proc.returncode == 0, proc.stderr
    rows = {r["name"]: r for r in json.loads(proc.stdout)}
    ns = rows["RSN6_IMPVALL.I_I-ELC180-hor1"]
    m = load_record("elcentro-ns")
    want = measures(m)
    assert ns["pga_g"] == pytest.approx(want.pga_g) and ns["pgv_m_s"] == pytest.approx(want.pgv)
    assert ns["d5_95_s"] == pytest.approx(want.d5_95)
    assert ns["sa_1.0s_g"] == pytest.approx(response_spectrum(m, [1.0]).sa[0, 0])
    assert ns["event"].startswith("Imperial Valley-02") and ns["station"] == "El Centro Array #9"
    assert {n for n, r in rows.items() if "aftershock" in r["remark"]} == {
        n for n in rows if n.startswith("RSN1690")}
    text = run_cli("records").stdout
    assert "(!) RSN1690" in text and "aftershock" in text and "PGA[g]" in text


def test_records_of_a_folder(tmp_path):
    shutil.copy(find_record("elcentro-ns"), tmp_path)
    proc = run_cli("records", str(tmp_path), "--json")
    assert proc.returncode == 0, proc.stderr
    assert [r["name"] for r in json.loads(proc.stdout)] == ["RSN6_IMPVALL.I_I-ELC180-hor1"]


def test_spectra_table_holds_factors_statistics_and_target(tmp_path):
    out, fig = tmp_path / "s.csv", tmp_path / "s.png"
    target = "asce7:sds=1.0,sd1=0.6,tl=8"
    proc = run_cli("spectra", "library", "--target", target, "--scale", "lsq", "--range", "0.2,3",
                   "--periods", "0.1:5:20", "--bounds", "0.1,40", "--out", str(out), "--plot", str(fig))
    assert proc.returncode == 0, proc.stderr
    table = pd.read_csv(out)
    records = table[table.scale_factor.notna()]
    # the factors are the library's lsq factors of the same spectra
    names = list(dict.fromkeys(records.curve))
    periods = np.sort(table.period_s.unique())
    spectra = [response_spectrum(load_record(n), periods) for n in names]
    lsq = scale_factors(spectra, parse_target(target), ScalingRule("lsq", t_lo=0.2, t_hi=3.0, bounds=(0.1, 40)))
    got = records.groupby("curve", sort=False).scale_factor.first()
    assert np.allclose(got[names].to_numpy(), lsq.factors)
    # the mean row is the mean of the scaled record rows, the target row the target
    mean = table[table.curve == "mean"].sa_g.to_numpy()
    assert np.allclose(mean, records.pivot(index="period_s", columns="curve", values="sa_g").mean(axis=1).to_numpy())
    tgt = table[table.curve == "target"]
    assert np.allclose(tgt.sa_g, parse_target(target).sa(tgt.period_s.to_numpy()))
    assert fig.read_bytes()[:4] == b"\x89PNG"


def test_spectra_bad_input_is_one_line(tmp_path):
    assert_input_error(run_cli("spectra", "elcentro-ns", "--target", "asce7:sds=1"), "sd1")
    assert_input_error(run_cli("spectra", "library", "--target", "asce7:sds=1,sd1=0.6,tl=8", "--scale", "suite",
                               "--range", "0.2,3"), "RSN1690", "outside the bounds")
    shutil.copy(find_record("elcentro-ns"), tmp_path)
    assert_input_error(run_cli("spectra", str(tmp_path)), "RSN6", "pair")
    assert_input_error(run_cli("spectra", "elcentro-ns", "--out", str(tmp_path / "x.txt")), "--out")


def test_run_warns_of_a_window_at_non_zero_acceleration_and_a_taper_silences_it(tmp_path):
    base = ["run", "--configuration", "fixed", "--set", "excitation.start=2", "--set", "excitation.duration=2"]
    plain = run_cli(*base, "--out", str(tmp_path / "a.json"))
    assert plain.returncode == 0, plain.stderr
    warned = [ln for ln in plain.stderr.splitlines() if ln.strip()]
    # one line per component, rfbi's form (no source line of rfbi's code under it)
    assert len(warned) == 2 and all(ln.startswith("rfbi: warning: ") for ln in warned), plain.stderr
    assert "the window starts at 2 s" in warned[0] and "excitation.taper" in warned[0]
    tapered = run_cli(*base, "--set", "excitation.taper=0.5", "--out", str(tmp_path / "b.json"))
    assert tapered.returncode == 0, tapered.stderr
    assert "warning" not in tapered.stderr
    a = json.loads((tmp_path / "a.json").read_text())
    b = json.loads((tmp_path / "b.json").read_text())
    assert b["config"]["excitation"]["taper"] == 0.5 and "taper" not in a["config"]["excitation"]
    # times are the window's, and the printout says so: the peak falls within the 2 s window
    assert "2 s from 2 s of the records (times from the window's start)" in plain.stdout.splitlines()[0]
    assert 0 < a["cases"]["fixed"]["peak_disk_acc_time_s"] < 2.0
    assert a["cases"] != b["cases"]  # the taper changes the input, so the response
    assert_input_error(run_cli(*base, "--set", "excitation.taper=5"), "excitation.taper")


def test_the_readme_peer_example_runs_on_a_peer_folder(tmp_path):
    """README's 'a PEER download becomes a suite' commands, as printed there, on a folder of
    PEER NGA files (the library's three recordings with both horizontals and the vertical):
    the records listed, the suite paired by RSN, scaled by the suite rule, its mean not below
    90 % of the target over the range, the figure written."""
    import re
    import shlex
    from pathlib import Path

    from rfbi_cli.motions.suite import library_suite

    readme = (ROOT / "README.md").read_text()
    commands = [ln.strip() for ln in readme.splitlines() if re.match(r"\s+rfbi (records|spectra) PEER", ln)]
    assert [c.split()[1] for c in commands] == ["records", "spectra"], commands
    peer = tmp_path / "PEER"
    peer.mkdir()
    suite = [r for r in library_suite().records if r.rsn != 1690]  # a suite needs no aftershock
    for r in suite:
        for f in (r.horizontal, r.vertical):
            shutil.copy(find_record(str(f)), peer / Path(f).name)
    listed = run_cli(*shlex.split(commands[0])[1:], cwd=tmp_path)
    assert listed.returncode == 0, listed.stderr
    assert all(r.name in listed.stdout for r in suite)
    scaled = run_cli(*shlex.split(commands[1])[1:], cwd=tmp_path)
    assert scaled.returncode == 0, scaled.stderr
    assert (tmp_path / "peer.png").stat().st_size > 10_000
    assert f"{len(suite)} record(s)" in scaled.stdout
    rows = {ln.split()[0]: [float(v) for v in ln.split()[1:]] for ln in scaled.stdout.splitlines()
            if ln.startswith(("mean ", "target "))}
    head = next(ln for ln in scaled.stdout.splitlines() if ln.startswith("record "))
    periods = [float(p[2:-1]) for p in head.split()[2:] if p.startswith("Sa")]
    for t, m, g in zip(periods, rows["mean"], rows["target"]):
        if 0.2 <= t <= 3.0:  # the range of --range 0.2,3
            assert m >= 0.9 * g * (1 - 2e-3), (t, m, g)  # (printed to 3 decimals)
