"""The shipped suite studies: studies/suite.yaml (the friction study over the library's
records, scaled to ASCE 7) and studies/suite_floor_spectra.yaml (their floor spectra at
T_s = 0.2 and 1.0 s), as their files state them."""

from __future__ import annotations

import pytest

from ..conftest import ROOT, run_cli


def test_suite_study_validates_with_the_counts_and_the_aftershock_it_states():
    proc = run_cli("validate", "studies/suite.yaml")
    assert proc.returncode == 0, proc.stderr
    assert "1560 cases x 4 configurations = 6240 rows, 4992 distinct runs" in proc.stdout
    notes = [ln for ln in proc.stderr.splitlines() if "aftershock" in ln]
    assert len(notes) == 2 and all("RSN1690" in ln for ln in notes), proc.stderr


@pytest.fixture(scope="module")
def studies():
    from rfbi_cli.study.spec import load_study

    return load_study(ROOT / "studies" / "suite.yaml"), load_study(ROOT / "studies" / "suite_floor_spectra.yaml")


def test_the_suite_is_the_library_scaled_to_the_stated_target(studies):
    suite, _ = studies
    meta = suite.suite.metadata()
    assert meta["scale"] == "lsq" and meta["range"] == [0.1, 2.0] and len(meta["records"]) == 8
    assert "S_DS=1 g" in meta["target"] and "S_D1=0.6 g" in meta["target"]
    factors = {r["name"]: r["scale_factor"] for r in meta["records"]}
    assert factors["RSN6_IMPVALL.I_I-ELC180-hor1"] == pytest.approx(1.5, abs=0.1)  # "about 1.5" (the file)
    assert 9 <= factors["RSN1690_NORTH151_SYL090-hor1"] <= 12.5 and 9 <= factors["RSN1690_NORTH151_SYL360-hor2"] <= 12.5
    assert all(r["vertical_scale_factor"] == r["scale_factor"] for r in meta["records"])


def test_floor_spectra_study_asks_spectra_of_the_suite_runs_at_two_periods(studies, tmp_path):
    from rfbi_cli.study.sweep import plan

    suite, floors = studies
    assert floors.suite.metadata()["records"] == suite.suite.metadata()["records"]  # the same factors
    p = plan(floors, tmp_path / "floors")
    assert len(p.tasks) == 256
    spec = next(iter(p.tasks.values())).spectra
    assert spec.damping == [0.02, 0.05] and spec.locations == ["ground", "floor", "mat"]
    assert {t.config.building.period for t in p.tasks.values()} == {0.2, 1.0}
    # its runs are those of studies/suite.yaml at T_s = 0.2 and 1.0 s (spectra are not in a run's id)
    whole = plan(suite, tmp_path / "suite")
    at_two = {u for u, t in whole.tasks.items() if t.config.building.period in (0.2, 1.0)}
    assert set(p.tasks) == at_two
