"""The scenario target spectrum (rfbi_cli/motions/scenario.py, the optional pygmm)."""

from __future__ import annotations

import sys

import numpy as np
import pytest

from rfbi_cli.errors import InputError
from rfbi_cli.motions.targets import parse_target


def test_without_pygmm_a_gmm_target_is_one_clear_error(monkeypatch):
    monkeypatch.setitem(sys.modules, "pygmm", None)  # an import of it fails, installed or not
    with pytest.raises(InputError, match=r"needs the optional package pygmm \(pip install 'rfbi\[gmm\]'\)"):
        parse_target("gmm:m=6.5,r=20,vs30=400")


def test_bad_scenario_fields_are_named_before_pygmm_is_needed(monkeypatch):
    monkeypatch.setitem(sys.modules, "pygmm", None)
    for spec, needle in (("gmm:m=6.5,r=20", "vs30"), ("gmm:m=6.5,r=20,vs30=400,model=xx", "model="),
                         ("gmm:m=6.5,r=20,vs30=400,mechanism=XX", "mechanism="),
                         ("gmm:m=6.5,r=-1,vs30=400", "plausible r"), ("gmm:m=6.5,r=20,vs30=400,foo=1", "foo")):
        with pytest.raises(InputError, match=needle):
            parse_target(spec)


def test_the_scenario_target_is_the_models_median_and_its_percentiles():
    pygmm = pytest.importorskip("pygmm")
    scenario = pygmm.Scenario(mag=6.5, dist_jb=20.0, v_s30=400.0, mechanism="SS")
    gm = pygmm.BooreStewartSeyhanAtkinson2014(scenario)
    target = parse_target("gmm:m=6.5,r=20,vs30=400")
    np.testing.assert_allclose(target.sa(gm.periods), gm.spec_accels, rtol=1e-12)
    assert target.sa([0.0])[0] == pytest.approx(float(gm.pga), rel=1e-12)
    # log-log between the model's periods
    t0, t1 = gm.periods[40], gm.periods[41]
    mid = np.sqrt(t0 * t1)
    assert target.sa([mid])[0] == pytest.approx(np.sqrt(gm.spec_accels[40] * gm.spec_accels[41]), rel=1e-12)
    p84 = parse_target("gmm:m=6.5,r=20,vs30=400,epsilon=1")
    np.testing.assert_allclose(p84.sa(gm.periods), gm.spec_accels * np.exp(gm.ln_stds), rtol=1e-12)
    # a stronger, closer event gives more everywhere; a softer site more at long periods
    near = parse_target("gmm:m=7.0,r=5,vs30=400")
    assert np.all(near.sa(gm.periods) > target.sa(gm.periods))
    soft = parse_target("gmm:m=6.5,r=20,vs30=200")
    assert soft.sa([1.0])[0] > target.sa([1.0])[0]
    with pytest.raises(InputError, match="defined for"):
        target.sa([20.0])
    other = parse_target("gmm:m=6.5,r=20,vs30=400,model=ask14")
    assert "ASK14" in other.name and 0.3 < other.sa([0.2])[0] / target.sa([0.2])[0] < 3
