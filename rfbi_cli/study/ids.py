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

#: Bump when a change of the physics or the solvers makes old results stale.
MODEL_REVISION = 1


def case_id(case: dict[str, Any]) -> str:
    """Id of one sweep point (its swept parameters)."""
    return digest(case)


def effective_config(cfg: Config, configuration: str) -> dict[str, Any]:
    """The config as it matters to ``configuration``: an isolator it lacks is reset to
    the defaults, so that (for example) ``fixed`` is one run whatever the friction.
    ``solver.rotor_modes: full`` is left out: the full model's runs keep the ids they had
    before the reduced rotor basis existed (their results are the same)."""
    dump = cfg.model_dump(mode="json")
    defaults = json.loads(_default_isolators())
    for name, present in zip(ISOLATOR_NAMES, CONFIGURATIONS[configuration]):
        if not present:
            dump["isolators"][name] = defaults[name]
    dump["solver"].pop("output_dt", None)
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
        if isinstance(v, BaseModel) or (isinstance(v, list) and v and isinstance(v[0], BaseModel)):
            return self._canon(v)
        return canonical(v)

    def ids(self, cfg: Config, configurations: list[str], records: dict[str, str]) -> dict[str, str]:
        """``{configuration: unit id}`` of one config."""
        import hashlib

        sections = {name: self._canon(getattr(cfg, name), ("output_dt",) if name == "solver" else ())
                    for name in type(cfg).model_fields if name != "isolators"}
        iso = {name: self._canon(getattr(cfg.isolators, name)) for name in type(cfg.isolators).model_fields}
        rkey = tuple(sorted(records.items()))
        tail = self._tails.get(rkey)
        if tail is None:
            tail = self._tails[rkey] = f',"records":{canonical(records)},"revision":{canonical(MODEL_REVISION)}}}'
        names = sorted([*sections, "isolators"])
        at = names.index("isolators")
        left = '{"config":{' + "".join(f'"{k}":{sections[k]},' for k in names[:at]) + '"isolators":'
        right = "".join(f',"{k}":{sections[k]}' for k in names[at + 1:]) + "}"
        out = {}
        for conf in configurations:
            present = dict(zip(ISOLATOR_NAMES, CONFIGURATIONS[conf]))
            iso_json = "{" + ",".join(f'"{k}":{iso[k] if present.get(k, True) else self._defaults[k]}'
                                      for k in sorted(iso)) + "}"
            text = f'{left}{iso_json}{right},"configuration":{_json_string(conf)}{tail}'
            out[conf] = hashlib.sha256(text.encode()).hexdigest()[:16]
        return out
