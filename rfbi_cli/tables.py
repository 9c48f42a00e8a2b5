"""Writing tables at the edge: Parquet (with metadata) or CSV, chosen by suffix, atomically."""

from __future__ import annotations

import json
from collections.abc import Mapping
from pathlib import Path
from typing import TYPE_CHECKING, Any

from .errors import InputError
from .io import atomic_write, metadata_json

#: Key under which rfbi stores its JSON metadata in a Parquet file's schema.
META_KEY = b"rfbi"

if TYPE_CHECKING:
    import pandas as pd


def write_table(frame: pd.DataFrame, path: str | Path, metadata: Mapping[str, Any] | None = None) -> Path:
    """Write ``frame`` to ``path`` (.parquet or .csv) via a temporary file and a rename.

    Parquet files carry ``metadata`` as JSON under the schema key ``rfbi``; read it back
    with :func:`read_metadata`. CSV files carry no metadata.
    """
    import pyarrow as pa
    import pyarrow.parquet as pq

    path = Path(path)
    suffix = path.suffix.lower()
    if suffix not in (".parquet", ".csv"):
        raise InputError(f"expected a .parquet or .csv file name, got {path.name!r}", param="out")

    def write(tmp: Path) -> None:
        if suffix == ".parquet":
            table = pa.Table.from_pandas(frame, preserve_index=False)
            meta = dict(table.schema.metadata or {})
            meta[META_KEY] = metadata_json(metadata or {}).encode()
            pq.write_table(table.replace_schema_metadata(meta), tmp, write_page_checksum=True)
        else:
            frame.to_csv(tmp, index=False)

    atomic_write(path, write)
    return path


def read_metadata(path: str | Path) -> dict[str, Any]:
    """The rfbi metadata of a Parquet file written by :func:`write_table`."""
    import pyarrow.parquet as pq

    meta = pq.read_schema(path).metadata or {}
    return json.loads(meta.get(META_KEY, b"{}"))

