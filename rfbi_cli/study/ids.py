"""Stable ids: a hash of the resolved parameters, the same in every process and run."""

from __future__ import annotations

import json
import math
from functools import lru_cache
from json.encoder import encode_basestring_ascii as _json_string  # what json.dumps uses for a str
from typing import Any

from pydantic import BaseModel

from ..config import Config
from ..config.schema import ISOLATOR_OMITTED, Isolators
from ..digest import canonical, digest
from ..model.system import CONFIGURATIONS, ISOLATOR_NAMES

#: Bump when a change of the physics or the solvers makes old results stale: it is part of every
#: run's id, so a results directory resumed after the change runs its rows again instead of
#: mixing old rows with new ones. 1: up to the reduced rotor basis; 2: the reduced basis by
#: default and the exact solver's bounds between samples (issue 12); 3: the event located in the
#: compiled kernel (peaks within 1e-10 of revision 2, the same events); 4: the whole event path
#: in compiled code, the sampling kernel without fastmath flags and the EDF's series law at
#: mu N(t) (RFBI peaks within 1e-8 of revision 3, the same events; EDF rows where the plate
#: slides change); 5: the bounds checked first at 2 points per input interval
#: (``solver.check_points``, ``solver.substeps`` now the history's alone) and the least normal
#: forces searched between samples like the peaks (peaks within 1e-9 of revision 4, the same
#: events; the least normal forces up to 6e-4 lower); 6: pure friction (and the EDF's sliding plate,
#: a lead-rubber bearing yielding with neither spring nor damper) without a centring spring, the
#: slip integrated in closed form (pure-friction slips up to 1.3e-3 relative, residuals up to 4%;
#: RFBI rows unchanged). ``tests/test_golden.py``
#: pins the golden table's numbers to this revision: new numbers need a new revision.
MODEL_REVISION = 6


def case_id(case: dict[str, Any]) -> str:
    """Id of one sweep point (its swept parameters): :func:`~rfbi_cli.digest.digest` of
    the case, its canonical JSON written directly when every value is a plain scalar."""
    import hashlib

    if not all(type(k) is str for k in case):
        return digest(case)
    parts = []
    for key in sorted(case):
        text = _scalar_json(case[key])
        if text is None:  # a list, a mapping, a non-finite float...
            return digest(case)
        parts.append(f"{_json_string(key)}:{text}")
    return hashlib.sha256(("{" + ",".join(parts) + "}").encode()).hexdigest()[:16]


def _scalar_json(v: Any) -> str | None:
    """A plain scalar as :func:`~rfbi_cli.digest.canonical` writes it (None for anything else)."""
    t = type(v)
    if t is float and math.isfinite(v):
        return float.__repr__(v)  # as json.dumps writes a float
    if t is str:
        return _json_string(v)
    if v is None:
        return "null"
    if t is bool:
        return "true" if v else "false"
    if t is int:
        return int.__repr__(v)
    return None


def effective_config(cfg: Config, configuration: str) -> dict[str, Any]:
    """The config as it matters to ``configuration``: an isolator it lacks is reset to
    the defaults, so that (for example) ``fixed`` is one run whatever the friction.
    ``solver.rotor_modes: full`` is left out: the full model's runs keep the ids they had
    before the reduced rotor basis existed (their results are the same); so is the
    ``spectra`` section (computed from a run, it does not change it)."""
    dump = cfg.model_dump(mode="json")
    defaults = json.loads(_default_isolators())
    for name, present in zip(ISOLATOR_NAMES, CONFIGURATIONS[configuration]):
        if not present:
            dump["isolators"][name] = defaults[name]
    for section in LEFT_OUT:
        dump.pop(section, None)
    for section, fields in DROPPED.items():
        for name in fields:
            dump[section].pop(name, None)
    for name in [n for n, v in dump["solver"].items() if _omitted("Solver", n, v)]:  # (:data:`OMITTED`)
        dump["solver"].pop(name)
    return dump


@lru_cache(maxsize=1)
def _default_isolators() -> str:
    """The default ``isolators`` section, as JSON (made once, copied at each use)."""
    return json.dumps(Isolators().model_dump(mode="json"))


def unit_id(configuration: str, effective: dict[str, Any], records: dict[str, str]) -> str:
    """Id of one run (configuration + effective config + the records' checksums)."""
    return digest({"configuration": configuration, "config": effective, "records": records,
                   "revision": MODEL_REVISION})


#: Config sections a run's id leaves out: computed from a run's output, they do not change it.
LEFT_OUT: tuple[str, ...] = ("spectra",)
#: Fields a run's id leaves out whatever their value, per section (how densely a run's
#: history is written does not change its result).
DROPPED: dict[str, tuple[str, ...]] = {"solver": ("output_dt",)}

#: Fields that a run's id leaves out at these values (model name, field) -> test: the JSON
#: dump of the config leaves out a zero taper (``Excitation``), and :func:`effective_config`
#: a full rotor model, so that runs keep the ids they had before the key existed.
OMITTED: dict[tuple[str, str], Any] = {
    ("Excitation", "taper"): lambda v: not v,
    ("Solver", "rotor_modes"): lambda v: v == "full",
    # an RFBI's isolator section (config.schema.ISOLATOR_OMITTED)
    **{(model, key): (lambda v, d=default: v == d) for model in ("MachineIsolator", "BuildingIsolator")
       for key, default in ISOLATOR_OMITTED.items()},
}


def _omitted(model: str, name: str, value: Any) -> bool:
    """Whether a run's id leaves out field ``name`` of a ``model`` section at ``value``."""
    rule = OMITTED.get((model, name))
    return rule is not None and rule(value)


class UnitIds:
    """:func:`unit_id` of many configs at once, at a fraction of the cost.

    The canonical JSON of a config is that of its sections joined in key order; the
    configs of a study share the sections no case overrides (the same objects:
    :meth:`rfbi_cli.study.spec.Study.case_config`), so each distinct section is
    serialised once. The ids are exactly :func:`unit_id`'s (a test holds them equal).
    """

    def __init__(self) -> None:
        self._json: dict[tuple, tuple[Any, str]] = {}  # (id(section), drop) -> (section, its canonical JSON)
        self._tails: dict[tuple, str] = {}
        self._names: dict[type, list[str]] = {}
        self._iso: dict[tuple, tuple[Any, dict[str, str]]] = {}  # (id(isolators), configurations) -> (it, JSON)
        self._defaults = {k: canonical(v) for k, v in json.loads(_default_isolators()).items()}

    def _canon(self, obj: Any, drop: tuple[str, ...] = ()) -> str:
        """The canonical JSON of a model (or a list of models) from its fields' own,
        each model and list serialised once (by identity); scalars by :func:`canonical`.
        Fields in ``drop`` are left out, and so is every field that the model's JSON dump
        leaves out (:data:`OMITTED`: e.g. a zero taper), as :func:`effective_config` does."""
        key = (id(obj), drop)
        hit = self._json.get(key)
        if hit is not None and hit[0] is obj:
            return hit[1]
        if isinstance(obj, BaseModel):
            model = type(obj).__name__
            names = sorted(n for n in type(obj).model_fields
                           if n not in drop and not _omitted(model, n, getattr(obj, n)))
            text = "{" + ",".join(f'"{n}":{self._value(getattr(obj, n))}' for n in names) + "}"
        else:
            text = "[" + ",".join(self._value(v) for v in obj) + "]"
        self._json[key] = (obj, text)  # the object kept alive: its id is not reused meanwhile
        return text

    def _value(self, v: Any) -> str:
        text = _scalar_json(v)
        if text is not None:
            return text
        if isinstance(v, BaseModel) or (isinstance(v, list) and v and isinstance(v[0], BaseModel)):
            return self._canon(v)
        return canonical(v)

    def ids(self, cfg: Config, configurations: list[str], records: dict[str, str]) -> dict[str, str]:
        """``{configuration: unit id}`` of one config."""
        import hashlib

        names = self._names.get(type(cfg))
        if names is None:  # the sections in key order, isolators apart, the floor spectra left out
            names = self._names[type(cfg)] = sorted(n for n in type(cfg).model_fields if n not in LEFT_OUT)
        rkey = tuple(sorted(records.items()))
        tail = self._tails.get(rkey)
        if tail is None:
            tail = self._tails[rkey] = f',"records":{canonical(records)},"revision":{canonical(MODEL_REVISION)}}}'
        parts = []
        for name in names:
            if name == "isolators":
                parts.append(None)
            else:
                parts.append(f'"{name}":{self._canon(getattr(cfg, name), DROPPED.get(name, ()))}')
        at = parts.index(None)
        left = '{"config":{' + ",".join(parts[:at]) + (',"isolators":' if at else '"isolators":')
        right = "".join("," + p for p in parts[at + 1:]) + "}"
        isolators = self._isolators(cfg.isolators, configurations)
        return {conf: hashlib.sha256(f'{left}{isolators[conf]}{right},"configuration":{_json_string(conf)}{tail}'
                                     .encode()).hexdigest()[:16] for conf in configurations}

    def _isolators(self, section: Any, configurations: list[str]) -> dict[str, str]:
        """``{configuration: the canonical JSON of the isolators section as it matters to it}``
        (an isolator the configuration lacks at its defaults), once per section."""
        key = (id(section), tuple(configurations))
        hit = self._iso.get(key)
        if hit is not None and hit[0] is section:
            return hit[1]
        iso = {name: self._canon(getattr(section, name)) for name in type(section).model_fields}
        out = {}
        for conf in configurations:
            present = dict(zip(ISOLATOR_NAMES, CONFIGURATIONS[conf]))
            out[conf] = "{" + ",".join(f'"{k}":{iso[k] if present.get(k, True) else self._defaults[k]}'
                                       for k in sorted(iso)) + "}"
        self._iso[key] = (section, out)
        return out
