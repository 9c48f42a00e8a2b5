"""The coupled equations (rfbi_cli.model.system): configurations from the isolator sites,
locked and stuck DOFs, the kinetic-energy mass matrix, the output declarations."""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from rfbi_cli.case.build import build_parts
from rfbi_cli.config import load_config
from rfbi_cli.model.isolators import SLIP_POS, STICK
from rfbi_cli.model.system import CONFIGURATIONS, ISOLATOR_NAMES, assemble, configuration_id
from rfbi_cli.units import G


@pytest.fixture(scope="module")
def parts():
    return build_parts(load_config(sets=["building.storeys=2"]))


def test_configurations_are_every_choice_of_the_isolator_sites():
    assert ISOLATOR_NAMES == ("machine", "building")
    assert CONFIGURATIONS == {
        "fixed": (False, False),
        "rotor-structure-rfbi": (False, True),
        "rotor-rfbi-structure": (True, False),
        "rotor-rfbi-structure-rfbi": (True, True),
    }
    assert list(CONFIGURATIONS.values()) == list(itertools.product((False, True), repeat=len(ISOLATOR_NAMES)))
    assert all(configuration_id(a) == c for c, a in CONFIGURATIONS.items())


@pytest.mark.parametrize("configuration", list(CONFIGURATIONS))
def test_a_locked_isolator_has_its_dof_removed(parts, configuration):
    sys_ = assemble(parts, configuration, 50.0)
    lay = sys_.layout
    active = dict(zip(ISOLATOR_NAMES, CONFIGURATIONS[configuration]))
    assert [iso.name for iso in sys_.isolators] == [s for s in ("building", "machine") if active[s]]
    assert list(sys_.isolator_dofs) == [lay.slip(iso.name) for iso in sys_.isolators]
    assert sorted(sys_.locked) == sorted(lay.slip(s) for s in ISOLATOR_NAMES if not active[s])
    for phases in itertools.product((STICK, SLIP_POS), repeat=len(sys_.isolators)):
        ph = sys_.phase(phases)
        stuck = {j for j, p in zip(sys_.isolator_dofs, phases) if p == STICK}
        assert set(ph.free) == set(range(sys_.n)) - set(sys_.locked) - stuck
        assert ph.M.shape == (len(ph.free), len(ph.free)) and ph.A.shape == (2 * len(ph.free),) * 2


def test_layout_places_each_site_on_its_mat(parts):
    lay = assemble(parts, "fixed", 50.0).layout
    assert lay.slip("building") == lay.s_s == 0
    assert lay.slip("machine") == lay.s_R == 1 + 2
    assert lay.sites == ("building", "machine")  # the order of their slips in z


def test_mass_matrix_is_the_kinetic_energy_of_the_absolute_velocities(parts):
    sys_ = assemble(parts, "rotor-rfbi-structure-rfbi", 80.0)
    M = sys_.M
    np.testing.assert_allclose(M, M.T, rtol=0, atol=1e-9 * np.abs(M).max())
    assert np.linalg.eigvalsh(0.5 * (M + M.T)).min() > 0
    # the total mass moves with the building mat: its diagonal entry and P_x there
    assert M[0, 0] == pytest.approx(parts.total_mass, rel=1e-12)
    assert sys_.Px[0] == pytest.approx(parts.total_mass, rel=1e-12)


def test_rigid_machine_on_a_rigid_base_by_hand():
    """z = [s_s, s_R]: T = [[1, 0], [1, 1]], M_abs = diag(m_bs, m): M_z = T^T M_abs T."""
    parts = build_parts(load_config(sets=["machine.type=rigid", "building.storeys=0"]))
    sys_ = assemble(parts, "rotor-rfbi-structure-rfbi", 0.0)
    m_bs, m = parts.base_mass, parts.machine_mass + parts.machine_mat_mass
    np.testing.assert_array_equal(sys_.T, [[1.0, 0.0], [1.0, 1.0]])
    np.testing.assert_allclose(sys_.M, [[m_bs + m, m], [m, m]], rtol=1e-15)
    np.testing.assert_allclose(sys_.Px, [m_bs + m, m], rtol=1e-15)
    np.testing.assert_array_equal(sys_.Py, [0.0, 0.0])
    b, r = parts.isolators["building"], parts.isolators["machine"]
    np.testing.assert_array_equal(sys_.K, np.diag([b.stiffness, r.stiffness]))
    np.testing.assert_array_equal(sys_.C, np.diag([b.damping, r.damping]))
    # the normal forces at rest carry the weights
    out = {o.name: o for o in sys_.outputs}
    assert out["normal_machine"].u.tolist() == [0.0, r.carried_mass, r.carried_mass * G]
    assert out["normal_building"].u.tolist() == [0.0, b.carried_mass, b.carried_mass * G]
    assert b.carried_mass == pytest.approx(parts.total_mass, rel=1e-15)


def test_outputs_declare_which_peaks_are_refined(parts):
    sys_ = assemble(parts, "rotor-rfbi-structure-rfbi", 80.0)
    refined = [o.name for o in sys_.outputs if o.refine]
    disks = [f"disk_{k}_acc" for k in range(len(parts.rotor.disks))]  # every disk's, refined like the heaviest's
    assert refined == ["disk_acc", "machine_floor_acc", "slip_building", "slip_machine", "drift_1", "drift_2", *disks]
    names = [o.name for o in sys_.outputs]
    assert names.index("slip_building") < names.index("slip_machine")
    assert {"normal_machine", "stick_force_machine", "normal_building", "stick_force_building"} <= set(names)
    fixed = [o.name for o in assemble(parts, "fixed", 80.0).outputs]
    assert not any(n.startswith(("normal_", "stick_force_")) for n in fixed)
    assert "slip_machine" in fixed  # a locked isolator's slip is reported (as 0)


def test_the_caches_are_declared_on_the_system(parts):
    sys_ = assemble(parts, "rotor-structure-rfbi", 80.0)
    assert sys_.modal_cache == {}
    assert sys_.phase((STICK,)) is sys_.phase((STICK,))
    from rfbi_cli.motions import combine, harmonic
    from rfbi_cli.solve import METHODS, Excitation, SolverOptions

    t, ax, ay = combine(harmonic(1.0, 1.0, 0.5))
    METHODS["exact"](SolverOptions()).solve(sys_, Excitation(t, ax, ay))
    assert (STICK,) in sys_.modal_cache
