"""The ground input of one case: a config's excitation block -> one piecewise-linear grid.

Records are read (and windowed, scaled, converted) by :mod:`rfbi_cli.motions`; this module
only maps config keys onto it and names the key of a bad value.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..config import Config
from ..errors import InputError
from ..motions import GroundMotion, combine, harmonic, load_record
from ..solve.base import Excitation


def _component(cfg: Config, name: str, base_dir: Path | None) -> GroundMotion | None:
    comp = getattr(cfg.excitation, name)
    if comp is None:
        return None
    exc = cfg.excitation
    key = f"excitation.{name}"
    try:
        if comp.harmonic is not None:
            hm = comp.harmonic
            duration = (exc.duration or 20.0) + exc.start
            motion = harmonic(hm.amplitude * comp.scale, hm.frequency, duration, dt=hm.dt, phase=hm.phase,
                              units=comp.units or "m/s2")
            from ..motions import window

            return window(motion, exc.start, exc.duration, exc.taper) if exc.start or exc.taper else motion
        kwargs = {"scale": comp.scale, "start": exc.start, "duration": exc.duration}
        if exc.taper:
            kwargs["taper"] = exc.taper
        if comp.units is not None:
            kwargs["units"] = comp.units
        return load_record(_record_path(comp.record, base_dir), **kwargs)
    except InputError as err:
        raise _located(err, cfg, name, comp) from None


def _record_path(record: str, base_dir: Path | None) -> str:
    """A record as :func:`~rfbi_cli.motions.load_record` takes it: a file beside the config
    (or study) first, else the name or path as given."""
    if base_dir is not None and not Path(record).is_absolute() and (base_dir / record).exists():
        return str(base_dir / record)
    return record


def _located(err: InputError, cfg: Config, name: str, comp) -> InputError:  # noqa: ANN001
    """``err`` of one component: when it names no file, the config key (and line) instead
    (the window's taper is a key of the excitation, not of the component)."""
    if err.key == "taper":
        source, line = cfg.locate("excitation", "taper")
        return InputError(err.message, source, "excitation.taper", line)
    if err.source is None or err.source in ("harmonic",):
        key = f"excitation.{name}"
        source, line = cfg.locate("excitation", name, "record" if comp.record else "harmonic")
        return InputError(err.message, source, err.key and f"{key}.{err.key}" or f"{key}.record", line)
    return err


#: Record lengths [s] by (record as given, base directory, units, the file's mtime and
#: size): each record parsed
#: once per process, by whichever of :func:`check_records` and :func:`window_length`
#: asks first.
_LENGTHS: dict[tuple, float] = {}


def _record_length(cfg: Config, name: str, base_dir: Path | None) -> float | None:
    """The length [s] of the record of component ``name`` (None: no record), parsed once
    (:data:`_LENGTHS`); a bad file is an error naming it or the config key."""
    comp = getattr(cfg.excitation, name)
    if comp is None or comp.record is None:
        return None
    path = _record_path(comp.record, base_dir)
    try:
        st = Path(path).stat()
        stamp: tuple = (st.st_mtime_ns, st.st_size)  # a file edited since is parsed again
    except OSError:
        stamp = ()  # a library name, or a missing file (load_record says which)
    key = (comp.record, str(base_dir), comp.units, *stamp)
    if key not in _LENGTHS:
        try:
            motion = load_record(path, **({"units": comp.units} if comp.units else {}))
        except InputError as err:
            raise _located(err, cfg, name, comp) from None
        _LENGTHS[key] = float(motion.duration)
    return _LENGTHS[key]


def check_records(cfg: Config, base_dir: Path | None, seen: set) -> None:
    """Read and parse every record file ``cfg`` names that is not in ``seen`` (then added):
    a study checks each distinct record once, before any case runs, so that a garbage or
    truncated file is one error naming it rather than a failure of every row. The record
    is parsed once for this and :func:`window_length` together."""
    for name in ("horizontal", "vertical"):
        comp = getattr(cfg.excitation, name)
        if comp is None or comp.record is None:
            continue
        key = (comp.record, str(base_dir), comp.units)
        if key in seen:
            continue
        _record_length(cfg, name, base_dir)
        seen.add(key)


def window_length(cfg: Config, base_dir: Path | None) -> float | None:
    """The seconds of input a run of ``cfg`` integrates: its window, cut short by the end
    of its longest record (None for an input with no record and no duration). The
    expected cost of a run (:func:`rfbi_cli.study.shard.unit_cost`) is proportional to it."""
    exc = cfg.excitation
    ends = [n for n in (_record_length(cfg, name, base_dir) for name in ("horizontal", "vertical")) if n is not None]
    if not ends:
        return exc.duration
    left = max(0.0, max(ends) - exc.start)
    return left if exc.duration is None else min(float(exc.duration), left)


def make_excitation(cfg: Config, base_dir: Path | None = None) -> Excitation:
    """The ground input of ``cfg`` on one piecewise-linear grid (docs/model.md section 6)."""
    hor = _component(cfg, "horizontal", base_dir)
    ver = _component(cfg, "vertical", base_dir)
    if hor is None and ver is None:
        source, line = cfg.locate("excitation")
        raise InputError("expected a horizontal or a vertical component", source, "excitation", line)
    if hor is None:
        hor = GroundMotion("none", ver.time.copy(), np.zeros_like(ver.acc), "none", "")
    t, ax, ay = combine(hor, ver, cfg.excitation.duration)
    name = " + ".join(m.name for m in (hor, ver) if m is not None)
    checksum = ";".join(m.checksum for m in (hor, ver) if m is not None)
    return Excitation(np.asarray(t), np.asarray(ax), np.asarray(ay), name, checksum)
