"""One case over a suite: ``rfbi run --suite``.

The case (its config) runs once per record of the suite, each record's horizontal (and its
vertical) with their scale factors in place of ``excitation.horizontal`` and
``excitation.vertical``, exactly as a study with ``base:`` and ``suite:`` runs it: the
suite is resolved and scaled by :func:`.suite.load_suite_of_study`, the statistics over
the records are those of ``rfbi stats`` (:func:`.stats.record_statistics`).

``--suite`` names either a YAML file holding a study's ``suite:`` section (and nothing
else, so that it can be pasted into a study), or records as ``rfbi spectra`` takes them
(``library``, a folder or glob of PEER .AT2 files, a record), run unscaled. A case file may
also hold the ``suite:`` section beside its config (``rfbi run case.yaml``).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from ..config.schema import Config
from ..errors import InputError
from .suite import SUITE_KEYS, StudySuite

#: The suffixes of a suite file (anything else is a records spec).
SUITE_FILE_SUFFIXES = (".yaml", ".yml")
#: The peak columns ``rfbi run --suite`` prints per record (every peak is in ``--out``).
PRINTED = (("peak_disk_acc_g", "disk acc [g]", ".4f"), ("peak_floor_acc_g", "floor-N acc [g]", ".4f"),
           ("peak_slip_machine_m", "slip s_R [m]", ".5f"), ("peak_slip_building_m", "slip s_s [m]", ".5f"),
           ("peak_drift_m", "drift [m]", ".5f"), ("peak_journal_ratio", "journal/h [-]", ".4f"))
#: The statistics printed under the records (every one of :data:`.stats.STATISTICS` is in ``--out``).
PRINTED_STATS = ("mean", "median", "beta", "design")


def window_of(cfg: Config) -> dict[str, Any]:
    """The window the runs apply (``excitation.start``, ``duration``, ``taper``)."""
    e = cfg.excitation
    return {"start": e.start, "duration": e.duration, "taper": e.taper}


def load_run_suite(text: str, cfg: Config, cwd: Path | None = None, in_case: bool = False) -> tuple[StudySuite, Path]:
    """The suite ``rfbi run --suite TEXT`` names, scaled over ``cfg``'s window, and the
    folder its record references are relative to. ``in_case``: ``TEXT`` is the case file
    itself, whose ``suite:`` section sits beside the config's keys.

    Raises
    ------
    InputError
        A suite file's problem names the file, its key and line (as a study's); a records
        spec's names ``--suite`` (parameter ``suite``); a config that sets the records
        itself names its file and key.
    """
    from .suite import load_suite_of_study

    for path in cfg._where.where if getattr(cfg, "_where", None) is not None else ():
        key = ".".join(str(p) for p in path)
        if any(key == k or key.startswith(k + ".") for k in SUITE_KEYS):
            source, line = cfg.locate(*path)
            raise InputError("--suite takes the records from the suite: set no excitation.horizontal or "
                             "excitation.vertical", source, key, line)
    window = window_of(cfg)
    p = Path(text).expanduser()
    if p.suffix.lower() in SUITE_FILE_SUFFIXES:
        from ..config.loader import read_yaml

        raw, lines = read_yaml(p)
        others = [k for k in raw if k != "suite"]
        if others and not in_case:
            raise InputError("a suite file holds a study's suite: section only (records, scale, target, ...), "
                             f"got the key {others[0]!r}", str(p), str(others[0]), lines.get((others[0],)))
        if "suite" not in raw:
            raise InputError("expected a suite: section (records, scale, target, ...)", str(p), "suite", 1)
        return load_suite_of_study(raw["suite"], str(p), lines, p.parent, window), p.parent
    base = cwd if cwd is not None else Path.cwd()
    try:
        return load_suite_of_study({"records": text}, "", {}, base, window), base
    except InputError as err:
        raise InputError(err.message, param="suite") from None


def record_config(cfg: Config, suite: StudySuite, name: str) -> Config:
    """``cfg`` with record ``name``'s components and factors (validated as a whole)."""
    from ..config.loader import Provenance, validate

    data = cfg.model_dump()
    for key, value in suite.overrides[name].items():
        section, field = key.split(".")
        data[section][field] = None if value is None else dict(value)
    prov = getattr(cfg, "_where", None) or Provenance()
    return validate(data, prov, "config")


@dataclass
class RecordRun:
    """One record's runs: its scaled record, its excitation and one result per configuration."""

    name: str
    values: dict[str, Any]  # the record columns (record, event, scale_factor, pga_g)
    remark: str
    excitation: Any
    cases: list
    spectra: list = field(default_factory=list)  # (configuration, FloorSpectra) of its ok runs


@dataclass
class SuiteRun:
    """A case over a suite: every record's runs and the statistics over the records."""

    suite: StudySuite
    records: list[RecordRun]
    configurations: list[str]

    def frame(self):  # noqa: ANN201 - a DataFrame
        """One row per record and configuration: the keys ``rfbi stats`` groups by, the
        record columns, then the run's row."""
        import pandas as pd

        rows = []
        for rec in self.records:
            for c in rec.cases:
                conf_index = self.configurations.index(c.configuration)
                rows.append({"case_index": 0, "configuration": c.configuration, "configuration_index": conf_index,
                             **rec.values, **c.row})
        return pd.DataFrame(rows)

    def statistics(self):  # noqa: ANN201 - a DataFrame
        """The statistics over the records per configuration (:func:`.stats.record_statistics`)."""
        from .stats import record_statistics

        return record_statistics(self.frame(), ["record"])

    def spectra_frame(self):  # noqa: ANN201 - a DataFrame
        """The floor spectra of every record's ok runs: ``record``, ``event``,
        ``scale_factor``, then the tidy columns of ``rfbi run --spectra``."""
        import pandas as pd

        from ..case.floor_spectra import spectra_frame

        frames = []
        for rec in self.records:
            frame = spectra_frame(rec.spectra)
            for k, name in enumerate(("record", "event", "scale_factor")):
                frame.insert(k, name, rec.values[name])
            frames.append(frame)
        return pd.concat(frames, ignore_index=True)

    def spectra_statistics(self):  # noqa: ANN201 - a DataFrame
        """The floor spectra's statistics over the records per configuration, location,
        damping and period (:func:`.spectra_table.spectra_statistics`)."""
        from .spectra_table import spectra_statistics

        return spectra_statistics(self.spectra_frame())

    def spectra_text(self) -> str:
        """Per damping ratio, location (rows) and configuration (columns): the largest mean
        Sa over the records and its period, the median's and the 84th percentile's there."""
        stats = self.spectra_statistics()
        if stats.empty:
            return "floor spectra: none (no run ended ok)"
        confs = [c for c in self.configurations if c in set(stats["configuration"])]
        width = max(38, *(len(c) + 2 for c in confs))
        lines = []
        for zeta, by_zeta in stats.groupby("damping", sort=True):
            lines.append(f"floor spectra over the records, {zeta:.0%} damping: the largest mean Sa [g] "
                         f"(median / 84 %) at T [s]")
            lines.append(f"{'':12}" + "".join(f"{c:>{width}}" for c in confs))
            for loc in dict.fromkeys(by_zeta["location"]):
                cells = []
                for conf in confs:
                    g = by_zeta[(by_zeta["location"] == loc) & (by_zeta["configuration"] == conf)]
                    if g.empty:
                        cells.append("-")
                        continue
                    top = g.loc[g["mean_g"].idxmax()]
                    cells.append(f"{top['mean_g']:.3f} ({top['median_g']:.3f} / {top['p84_g']:.3f}) "
                                 f"at {top['period_s']:.3g}")
                lines.append(f"{loc:12}" + "".join(f"{c:>{width}}" for c in cells))
        return "\n".join(lines)

    @property
    def failed(self) -> bool:
        return any(c.row["status"] == "failed" for rec in self.records for c in rec.cases)

    def text(self) -> str:
        """Per configuration: each record's factor, PGA and peaks, then the statistics."""
        stats = self.statistics()
        s = self.suite
        rule = s.spec.scale + (f" to {s.target_name}" if s.target_name else "")
        if s.spec.range and s.spec.scale in ("lsq", "suite"):
            rule += f" over {s.spec.range[0]:g}-{s.spec.range[1]:g} s"
        lines = [f"suite {s.name}: {len(self.records)} record(s), scale {rule}"]
        width = max([len(r.name) for r in self.records] + [24])
        head = f"{'record':<{width}} {'factor':>7} {'PGA [g]':>8}" + "".join(f" {label:>16}" for _, label, _ in PRINTED)
        for conf in self.configurations:
            lines += ["", f"{conf}:", head]
            for rec in self.records:
                case = next(c for c in rec.cases if c.configuration == conf)
                cells = "".join(f" {_cell(case.row.get(col), fmt):>16}" for col, _, fmt in PRINTED)
                status = "" if case.row["status"] == "ok" else f"  ({case.row['status']})"
                flag = f"  (!) {rec.remark}" if rec.remark else ""
                lines.append(f"{rec.name:<{width}} {rec.values['scale_factor']:>7.3f} {rec.values['pga_g']:>8.4f}"
                             f"{cells}{status}{flag}")
            row = stats[stats["configuration"] == conf].iloc[0]
            n = int(row["records"])
            for stat in PRINTED_STATS:
                label = stat if stat != "design" else f"design ({'mean' if n >= _design_min() else 'max'}, {n} rec.)"
                fmt = ".4f" if stat == "beta" else None
                cells = "".join(f" {_cell(row.get(f'{stat}:{col}'), fmt or f):>16}" for col, _, f in PRINTED)
                lines.append(f"{label:<{width}} {'':>7} {'':>8}{cells}")
        return "\n".join(lines)

    def payload(self, cfg: Config) -> dict:
        """``rfbi run --suite --out``: the suite, the config, every record's rows and the statistics."""
        from .. import __version__

        stats = self.statistics()
        return {"package_version": __version__, "suite": self.suite.metadata(),
                "config": cfg.model_dump(mode="json"),
                "records": [{**rec.values, "excitation": rec.excitation.name,
                             "record_checksum": rec.excitation.checksum,
                             "cases": {c.configuration: c.row for c in rec.cases}} for rec in self.records],
                "statistics": [{k: _plain(v) for k, v in r.items()} for r in stats.to_dict(orient="records")]}


def _design_min() -> int:
    from .stats import DESIGN_MIN_RECORDS

    return DESIGN_MIN_RECORDS


def _plain(v: Any) -> Any:
    return v.item() if hasattr(v, "item") else v


def _cell(v: Any, fmt: str) -> str:
    if v is None or (isinstance(v, float) and math.isnan(v)):
        return "nan"
    return format(float(v), fmt)


def run_suite_case(cfg: Config, suite: StudySuite, base_dir: Path, configurations: Sequence[str],
                   log: Any = None, spectra: Any = None) -> SuiteRun:
    """Run ``cfg``'s ``configurations`` once per record of ``suite`` (in its order).

    The machine, building and isolators are the same for every record: the parts and the
    coupled systems are built once and shared (``system_cache``), as a sweep's worker does.
    ``log(i, n, name)`` is called before each record. With ``spectra`` (a
    :class:`~rfbi_cli.config.schema.Spectra`), every ok run's floor spectra are computed
    (:func:`~rfbi_cli.case.floor_spectra.floor_spectra`, as ``rfbi run --spectra``).
    """
    from ..case.floor_spectra import floor_spectra

    from ..case.build import build_parts
    from ..case.excitation import make_excitation
    from ..case.simulate import run_case

    parts = build_parts(cfg)
    systems: dict = {}
    phases: dict = {}
    out = []
    for i, name in enumerate(suite.names()):
        if log is not None:
            log(i, len(suite.records), name)
        rcfg = record_config(cfg, suite, name)
        exc = make_excitation(rcfg, base_dir)
        cases = run_case(rcfg, configurations, excitation=exc, parts=parts, base_dir=base_dir,
                         system_cache=systems, phase_cache=phases, history=spectra is not None)
        runs = [] if spectra is None else [(c.configuration, floor_spectra(c.result.history, exc, spectra))
                                           for c in cases if c.row["status"] == "ok"]
        out.append(RecordRun(name, suite.row_values(name), suite.by_name[name].record.remark or "", exc, cases, runs))
    return SuiteRun(suite, out, list(configurations))
