"""The row schema: every column of a result row, as data (docs/model.md section 7).

A *row* is one case in one configuration. A run yields its :data:`OUTPUT_COLUMNS`
(:func:`rfbi_cli.case.simulate.peaks_row`, the JSON of ``rfbi run``); a sweep's table
puts the row keys :data:`KEY_COLUMNS` first, then the swept parameters, then the
outputs. Each column has a name, an Arrow type (by its name: ``int64``, ``double``,
``bool``, ``string``), a unit (``-`` when dimensionless), a human label and a role:

- ``peak``: a response quantity of the run (peaks, residual slips, the least normal force);
- ``count``: a number of isolator phase changes;
- ``flag``: a yes/no of the response (an isolator's uplift);
- ``status``: what became of the run (``bounded``, ``status``, ``message``);
- ``bookkeeping``: the row's keys and the solver's effort (steps, events, wall time);
- ``record``: the ground motion of a study with a suite (:data:`RECORD_COLUMNS`: which
  record, its event, its scale factor, the scaled input's PGA), only in such a study's rows.

The per-isolator columns are generated from :data:`~rfbi_cli.model.system.ISOLATOR_NAMES`
(:func:`output_columns`). The units and labels also go into the Arrow field metadata of a
sweep's parts (:meth:`Column.arrow_field`). This module imports nothing of the package
but the isolator names, so that every layer above the model may use it.
"""

from __future__ import annotations

import re
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from functools import cached_property
from types import MappingProxyType
from typing import TYPE_CHECKING, Literal

from .model.system import ISOLATOR_NAMES

if TYPE_CHECKING:
    import re

    import pyarrow as pa

Role = Literal["peak", "count", "flag", "status", "bookkeeping", "record"]
#: The roles a column may have (see the module docstring).
ROLES: tuple[str, ...] = ("peak", "count", "flag", "status", "bookkeeping", "record")
#: The Arrow types a column may have, by name.
DTYPES: tuple[str, ...] = ("int64", "double", "bool", "string")
#: Statuses of rows that hold a result (kept on resume, evaluated by gates); the others
#: (``failed``, ``timeout``) have no values and run again.
RESULT_STATUSES: tuple[str, ...] = ("ok", "diverged")
#: The paper's subscript of each isolator site (s_R, mu_R for the machine's; s_s, mu_s
#: for the building's); a site without one is subscripted with its name.
SUBSCRIPTS: Mapping[str, str] = MappingProxyType({"machine": "R", "building": "s"})


@dataclass(frozen=True)
class Column:
    """One column of a result row.

    Attributes
    ----------
    name
        The column's name in the table and in the JSON of ``rfbi run``.
    dtype
        Its Arrow type, by name (one of :data:`DTYPES`).
    unit
        Its unit (``-`` when dimensionless).
    label
        A human label without the unit (``peak disk acceleration``).
    role
        One of :data:`ROLES`.
    quantity
        What the column holds, the same for every isolator (``transitions`` for
        ``transitions_machine``); the name for a column that is not per isolator.
    isolator
        The isolator site of a per-isolator column, else None.
    """

    name: str
    dtype: str
    unit: str
    label: str
    role: Role
    quantity: str
    isolator: str | None = None

    @property
    def numeric(self) -> bool:
        """Whether a gate may bound it (numbers and flags, not text)."""
        return self.dtype != "string"

    @property
    def text(self) -> str:
        """The label as ``rfbi run`` prints it: with the unit for a response quantity."""
        return f"{self.label} [{self.unit}]" if self.role == "peak" else self.label

    @property
    def metadata(self) -> dict[str, str]:
        """What the Arrow field of the column carries besides its name and type."""
        return {"unit": self.unit, "label": self.label, "role": self.role}

    @property
    def arrow_type(self) -> "pa.DataType":
        import pyarrow as pa

        return pa.type_for_alias(self.dtype)

    def arrow_field(self) -> "pa.Field":
        """The Arrow field: name, type, and the unit, label and role as metadata."""
        import pyarrow as pa

        return pa.field(self.name, self.arrow_type, metadata=self.metadata)


def _column(name: str, dtype: str, unit: str, label: str, role: Role) -> Column:
    return Column(name, dtype, unit, label, role, name)


#: The keys of a sweep's row, before the swept parameters.
KEY_COLUMNS: tuple[Column, ...] = (
    _column("case_index", "int64", "-", "case index", "bookkeeping"),
    _column("case_id", "string", "-", "case id", "bookkeeping"),
    _column("configuration", "string", "-", "configuration", "bookkeeping"),
    _column("configuration_index", "int64", "-", "configuration index", "bookkeeping"),
    _column("unit_id", "string", "-", "unit id", "bookkeeping"),
)

#: The record axis of a study with a suite (``suite:``), after the row keys: only its rows
#: have them (a study without a suite, and ``rfbi run``, keep the columns they had).
RECORD_COLUMNS: tuple[Column, ...] = (
    _column("record", "string", "-", "record", "record"),
    _column("event", "string", "-", "event", "record"),
    _column("scale_factor", "double", "-", "scale factor of the record", "record"),
    _column("pga_g", "double", "g", "PGA of the scaled horizontal input", "record"),
)

#: Per-isolator quantities: quantity -> (name template, dtype, unit, label template, role);
#: ``{iso}`` is the site's name, ``{sub}`` its subscript (:data:`SUBSCRIPTS`).
_PER_ISOLATOR: Mapping[str, tuple[str, str, str, str, Role]] = MappingProxyType({
    "peak_slip": ("peak_slip_{iso}_m", "double", "m", "peak {iso} slip s_{sub}", "peak"),
    "residual_slip": ("residual_slip_{iso}_m", "double", "m", "residual {iso} slip", "peak"),
    "transitions": ("transitions_{iso}", "int64", "-", "transitions {iso}", "count"),
    "stick_to_slip": ("stick_to_slip_{iso}", "int64", "-", "stick-to-slip transitions {iso}", "count"),
    "slip_to_stick": ("slip_to_stick_{iso}", "int64", "-", "slip-to-stick transitions {iso}", "count"),
    "reversals": ("reversals_{iso}", "int64", "-", "slip reversals {iso}", "count"),
    "min_normal": ("min_normal_{iso}_n", "double", "N", "least normal force on the {iso} isolator", "peak"),
    "uplift": ("uplift_{iso}", "bool", "-", "uplift of the {iso} isolator", "flag"),
})


def subscript(isolator: str) -> str:
    """The paper's subscript of an isolator site (``R`` for the machine's)."""
    return SUBSCRIPTS.get(isolator, isolator)


def isolator_column(quantity: str, isolator: str) -> Column:
    """The column of a per-isolator ``quantity`` for one isolator site.

    Examples
    --------
    >>> isolator_column("min_normal", "machine").name
    'min_normal_machine_n'
    """
    name, dtype, unit, label, role = _PER_ISOLATOR[quantity]
    fill = {"iso": isolator, "sub": subscript(isolator)}
    return Column(name.format(**fill), dtype, unit, label.format(**fill), role, quantity, isolator)


#: Per-disk and per-bearing columns (the equipment's demand beyond the heaviest disk):
#: (name template, unit, label template); ``{k}`` is the disk's or bearing's number, 1.. in
#: the order of ``machine.disks`` / ``machine.bearings``.
_PER_DISK: tuple[tuple[str, str, str], ...] = (
    ("peak_disk{k}_acc_m_s2", "m/s^2", "peak acceleration of disk {k}"),
    ("peak_disk{k}_acc_g", "g", "peak acceleration of disk {k}"),
)
_PER_BEARING: tuple[tuple[str, str, str], ...] = (
    ("peak_bearing{k}_force_n", "N", "peak dynamic force of bearing {k}"),
    ("peak_bearing{k}_journal_m", "m", "peak journal eccentricity in bearing {k}"),
    ("peak_bearing{k}_journal_ratio", "-", "peak journal eccentricity / clearance in bearing {k}"),
)
#: The counts of disks and bearings :data:`OUTPUT_COLUMNS` has columns for (the default
#: machine's: one disk, two bearings); a study of another machine has its own
#: (:func:`output_columns`), and :data:`COLUMNS` knows every number.
DEFAULT_EQUIPMENT: tuple[int, int] = (1, 2)
_EQUIPMENT_NAME = re.compile(r"^peak_(disk|bearing)(\d+)_(.+)$")


def equipment_columns(disks: int, bearings: int) -> tuple[Column, ...]:
    """The per-disk, then per-bearing columns for ``disks`` disks and ``bearings`` bearings.

    A column's ``quantity`` is its name (as for every column that is not per isolator).

    Examples
    --------
    >>> [c.name for c in equipment_columns(1, 1)]
    ['peak_disk1_acc_m_s2', 'peak_disk1_acc_g', 'peak_bearing1_force_n', 'peak_bearing1_journal_m', 'peak_bearing1_journal_ratio']
    """
    out = []
    for table, count in ((_PER_DISK, disks), (_PER_BEARING, bearings)):
        for k in range(1, count + 1):
            for name, unit, label in table:
                out.append(_column(name.format(k=k), "double", unit, label.format(k=k), "peak"))
    return tuple(out)


def equipment_column(name: str) -> Column | None:
    """The column of a per-disk or per-bearing ``name`` of any number (None: not one)."""
    m = _EQUIPMENT_NAME.match(name)
    if m is None or int(m.group(2)) < 1:
        return None
    k = int(m.group(2))
    disks, bearings = (k, 0) if m.group(1) == "disk" else (0, k)
    return next((c for c in equipment_columns(disks, bearings) if c.name == name), None)


def output_columns(isolators: Sequence[str] = ISOLATOR_NAMES,
                   equipment: tuple[int, int] = DEFAULT_EQUIPMENT) -> tuple[Column, ...]:
    """The outputs of one run, in order, for the given isolator sites and ``equipment``
    (the numbers of disks and bearings: :func:`equipment_columns`, after the peak journal
    ratio)."""

    def each(quantity: str) -> list[Column]:
        return [isolator_column(quantity, iso) for iso in isolators]

    return (
        Column("peak_disk_acc_m_s2", "double", "m/s^2", "peak disk acceleration", "peak", "peak_disk_acc"),
        _column("peak_disk_acc_g", "double", "g", "peak disk acceleration", "peak"),
        _column("peak_disk_acc_time_s", "double", "s", "time of the peak disk acceleration (from the window's start)", "peak"),
        Column("peak_floor_acc_m_s2", "double", "m/s^2", "peak floor-N acceleration", "peak", "peak_floor_acc"),
        _column("peak_floor_acc_g", "double", "g", "peak floor-N acceleration", "peak"),
        *each("peak_slip"),
        *each("residual_slip"),
        _column("peak_drift_m", "double", "m", "peak storey drift", "peak"),
        _column("peak_drift_storey", "int64", "-", "storey of the peak drift", "peak"),
        _column("peak_drift_ratio", "double", "-", "peak storey drift ratio", "peak"),
        _column("peak_journal_ratio", "double", "-", "peak journal / clearance", "peak"),
        _column("journal_contact", "bool", "-", "journal beyond one clearance (contact)", "flag"),
        *equipment_columns(*equipment),
        _column("linear_stable", "bool", "-", "linearised system stable at the speed", "flag"),
        _column("linear_max_real_1_s", "double", "1/s", "largest real part, linearised", "peak"),
        _column("linear_linearisation", "string", "-", "linearisation of that real part", "peak"),
        *[isolator_column(q, iso) for iso in isolators
          for q in ("transitions", "stick_to_slip", "slip_to_stick", "reversals", "min_normal", "uplift")],
        _column("bounded", "bool", "-", "bounded", "status"),
        _column("status", "string", "-", "status", "status"),
        _column("message", "string", "-", "message", "status"),
        _column("steps", "int64", "-", "solver steps", "bookkeeping"),
        _column("events", "int64", "-", "events", "bookkeeping"),
        _column("wall_time_s", "double", "s", "solver wall time", "bookkeeping"),
    )


#: The outputs of one run, in order (the keys of ``rfbi run``'s JSON per configuration).
OUTPUT_COLUMNS: tuple[Column, ...] = output_columns()
#: Their names.
OUTPUT_NAMES: tuple[str, ...] = tuple(c.name for c in OUTPUT_COLUMNS)
#: The names of the row keys.
KEY_NAMES: tuple[str, ...] = tuple(c.name for c in KEY_COLUMNS)
#: Outputs a sweep keeps whatever a study's ``outputs`` selects: what became of the run.
ALWAYS_KEPT: tuple[str, ...] = tuple(c.name for c in OUTPUT_COLUMNS if c.role in ("status", "bookkeeping"))


class _Columns(Mapping):
    """Every column by name: the keys, the record columns, :data:`OUTPUT_COLUMNS`, and the per-disk and
    per-bearing columns of any number (:func:`equipment_column`)."""

    def __init__(self, columns: Sequence[Column]):
        self._fixed = {c.name: c for c in columns}

    def __getitem__(self, name: str) -> Column:
        col = self._fixed.get(name)
        if col is None and isinstance(name, str):
            col = equipment_column(name)
        if col is None:
            raise KeyError(name)
        return col

    def __contains__(self, name: object) -> bool:
        return name in self._fixed or (isinstance(name, str) and equipment_column(name) is not None)

    def __iter__(self):
        return iter(self._fixed)

    def __len__(self) -> int:
        return len(self._fixed)


#: Every column of the schema by name (keys and outputs; any disk's or bearing's number).
COLUMNS: Mapping[str, Column] = _Columns(KEY_COLUMNS + RECORD_COLUMNS + OUTPUT_COLUMNS)
#: The names of the record columns.
RECORD_NAMES: tuple[str, ...] = tuple(c.name for c in RECORD_COLUMNS)
#: Columns renamed so that every name carries its unit (after 0.1.0): old name -> new name. A
#: table reader (``rfbi show``, ``rfbi plot``) still accepts the old name for one release,
#: in either direction (an old table read with the new name).
RENAMED: Mapping[str, str] = MappingProxyType({
    "peak_disk_acc": "peak_disk_acc_m_s2",
    "peak_floor_acc": "peak_floor_acc_m_s2",
})


def renamed(name: str, columns: Sequence[str]) -> str | None:
    """The name a table has for ``name`` across :data:`RENAMED` (None when neither).

    Examples
    --------
    >>> renamed("peak_disk_acc", ["peak_disk_acc_m_s2"]), renamed("peak_disk_acc_m_s2", ["peak_disk_acc"])
    ('peak_disk_acc_m_s2', 'peak_disk_acc')
    """
    old = {new: o for o, new in RENAMED.items()}
    for other in (RENAMED.get(name), old.get(name)):
        if other is not None and other in columns:
            return other
    return None


def run_table(isolators: Sequence[str] = ISOLATOR_NAMES) -> tuple[tuple[str, str, str], ...]:
    """The rows of the table ``rfbi run`` prints: ``(text, column, format)``, in order."""
    byname = {c.name: c for c in output_columns(isolators)}

    def row(name: str, fmt: str, text: str | None = None) -> tuple[str, str, str]:
        return (byname[name].text if text is None else text, name, fmt)

    def each(quantity: str, fmt: str) -> list[tuple[str, str, str]]:
        return [row(isolator_column(quantity, iso).name, fmt) for iso in isolators]

    slips = [row(isolator_column(q, iso).name, "{:.5f}") for iso in isolators for q in ("peak_slip", "residual_slip")]
    return (
        row("peak_disk_acc_m_s2", "{:.4f}"),
        row("peak_disk_acc_g", "{:.4f}"),
        row("peak_disk_acc_time_s", "{:.3f}", "  at time [s]"),  # under the peak it dates
        row("peak_floor_acc_g", "{:.4f}"),
        *slips,
        row("peak_drift_m", "{:.5f}"),
        row("peak_drift_ratio", "{:.5f}"),  # printed when building.storey_height is set
        row("peak_journal_ratio", "{:.4f}"),
        row("journal_contact", "{}", "journal contact (> 1 clearance)"),
        row("linear_stable", "{}", "stable, linearised"),
        row("linear_max_real_1_s", "{:.4f}", "  max real part [1/s]"),
        row("linear_linearisation", "{}", "  linearisation"),
        *each("transitions", "{:d}"),
        row("bounded", "{}"),
        row("steps", "{:d}"),
        row("events", "{:d}"),
    )


def arrow_fields(names: Sequence[str]) -> list["pa.Field"]:
    """The Arrow fields (with their metadata) of schema columns ``names``, in that order."""
    return [COLUMNS[n].arrow_field() for n in names]


# --------------------------------------------------------------------------- history columns


@dataclass(frozen=True)
class HistoryColumn:
    """One kind of column of a history table (``rfbi run --history``, a study's histories).

    Attributes
    ----------
    channel
        The solver's output channel it holds, as a template: ``{iso}`` an isolator site,
        ``{k}`` a number (floor, storey, bearing), ``{c}`` a direction (``x``, ``y``),
        ``{name}`` any name. History tables written up to 0.1.0 name their columns so.
    column
        The column's name: the channel's with its unit (``slip_{iso}_m``).
    unit
        Its unit (``-`` when it has none: text, the configuration).
    label
        What it holds.
    number
        What the column's number is the channel's ``{k}`` plus: the solver numbers disks
        and bearings from 0 (in the order of ``machine.disks``, ``machine.bearings``), the
        tables from 1, as the peak columns (``peak_disk1_acc_g``), floors and storeys are.
    legacy
        The column's name as tables written before the tables numbered disks and bearings
        from 1 wrote it (``disk_{k}_acc_m_s2``, ``k`` from 0): read as this column
        (:func:`history_renamed`). The new name is spelled as the peak columns are
        (``disk1_acc_m_s2``), so that an old name is never taken for a new one.
    """

    channel: str
    column: str
    unit: str
    label: str
    number: int = 0
    legacy: str | None = None

    @cached_property
    def pattern(self) -> "re.Pattern[str]":
        """The channel names the template matches."""
        return _template_regex(self.channel)

    @cached_property
    def column_pattern(self) -> "re.Pattern[str]":
        """The column names of this kind."""
        return _template_regex(self.column)

    @cached_property
    def legacy_pattern(self) -> "re.Pattern[str] | None":
        """The names of :attr:`legacy` (None: it has none)."""
        return _template_regex(self.legacy) if self.legacy else None

    def name(self, groups: Mapping[str, str | None]) -> str:
        """The column's name for a channel's (or a legacy name's) matched ``groups``."""
        parts = dict(groups)
        if parts.get("k") is not None:
            parts["k"] = str(int(parts["k"]) + self.number)
        return self.column.format(**parts)


def _template_regex(template: str) -> "re.Pattern[str]":
    import re

    parts = {"iso": f"(?P<iso>{'|'.join(map(re.escape, ISOLATOR_NAMES))})", "k": r"(?P<k>\d+)",
             "c": "(?P<c>[xy])", "name": r"(?P<name>[a-z0-9_]+?)"}
    return re.compile(re.sub(r"\\\{(\w+)\\\}", lambda m: parts[m.group(1)], re.escape(template)))


#: The columns of a history table, in the order they are matched: a channel takes the
#: first that matches it (the last, any acceleration, catches a channel added later).
HISTORY_COLUMNS: tuple[HistoryColumn, ...] = (
    HistoryColumn("configuration", "configuration", "-", "the configuration"),
    HistoryColumn("time_s", "time_s", "s", "time from the window's start (excitation.start of the records)"),
    HistoryColumn("ground_acc_{c}", "ground_acc_{c}_m_s2", "m/s^2", "the ground input, horizontal (x) and vertical (y)"),
    HistoryColumn("disk_acc", "disk_acc_m_s2", "m/s^2", "absolute x-acceleration of the disk"),
    HistoryColumn("machine_floor_acc", "machine_floor_acc_m_s2", "m/s^2", "absolute x-acceleration of the machine's floor"),
    HistoryColumn("machine_mat_acc", "machine_mat_acc_m_s2", "m/s^2", "absolute x-acceleration of the machine's mat"),
    HistoryColumn("floor_{k}_acc", "floor_{k}_acc_m_s2", "m/s^2", "absolute x-acceleration of floor K = 1..p"),
    HistoryColumn("slip_{iso}", "slip_{iso}_m", "m", "the isolator's slip (s_R machine, s_s building)"),
    HistoryColumn("slip_{iso}_vel", "slip_{iso}_vel_m_s", "m/s", "the rate of the isolator's slip"),
    HistoryColumn("phase_{iso}", "phase_{iso}", "-",
                  "`stick`, `slip+`, `slip-`, `free` (mu = 0 or uplift), or `locked` (no such isolator)"),
    HistoryColumn("drift_{k}", "drift_{k}_m", "m", "drift of storey K"),
    HistoryColumn("journal_{k}_{c}", "bearing{k}_journal_{c}_m", "m",
                  "displacement of the journal of bearing K (K = 1.. in the order of machine.bearings) "
                  "relative to the machine's base", 1, "journal_{k}_{c}_m"),
    HistoryColumn("disk_{k}_acc", "disk{k}_acc_m_s2", "m/s^2",
                  "absolute x-acceleration of disk K (K = 1.. in the order of machine.disks)", 1, "disk_{k}_acc_m_s2"),
    HistoryColumn("bearing_{k}_force_{c}", "bearing{k}_force_{c}_n", "N",
                  "dynamic force of bearing K (K = 1..) on its journal", 1, "bearing_{k}_force_{c}_n"),
    HistoryColumn("normal_{iso}", "normal_{iso}_n", "N", "the isolator's normal force (it carries the rotor's vertical inertia)"),
    HistoryColumn("{name}_acc", "{name}_acc_m_s2", "m/s^2", "any other absolute acceleration"),
)


def history_kind(channel: str) -> HistoryColumn | None:
    """The :data:`HISTORY_COLUMNS` entry of a channel (None when none matches it)."""
    for kind in HISTORY_COLUMNS:
        if kind.pattern.fullmatch(channel):
            return kind
    return None


def history_column(channel: str) -> str:
    """The name of the history column holding ``channel``: its name with its unit.

    Examples
    --------
    >>> history_column("disk_acc"), history_column("slip_machine_vel"), history_column("journal_0_y")
    ('disk_acc_m_s2', 'slip_machine_vel_m_s', 'bearing1_journal_y_m')
    """
    kind = history_kind(channel)
    if kind is None:
        return channel
    m = kind.pattern.fullmatch(channel)
    assert m is not None
    return kind.name(m.groupdict())


def _legacy_column(name: str) -> str | None:
    """The column an older table's ``name`` is (:attr:`HistoryColumn.legacy`), or None."""
    for kind in HISTORY_COLUMNS:
        m = kind.legacy_pattern.fullmatch(name) if kind.legacy_pattern is not None else None
        if m is not None:
            return kind.name(m.groupdict())
    return None


def history_renamed(columns: Sequence[str]) -> dict[str, str]:
    """The columns of an older history table (old name -> new name), so that a reader
    (``rfbi plot-history``) takes an old file too: those written before the columns named
    their units (the channel's name: ``disk_acc``, ``journal_0_x``) and those written
    before disks and bearings were numbered from 1 (:attr:`HistoryColumn.legacy`:
    ``journal_0_x_m`` is bearing 1's). A current name is never renamed (it is spelled
    otherwise: ``bearing1_journal_x_m``), so no column is shifted twice; a column whose
    new name is there already is left alone.

    Examples
    --------
    >>> history_renamed(["time_s", "disk_acc", "slip_machine", "slip_machine_vel"])
    {'disk_acc': 'disk_acc_m_s2', 'slip_machine': 'slip_machine_m', 'slip_machine_vel': 'slip_machine_vel_m_s'}
    >>> history_renamed(["time_s", "journal_0_x", "journal_1_x_m", "disk_0_acc_m_s2"])
    {'journal_0_x': 'bearing1_journal_x_m', 'journal_1_x_m': 'bearing2_journal_x_m', 'disk_0_acc_m_s2': 'disk1_acc_m_s2'}
    >>> history_renamed(["time_s", "disk_acc_m_s2", "slip_machine_m", "bearing1_journal_x_m", "disk2_acc_m_s2"])
    {}
    """
    have = set(columns)
    out = {}
    for c in columns:
        new = _legacy_column(c)
        if new is None:
            new = history_column(c)
        if new != c and new not in have:
            out[c] = new
    return out
