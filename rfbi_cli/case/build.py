"""From a validated config to the physics objects (the one place that reads both)."""

from __future__ import annotations

from collections.abc import MutableMapping

from ..config import Config, n_nodes, resolve_node
from ..digest import canonical, evict_oldest
from ..model.rotor import BEARING_TYPES, Disk, Rotor, ShaftElement


def build_rotor(cfg: Config) -> Rotor:
    """The rotor FE model of ``cfg.machine`` (node references resolved).

    Examples
    --------
    >>> r = build_rotor(Config())
    >>> r.n_dof, r.disk_node, round(r.mass)
    (60, 7, 6345)
    """
    m = cfg.machine
    mat, sh = m.material, m.shaft
    if sh.elements:
        sections = [(s.length, s.outer_diameter, s.inner_diameter) for s in sh.elements]
    else:
        sections = [(sh.length / sh.n_elements, sh.outer_diameter, sh.inner_diameter)] * sh.n_elements
    elements = tuple(
        ShaftElement(l, d, di, mat.E, mat.rho, sh.ei_scale, sh.rotary_inertia) for l, d, di in sections
    )
    nodes = n_nodes(cfg)
    disks = tuple(
        Disk(resolve_node(d.node, nodes), d.mass, d.transverse_inertia, d.polar_inertia) for d in m.disks
    )
    bearings = tuple(
        BEARING_TYPES[b.type](resolve_node(b.node, nodes), **b.model_dump(exclude={"type", "node"}))
        for b in m.bearings
    )
    return Rotor(elements, disks, bearings, m.bearing_stiffness_scale, m.bearing_damping_scale)


#: How many rotors a rotor cache (:func:`cached_rotor`) keeps.
ROTOR_CACHE_SIZE = 8


def cached_rotor(cfg: Config, rotors: "MutableMapping[str, Rotor] | None") -> Rotor:
    """:func:`build_rotor` of ``cfg``, kept in ``rotors`` (a mapping owned by the caller: a
    sweep's worker) by the canonical JSON of the ``machine`` section, all it reads; a rotor
    kept there carries its assembled matrices (read-only) to the next case on it."""
    if rotors is None:
        return build_rotor(cfg)
    key = canonical(cfg.machine.model_dump(mode="json"))
    rotor = rotors.get(key)
    if rotor is None:
        rotor = rotors[key] = build_rotor(cfg)
        evict_oldest(rotors, ROTOR_CACHE_SIZE)
    return rotor


def build_parts(cfg: Config, rotors: "MutableMapping[str, Rotor] | None" = None) -> "Parts":
    """Machine, building and isolators of ``cfg`` (docs/model.md sections 3, 4, 10).

    Masses follow the paper's ratios to the machine's mass m_R: floors m_i, building mat
    m_bs, machine mat m_bR. The storey stiffness gives the bare building the period T_s.
    ``rotors``: a rotor cache (:func:`cached_rotor`), None to build the rotor afresh.

    Examples
    --------
    >>> p = build_parts(Config())
    >>> round(p.machine_mass), round(p.total_mass / p.machine_mass, 6)
    (6345, 11.0)
    """
    from ..model.building import Building
    from ..model.isolators import ISOLATOR_TYPES
    from ..model.system import Parts

    m = cfg.machine
    rotor = cached_rotor(cfg, rotors) if m.type == "rotor" else None
    if rotor is not None:
        m_R = rotor.mass
    else:
        m_R = m.rigid_mass if m.rigid_mass is not None else cached_rotor(cfg, rotors).mass
    b, iso = cfg.building, cfg.isolators
    floor_ratio, base_ratio = b.floor_mass_ratio, b.base_mass_ratio
    if b.total_mass_ratio is not None:  # the paper's Figure 6: m_i = m_bs, their sum given
        floor_ratio = base_ratio = b.total_mass_ratio / (b.storeys + 1)
    m_bR = iso.machine.mat_mass_ratio * m_R
    floor = b.storeys if b.machine_floor is None else b.machine_floor
    on_board = m_R + m_bR if b.period_basis == "loaded" else 0.0
    building = Building.from_period(b.storeys, b.period, b.damping, floor_ratio * m_R, on_board, floor)
    m_bs = base_ratio * m_R
    M_t = m_R + m_bR + m_bs + float(building.floor_masses.sum())
    return Parts(
        rotor=rotor,
        machine_mass=m_R,
        machine_mat_mass=m_bR,
        building=building,
        base_mass=m_bs,
        machine_floor=floor,
        isolators={
            "machine": isolator_of(ISOLATOR_TYPES, "machine", iso.machine, m_R + m_bR),
            "building": isolator_of(ISOLATOR_TYPES, "building", iso.building, M_t),
        },
    )


def isolator_of(types: dict, site: str, spec, mass: float):
    """The isolator of a config section ``spec`` (its ``type`` and the keys that type reads)
    at ``site``, carrying ``mass`` [kg]."""
    kind = types[spec.type]
    return kind.from_params(site, {key: getattr(spec, key) for key in kind.parameters}, mass)
