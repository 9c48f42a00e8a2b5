"""The config schema, declared as data (pydantic v2 models).

Every value has a type, bounds and a unit here, and its default is the paper's value
(docs/model.md sections 2 and 10): the schema's defaults *are* the embedded default case, and
``configs/paper.yaml`` spells the same numbers out with their units (a test keeps the two
equal). A config file overrides any subset of keys. Constraints that involve two values
(a bearing node inside the shaft, the inner diameter below the outer) live in
:mod:`rfbi_cli.config.checks`, so that every error still names one key.

Every number is finite (``allow_inf_nan=False``) and bounded on both sides: the bounds
are physically generous (a building period of 0.1 ms to 100 s, a speed up to 100,000 rpm,
Young's modulus from 1 MPa to 10 TPa; an isolator's period and friction coefficient up to
1e6, the limits of no restoring force and of an isolator that never slips), so that any value the model can solve is accepted and
a typo of several orders of magnitude (``1e-300``, ``1e308``) is refused with the range.

"""

from __future__ import annotations

from typing import Annotated, Any, Literal, Union

from pydantic import (BaseModel, ConfigDict, Field, PrivateAttr, SerializationInfo, SerializerFunctionWrapHandler,
                      field_validator, model_serializer)


def _f(default: Any, unit: str, doc: str, **bounds: Any) -> Any:
    """A field with its unit and description kept as data."""
    return Field(default, description=doc, json_schema_extra={"unit": unit}, **bounds)


class Strict(BaseModel):
    """Base model: unknown keys are errors; values are validated on assignment too."""

    model_config = ConfigDict(extra="forbid", validate_assignment=True, allow_inf_nan=False)


class Material(Strict):
    E: float = _f(2.078e11, "Pa", "Young's modulus of the shaft", ge=1e6, le=1e13)
    rho: float = _f(7806.0, "kg/m^3", "density of the shaft", ge=1.0, le=1e5)
    nu: float = _f(0.3, "-", "Poisson's ratio (recorded; Euler-Bernoulli elements do not use it)", ge=0, lt=0.5)


class ShaftSection(Strict):
    length: float = _f(..., "m", "element length", gt=0, le=100.0)
    outer_diameter: float = _f(..., "m", "outer diameter", gt=0, le=10.0)
    inner_diameter: float = _f(0.0, "m", "inner diameter (0 = solid)", ge=0, le=10.0)


class Shaft(Strict):
    length: float = _f(2.1, "m", "shaft length (uniform shaft)", gt=0, le=100.0)
    n_elements: int = _f(14, "-", "number of equal elements (uniform shaft)", ge=1, le=2000)
    outer_diameter: float = _f(0.229, "m", "outer diameter (uniform shaft)", gt=0, le=10.0)
    inner_diameter: float = _f(0.0, "m", "inner diameter (uniform shaft; 0 = solid)", ge=0, le=10.0)
    elements: list[ShaftSection] | None = _f(
        None, "-", "a stepped shaft: one entry per element, replacing length/n_elements/diameters"
    )
    rotary_inertia: bool = _f(True, "-", "include the rotary inertia of the shaft elements")
    ei_scale: float = _f(1.0, "-", "factor on the bending stiffness EI (the paper's EI/100: 0.01)", ge=1e-6, le=1e6)


NodeRef = Union[int, Literal["mid"]]


class DiskSpec(Strict):
    node: NodeRef = _f("mid", "-", "node index (negative counts from the end; 'mid' = middle node)")
    mass: float = _f(5670.0, "kg", "disk mass m_d", gt=0, le=1e9)
    transverse_inertia: float = _f(3550.0, "kg m^2", "transverse moment of inertia I_t", ge=0, le=1e9)
    polar_inertia: float = _f(7100.0, "kg m^2", "polar moment of inertia I_p", ge=0, le=1e9)


class FluidFilmSpec(Strict):
    type: Literal["fluid_film"] = _f("fluid_film", "-", "bearing type: 'fluid_film' or 'linear'")
    node: NodeRef = _f(0, "-", "node index (negative counts from the end)")
    viscosity: float = _f(0.14839, "N s/m^2", "lubricant viscosity mu_oil", ge=1e-6, le=100.0)
    diameter: float = _f(0.229, "m", "journal diameter D", gt=0, le=10.0)
    length: float = _f(0.229, "m", "bearing length L", gt=0, le=10.0)
    clearance: float = _f(3.8e-4, "m", "radial clearance h", ge=1e-7, le=0.1)
    load: float = _f(67120.0, "N", "bearing load W (design value, not derived from the rotor)", ge=1e-3, le=1e10)


class LinearBearingSpec(Strict):
    type: Literal["linear"]
    node: NodeRef = _f(0, "-", "node index (negative counts from the end)")
    kxx: float = _f(0.0, "N/m", "stiffness xx", ge=-1e15, le=1e15)
    kxy: float = _f(0.0, "N/m", "stiffness xy (force in x per displacement in y)", ge=-1e15, le=1e15)
    kyx: float = _f(0.0, "N/m", "stiffness yx", ge=-1e15, le=1e15)
    kyy: float = _f(0.0, "N/m", "stiffness yy", ge=-1e15, le=1e15)
    cxx: float = _f(0.0, "N s/m", "damping xx", ge=-1e12, le=1e12)
    cxy: float = _f(0.0, "N s/m", "damping xy", ge=-1e12, le=1e12)
    cyx: float = _f(0.0, "N s/m", "damping yx", ge=-1e12, le=1e12)
    cyy: float = _f(0.0, "N s/m", "damping yy", ge=-1e12, le=1e12)


BearingSpec = Annotated[Union[FluidFilmSpec, LinearBearingSpec], Field(discriminator="type")]


def _default_bearings() -> list:
    return [FluidFilmSpec(node=0), FluidFilmSpec(node=-1)]


class Machine(Strict):
    type: Literal["rotor", "rigid"] = _f("rotor", "-", "'rotor' (finite elements) or 'rigid' (one lumped mass)")
    speed_rpm: float = _f(880.0, "rpm", "spin speed", ge=0, le=1e5)
    material: Material = Field(default_factory=Material)
    shaft: Shaft = Field(default_factory=Shaft)
    disks: list[DiskSpec] = Field(default_factory=lambda: [DiskSpec()], description="rigid disks")
    bearings: list[BearingSpec] = Field(default_factory=_default_bearings, description="bearings")
    bearing_stiffness_scale: float = _f(1.0, "-", "factor on every bearing's K (the paper's K/100: 0.01)", ge=1e-6, le=1e6)
    bearing_damping_scale: float = _f(1.0, "-", "factor on every bearing's C (the paper's C/3: 1/3)", ge=1e-6, le=1e6)
    rigid_mass: float | None = _f(
        None, "kg", "mass of a rigid machine (type 'rigid'); default: the rotor model's mass", gt=0, le=1e9
    )


class Building(Strict):
    storeys: int = _f(3, "-", "number of storeys p (0 = the machine stands on the ground)", ge=0, le=200)
    period: float = _f(0.2, "s", "fundamental period T_s of the fixed-base building (see period_basis)", ge=1e-4, le=100.0)
    period_basis: Literal["bare", "loaded"] = _f(
        "bare", "-", "what T_s is the period of: 'bare' the building alone, 'loaded' the building with the machine and its mat as rigid masses on floor N"
    )
    damping: float = _f(0.04, "-", "damping ratio xi_s of the first mode (stiffness-proportional)", ge=0, lt=1)
    floor_mass_ratio: float = _f(2.0, "-", "floor mass m_i / m_R", ge=1e-6, le=1e6)
    base_mass_ratio: float = _f(3.0, "-", "building mat mass m_bs / m_R", ge=1e-6, le=1e6)
    total_mass_ratio: float | None = _f(
        None, "-", "(m_bs + sum m_i) / m_R; when set, replaces floor_mass_ratio and base_mass_ratio with m_i = m_bs (the paper's Figure 6)", ge=1e-6, le=1e6
    )
    machine_floor: int | None = _f(None, "-", "floor N carrying the machine (default: the top floor)", ge=1)
    storey_height: float | None = _f(None, "m", "storey height, for drift ratios", gt=0, le=100.0)


#: The isolator types ``isolators.<site>.type`` may name. The schema sits above the model and
#: does not import it: each is the ``type_name`` of a class in
#: :data:`rfbi_cli.model.isolators.ISOLATOR_TYPES` (a test holds the two equal).
ISOLATOR_TYPE_NAMES: tuple[str, ...] = ("rfbi", "pure_friction", "lrb", "lead_rubber", "edf", "friction_pendulum")
#: The keys of an isolator section that belong to its law, each read by some types only
#: (which: :attr:`parameters` of each type; :mod:`rfbi_cli.config.checks` refuses the others).
ISOLATOR_LAW_KEYS: tuple[str, ...] = ("period", "damping", "mu", "radius", "post_yield_ratio", "yield_ratio")
#: Isolator keys a JSON dump (run ids, echoed configs) leaves out at these values: the
#: RFBI's sections dump as they did before the types existed, so its runs keep their ids.
ISOLATOR_OMITTED: dict[str, Any] = {"type": "rfbi", "radius": None, "post_yield_ratio": None, "yield_ratio": None}


class IsolatorSpec(Strict):
    """The keys every isolator site has: its type and the parameters of the laws."""

    type: Literal["rfbi", "pure_friction", "lrb", "lead_rubber", "edf", "friction_pendulum"] = _f(
        "rfbi", "-", "isolator type: 'rfbi' (friction + spring + damper), 'pure_friction', 'lrb' (laminated rubber), "
        "'lead_rubber' (bilinear), 'edf' (elastomer + friction plate), 'friction_pendulum' (docs/model.md, isolator types)")
    radius: float | None = _f(None, "m", "friction_pendulum: radius of curvature R (instead of period: T_b = 2 pi sqrt(R/g))",
                              gt=0, le=1e12)
    post_yield_ratio: float | None = _f(None, "-", "lead_rubber: post-yield stiffness ratio alpha = k_post / k_0 (default 0.1)",
                                        ge=0, le=1)
    yield_ratio: float | None = _f(None, "-", "lead_rubber: yield force F_y / (M g), M the carried mass (default 0.05)",
                                   ge=0, le=1e6)

    @model_serializer(mode="wrap")
    def _no_default_type(self, handler: SerializerFunctionWrapHandler, info: SerializationInfo) -> dict[str, Any]:
        """An RFBI's section dumps to JSON without ``type`` and the other types' keys
        (:data:`ISOLATOR_OMITTED`), as it did before they existed; Python dumps keep them."""
        out = handler(self)
        if info.mode == "json":
            for key, value in ISOLATOR_OMITTED.items():
                if key in out and out[key] == value:
                    out.pop(key)
        return out


class MachineIsolator(IsolatorSpec):
    period: float = _f(4.0, "s", "isolator period T_bR (rfbi, lrb, edf, friction_pendulum; lead_rubber: of its initial stiffness k_0)", ge=0.01, le=1e6)
    damping: float = _f(0.08, "-", "isolator damping ratio xi_bR (rfbi, lrb, edf, lead_rubber: on T_0)", ge=0, lt=1)
    mu: float = _f(0.1, "-", "friction coefficient mu_R (rfbi, pure_friction, edf, friction_pendulum)", ge=0, le=1e6)
    mat_mass_ratio: float = _f(1.0, "-", "machine mat mass m_bR / m_R", ge=1e-6, le=1e6)


class BuildingIsolator(IsolatorSpec):
    period: float = _f(4.0, "s", "isolator period T_bs (rfbi, lrb, edf, friction_pendulum; lead_rubber: of its initial stiffness k_0)", ge=0.01, le=1e6)
    damping: float = _f(0.08, "-", "isolator damping ratio xi_bs (rfbi, lrb, edf, lead_rubber: on T_0)", ge=0, lt=1)
    mu: float = _f(0.1, "-", "friction coefficient mu_s (rfbi, pure_friction, edf, friction_pendulum)", ge=0, le=1e6)


class Isolators(Strict):
    machine: MachineIsolator = Field(default_factory=MachineIsolator)
    building: BuildingIsolator = Field(default_factory=BuildingIsolator)


class Harmonic(Strict):
    amplitude: float = _f(..., "units", "amplitude A of A sin(2 pi f t + phase)", ge=-1e4, le=1e4)
    frequency: float = _f(..., "Hz", "frequency f", gt=0, le=1e4)
    phase: float = _f(0.0, "rad", "phase")
    dt: float | None = _f(None, "s", "sampling step (default min(period/200, 1 ms))", ge=1e-7, le=10.0)


class Component(Strict):
    record: str | None = _f(None, "-", "record name (see `rfbi records`) or path to a .AT2/.csv file")
    harmonic: Harmonic | None = None
    scale: float = _f(1.0, "-", "scale factor on the component", ge=-1e4, le=1e4)
    units: Literal["g", "m/s2"] | None = _f(None, "-", "units of the file or amplitude (default: the file's; g for CSV, m/s2 for harmonic)")


class Excitation(Strict):
    horizontal: Component | None = Field(default_factory=lambda: Component(record="elcentro-ns"))
    vertical: Component | None = Field(default_factory=lambda: Component(record="elcentro-up"))
    start: float = _f(0.0, "s", "start of the window taken from the records", ge=0, le=1e5)
    duration: float | None = _f(20.0, "s", "length of the window (null: the whole record)", gt=0, le=1e5)
    taper: float = _f(0.0, "s", "cosine taper over the first seconds of the window (0: none; without one, a window starting at a non-zero acceleration is warned about)", ge=0, le=1e5)

    @model_serializer(mode="wrap")
    def _no_zero_taper(self, handler: SerializerFunctionWrapHandler, info: SerializationInfo) -> dict[str, Any]:
        """A zero taper is left out of a JSON dump (run ids, echoed configs): it is the input
        of before the key existed, so those stay as they were. Python dumps (the loader's
        skeleton of known keys) keep it."""
        out = handler(self)
        if info.mode == "json" and not out.get("taper"):
            out.pop("taper", None)
        return out


#: The integrators ``solver.method`` may name. The schema sits above the solvers and does
#: not import them: each name is that of a class registered in :data:`rfbi_cli.solve.METHODS`
#: (a test holds the two equal).
SOLVER_METHODS: tuple[str, ...] = ("exact", "newmark")
#: The largest ``solver.rotor_modes`` (a k above the rotor's DOF count means the full model).
MAX_ROTOR_MODES = 10000


class Solver(Strict):
    method: str = _f("exact", "-", "integrator: 'exact' (event-driven, default) or 'newmark' (the paper's)")
    dt: float | None = _f(None, "s", "step (default: the method's own)", ge=1e-7, le=1.0)
    tolerance: float = _f(1e-9, "-", "relative tolerance of event location and peak search", ge=1e-15, le=0.1)
    output_dt: float = _f(0.005, "s", "step of written time histories", ge=1e-6, le=10.0)
    substeps: int = _f(10, "-", "exact method: history points per input interval (output only; where a run with histories or the energy account checks its bounds first)", ge=1, le=10000)
    check_points: int = _f(2, "-", "exact method: points per input interval where a run without histories checks its bounds first (cost only: events and peaks are bounded between them)", ge=1, le=10000)
    divergence_ratio: float = _f(100.0, "-", "a journal farther than this many bearing clearances from its centre ends the run as diverged", ge=1.0, le=1e6)
    rotor_modes: Union[int, Literal["full"]] = _f(
        24, "-", "rotor coordinates in time integration: k (1 to 10000), the rotor's k lowest undamped modes relative "
        "to its mat plus the static correction and the rigid translations (docs/model.md section 8), or 'full' "
        "(every DOF); k at or above the rotor's DOF count means 'full'",
    )

    @field_validator("rotor_modes", mode="before")
    @classmethod
    def _rotor_modes(cls, value: Any) -> int | str:
        """An integer 1..10000 or 'full' (a bool or a float is neither)."""
        if value == "full" and isinstance(value, str):
            return value
        if isinstance(value, int) and not isinstance(value, bool) and 1 <= value <= MAX_ROTOR_MODES:
            return value
        raise ValueError(f"a number of rotor modes from 1 to {MAX_ROTOR_MODES}, or 'full'")


#: Where a floor response spectrum can be taken (``floor_K`` names floor K of the building).
SPECTRA_LOCATIONS: tuple[str, ...] = ("ground", "floor", "mat")


class Spectra(Strict):
    """Floor response spectra of a run (opt-in): pseudo-acceleration spectra of the absolute
    acceleration at each location (docs/ground-motions.md)."""

    periods: Union[list[float], str] = _f(
        "0.01:10:100", "s", "periods: a list [T1, T2, ...] (each 0 to 100 s; 0 gives the peak acceleration), or "
        "'LO:HI:N', N periods log-spaced from LO to HI")
    damping: list[float] = _f([0.05], "-", "damping ratios of the oscillators, each 0 <= zeta < 1")
    locations: list[str] = _f(
        list(SPECTRA_LOCATIONS), "-", "where: 'ground' (the input), 'floor' (floor N, the machine's), 'mat' (the "
        "machine's mat), 'floor_K' (floor K of the building, 1..storeys)")

    @field_validator("periods")
    @classmethod
    def _periods(cls, value: Any) -> Any:
        from ..motions.spectra import period_grid

        period_grid(value)  # a ValueError names what is wrong
        return value

    @field_validator("damping")
    @classmethod
    def _damping(cls, value: list[float]) -> list[float]:
        if not value or any(not 0.0 <= z < 1.0 for z in value):
            raise ValueError("a non-empty list of damping ratios 0 <= zeta < 1")
        return value

    @field_validator("locations")
    @classmethod
    def _locations(cls, value: list[str]) -> list[str]:
        for loc in value:
            k = loc[len("floor_"):] if loc.startswith("floor_") else ""
            if loc not in SPECTRA_LOCATIONS and not (k.isdigit() and int(k) >= 1):
                raise ValueError(f"locations among {', '.join(SPECTRA_LOCATIONS)} or floor_K (K >= 1)")
        if not value or len(set(value)) != len(value):
            raise ValueError("a non-empty list of distinct locations")
        return value


class Config(Strict):
    """The whole case: machine, building, isolators, excitation, solver (and, opt-in, the
    floor response spectra of a run)."""

    machine: Machine = Field(default_factory=Machine)
    building: Building = Field(default_factory=Building)
    isolators: Isolators = Field(default_factory=Isolators)
    excitation: Excitation = Field(default_factory=Excitation)
    solver: Solver = Field(default_factory=Solver)
    spectra: Spectra | None = Field(None, description="floor response spectra of each run (null: none)")
    _where: Any = PrivateAttr(default=None)  # the loader's Provenance: key path -> (file, line)

    @model_serializer(mode="wrap")
    def _no_spectra(self, handler: SerializerFunctionWrapHandler, info: SerializationInfo) -> dict[str, Any]:
        """No ``spectra`` section is left out of a JSON dump (run ids, echoed configs): the
        spectra are computed from a run and do not change it, so configs keep the dumps they
        had before the key existed. Python dumps keep it."""
        out = handler(self)
        if info.mode == "json" and out.get("spectra") is None:
            out.pop("spectra", None)
        return out

    def locate(self, *path: Any) -> tuple[str, int | None]:
        """``(source, line)`` a key path came from (``("config", None)`` for a default)."""
        if self._where is None:
            return ("config", None)
        source, line = self._where.locate(path)
        return (source or "config", line)


def accepted_range(info: Any, with_unit: bool = True) -> str | None:
    """A field's bounds as text (``in [0.0001, 100] s``, ``> 0``), from its pydantic metadata.

    Examples
    --------
    >>> from rfbi_cli.config.schema import Building
    >>> accepted_range(Building.model_fields["period"])
    'in [0.0001, 100] s'
    >>> accepted_range(Building.model_fields["damping"])
    'in [0, 1)'
    """
    import annotated_types as at

    lo = hi = None
    lo_open = hi_open = False
    for m in getattr(info, "metadata", []):
        if isinstance(m, at.Gt):
            lo, lo_open = m.gt, True
        elif isinstance(m, at.Ge):
            lo = m.ge
        elif isinstance(m, at.Lt):
            hi, hi_open = m.lt, True
        elif isinstance(m, at.Le):
            hi = m.le
    if lo is None and hi is None:
        return None
    unit = (info.json_schema_extra or {}).get("unit", "-") if isinstance(info.json_schema_extra, dict) else "-"
    unit = "" if unit in ("-", "units") or not with_unit else f" {unit}"
    if lo is not None and hi is not None:
        return f"in {'(' if lo_open else '['}{lo:g}, {hi:g}{')' if hi_open else ']'}{unit}"
    if lo is not None:
        return f"{'>' if lo_open else '>='} {lo:g}{unit}"
    return f"{'<' if hi_open else '<='} {hi:g}{unit}"
