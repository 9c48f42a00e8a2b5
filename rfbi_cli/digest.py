"""Stable digests: a hash of JSON data, the same in every process, run and platform; and
of arrays' contents (a cache key). And the bound of a cache so keyed (:func:`evict_oldest`)."""

from __future__ import annotations

import hashlib
import json
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from collections.abc import MutableMapping

    import numpy as np


def canonical(obj: Any) -> str:
    """Deterministic JSON: sorted keys, no spaces, floats by their shortest repr."""
    return json.dumps(obj, sort_keys=True, separators=(",", ":"), allow_nan=True)


def digest(obj: Any, n: int = 16) -> str:
    """The first ``n`` hex digits of the SHA-256 of :func:`canonical`.

    Examples
    --------
    >>> digest({"b": 1, "a": 0.1}) == digest({"a": 0.1, "b": 1})
    True
    >>> digest({"a": 0.1, "b": 1})
    '158d35d8b578c605'
    """
    return hashlib.sha256(canonical(obj).encode()).hexdigest()[:n]


def arrays_digest(*arrays: "np.ndarray") -> str:
    """The SHA-256 (hex) of arrays' bytes, shapes and dtypes: equal exactly when every array
    is equal bit for bit (a cache key for what is computed from them; -0.0 and 0.0 differ).

    Examples
    --------
    >>> import numpy as np
    >>> arrays_digest(np.eye(2)) == arrays_digest(np.eye(2).copy(order="F"))
    True
    >>> arrays_digest(np.eye(2)) == arrays_digest(np.eye(2).reshape(1, 4))
    False
    """
    import numpy as np

    h = hashlib.sha256()
    for a in arrays:
        a = np.ascontiguousarray(a)
        h.update(f"{a.dtype.str}{a.shape}".encode())
        h.update(a.tobytes())
    return h.hexdigest()


def evict_oldest(cache: "MutableMapping", size: int) -> None:
    """Drop the entries first put into ``cache`` (a dict keeps their order) until it holds at
    most ``size``: the bound of every cache a process keeps across cases.

    Examples
    --------
    >>> c = {"a": 1, "b": 2, "c": 3}
    >>> evict_oldest(c, 2)
    >>> list(c)
    ['b', 'c']
    """
    while len(cache) > size:
        cache.pop(next(iter(cache)))
