"""A scenario target spectrum from a published ground-motion model (the optional ``pygmm``).

``gmm:m=<M>,r=<km>,vs30=<m/s>[,model=bssa14|ask14|cb14|cy14][,mechanism=SS|NS|RS|U][,epsilon=<e>]``:
the model's median spectrum (times ``exp(epsilon sigma_ln)``: ``epsilon=1`` is the
84th percentile) for magnitude M, distance R (the Joyner-Boore distance; the other NGA-West2
models take it as the rupture and horizontal distances too, with a vertical strike-slip
fault, or a 45° dip for the other mechanisms, reaching the surface) and V_S30. The models are
the NGA-West2 ones (2014) that ``pygmm`` implements: Boore-Stewart-Seyhan-Atkinson (``bssa14``,
the default, which needs no more), Abrahamson-Silva-Kamai, Campbell-Bozorgnia and
Chiou-Youngs. The spectrum is interpolated in log-log between the model's periods (defined
from 0.01 to 10 s) and the PGA is its value at T = 0.

``pygmm`` is imported only here, when such a target is asked for: install it with
``pip install 'rfbi[gmm]'``.
"""

from __future__ import annotations

import math
import warnings

import numpy as np

from ..errors import InputError
from .record import FloatArray

#: The models by short name: the class name in ``pygmm``.
MODELS: dict[str, str] = {
    "bssa14": "BooreStewartSeyhanAtkinson2014",
    "ask14": "AbrahamsonSilvaKamai2014",
    "cb14": "CampbellBozorgnia2014",
    "cy14": "ChiouYoungs2014",
}
#: Fault mechanisms the models take: unspecified, strike-slip, normal, reverse.
MECHANISMS = ("U", "SS", "NS", "RS")


def _pygmm():
    try:
        import pygmm
    except ImportError:
        raise InputError("a gmm: target needs the optional package pygmm (pip install 'rfbi[gmm]')",
                         source="target") from None
    return pygmm


def scenario_spectrum(magnitude: float, distance: float, vs30: float, model: str = "bssa14", mechanism: str = "SS",
                      epsilon: float = 0.0) -> tuple[str, FloatArray, FloatArray]:
    """The scenario spectrum of a ground-motion model (see the module docstring):
    ``(name, periods, Sa in g)``, the PGA at period 0 first
    (:func:`~rfbi_cli.motions.targets.parse_target` makes it a target)."""
    if model not in MODELS:
        raise InputError(f"expected model={'|'.join(MODELS)}, found {model!r}", source="target")
    mechanism = mechanism.upper()
    if mechanism not in MECHANISMS:
        raise InputError(f"expected mechanism={'|'.join(MECHANISMS)}, found {mechanism!r}", source="target")
    for key, value, ok in (("m", magnitude, 0 < magnitude < 10), ("r", distance, distance >= 0),
                           ("vs30", vs30, vs30 > 0), ("epsilon", epsilon, abs(epsilon) <= 5)):
        if not (math.isfinite(value) and ok):
            raise InputError(f"expected a plausible {key}, found {value:g}", source="target")
    pygmm = _pygmm()
    dip = 90.0 if mechanism in ("SS", "U") else 45.0
    scenario = pygmm.Scenario(mag=magnitude, dist_jb=distance, dist_rup=distance, dist_x=distance, dist_y0=0.0,
                              v_s30=vs30, mechanism=mechanism, dip=dip, depth_tor=0.0)
    with warnings.catch_warnings():  # pygmm warns of values beyond a model's range: said once, below
        warnings.simplefilter("ignore")
        gm = getattr(pygmm, MODELS[model])(scenario)
    periods = np.asarray(gm.periods, dtype=float)
    sa = np.asarray(gm.spec_accels, dtype=float) * np.exp(epsilon * np.asarray(gm.ln_stds, dtype=float))
    pga = float(gm.pga) * math.exp(epsilon * float(gm.ln_std_pga))
    tt, ss = np.concatenate([[0.0], periods]), np.concatenate([[pga], sa])
    name = f"{model.upper()} M{magnitude:g} R={distance:g} km Vs30={vs30:g} m/s {mechanism}"
    if epsilon:
        name += f" eps={epsilon:g}"
    return name, tt, ss
