"""The results store: a Parquet dataset directory that belongs to one table.

Files of a results directory ``DIR``:

- ``part-NNNNNN-HHHHHHHHHHHHHHHH.parquet``: the parts, the only files a plain reader
  (``pandas.read_parquet(DIR)``) reads; ``N`` their sequence, ``H`` the first 16 hex
  digits of the SHA-256 of every byte of the file (parts of older tables,
  ``part-NNNNNN.parquet``, have none). No two visible parts ever hold the same key
  (case, configuration): a sweep first rewrites the table it finds into what the study
  keeps (:meth:`ResultStore.replace`), then appends parts of rows not yet in it.
- ``.compact-NNNNNN-H.parquet``: a replacement being installed. It is written whole (through
  a temporary file and a rename) before any part it replaces is removed, names those parts
  in its schema (``rfbi_replaces``), and is renamed to ``part-NNNNNN-H.parquet`` once they
  are gone. A process killed in between leaves it for the next writer, which finishes the
  job (:meth:`ResultStore.recover`). A plain reader, which skips hidden files, sees the
  old parts, fewer of them, or the new one: never a key twice. rfbi's readers
  (:meth:`ResultStore.files`) take the replacement in place of the parts it names, so
  they see the whole table throughout.
- ``.rfbi-table.json``: the table's id (``table_id``, also in every part's metadata) and
  the study that owns it. A part with another id was copied in from another table: it is
  refused, never merged.
- ``.lock``: held (``fcntl.flock``) by the one process writing the directory.
- ``_damaged/``: parts found damaged, set aside by ``rfbi sweep`` (never deleted); plain
  readers skip it.

Parts are written with the digest of their bytes in their name (page headers, pages,
footer: a byte changed anywhere in the file), Parquet page checksums and a checksum of their
footer (column names, types and rfbi metadata; what covers a part of an older table), all
verified on reading: a part that is truncated, empty, garbled or with a flipped bit raises
:class:`DamagedPart`.
"""

from __future__ import annotations

import json
import os
import re
import secrets
import signal
import sys
from collections import Counter
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import TYPE_CHECKING, Any

import pyarrow as pa
import pyarrow.parquet as pq

from ..errors import InputError
from ..io import PUBLIC, atomic_write, metadata_json, write_json
from ..tables import META_KEY

if TYPE_CHECKING:  # pandas where a table is read as a frame: a sweep's start needs none (0.3 s)
    import pandas as pd

#: A part: its sequence number and the first 16 hex digits of the SHA-256 of its bytes
#: (parts written before the digest was named have none).
PART = re.compile(r"^part-(\d{6})(?:-([0-9a-f]{16}))?\.parquet$")
PENDING = re.compile(r"^\.compact-(\d{6})(?:-([0-9a-f]{16}))?\.parquet$")
#: Temporary files of writes a killed process left (atomic_write's names): removed by the next writer.
TEMPORARY = re.compile(r"^\.(tmp-.*\.parquet|.*\.tmp)$")
KEY = ["case_id", "configuration"]
OWNER_FILE = ".rfbi-table.json"
LOCK_FILE = ".lock"
DAMAGED_DIR = "_damaged"
REPLACES_KEY = b"rfbi_replaces"
#: The SHA-256 of a part's column names and types and its rfbi metadata: the footer's own
#: checksum (Parquet's page checksums cover the pages only; the digest in a part's name
#: covers every byte, and this is what covers the footer of a part without one).
FOOTER_KEY = b"rfbi_sha256"

#: Test aid: ``RFBI_TEST_STORE_FAULTS=STAGE:replace:POINT[:sigint]`` kills the process
#: (SIGKILL, or SIGINT with ``:sigint``) at POINT (``written``, ``unlinked-1``,
#: ``unlinked-all``) of the replacement made at STAGE (``reconcile``, ``finish``,
#: ``merge``). Unset in normal use.
FAULTS_ENV = "RFBI_TEST_STORE_FAULTS"


class DamagedPart(InputError):
    """A part that cannot be read whole (its ``source`` is the file)."""


def _fault(stage: str, point: str) -> None:
    spec = os.environ.get(FAULTS_ENV)
    if not spec:
        return
    want, _, how = spec.partition(f"{stage}:replace:{point}")
    if want or (how not in ("", ":sigint")):
        return
    os.kill(os.getpid(), signal.SIGINT if how == ":sigint" else signal.SIGKILL)


def encode_part(table: pa.Table) -> bytes:
    """``table`` as Parquet bytes, a checksum on every page (verified by :func:`read_part`)."""
    sink = pa.BufferOutputStream()
    pq.write_table(table, sink, write_page_checksum=True)
    return sink.getvalue().to_pybytes()


def _sha(data: bytes) -> str:
    import hashlib

    return hashlib.sha256(data).hexdigest()[:16]


def part_name(stem: str, seq: int, data: bytes) -> str:
    """The name of a part (``stem`` ``part``) or of a replacement (``.compact``) holding
    ``data``: its sequence number and the digest of every byte of it."""
    return f"{stem}-{seq:06d}-{_sha(data)}.parquet"


def _write_part(path: Path, data: bytes) -> Path:
    def write(tmp: Path) -> None:
        with open(tmp, "wb") as fh:
            fh.write(data)

    return atomic_write(path, write, mode=PUBLIC, prefix=".tmp-", suffix=".parquet")


def _footer_digest(schema: pa.Schema) -> bytes:
    import hashlib

    text = "|".join(f"{f.name}:{f.type}" for f in schema).encode() + b"|" + (schema.metadata or {}).get(META_KEY, b"")
    return hashlib.sha256(text).hexdigest().encode()


def read_part(path: Path) -> pa.Table:
    """A part, the digest of its bytes (in its name), every page checksum and its footer's
    verified; :class:`DamagedPart` when it is not whole."""
    try:
        m = PART.match(path.name) or PENDING.match(path.name)
        source: Any = path
        if m and m.group(2):  # every byte: page headers, pages, footer, its length and magic
            data = path.read_bytes()
            if _sha(data) != m.group(2):
                raise ValueError(f"its {len(data)} bytes do not match the SHA-256 in its name")
            source = pa.BufferReader(data)
        table = pq.ParquetFile(source, page_checksum_verification=True).read()
        meta = table.schema.metadata or {}
        json.loads(meta.get(META_KEY, b"{}"))
        if FOOTER_KEY in meta and meta[FOOTER_KEY] != _footer_digest(table.schema):
            raise ValueError("its footer does not match its checksum")
    except FileNotFoundError:
        raise
    except (OSError, pa.ArrowException, ValueError) as err:
        reason = str(err).splitlines()[0] if str(err) else type(err).__name__
        raise DamagedPart(f"damaged Parquet part ({reason[:160]}); rerun rfbi sweep on this directory to set it "
                          f"aside and compute its rows again", str(path)) from None
    return table


def new_table_id() -> str:
    return secrets.token_hex(8)


#: Lock file descriptors this process holds; closed in a forked child, so that only the
#: writer holds the lock (a worker outliving it does not).
_HELD: set[int] = set()


def _close_held_in_child() -> None:
    for fd in list(_HELD):
        try:
            os.close(fd)
        except OSError:  # pragma: no cover
            pass
    _HELD.clear()


if hasattr(os, "register_at_fork"):
    os.register_at_fork(after_in_child=_close_held_in_child)


class ResultStore:
    """One study's results directory."""

    def __init__(self, directory: str | Path):
        self.dir = Path(directory)

    # ------------------------------------------------------------------ files

    def parts(self) -> list[Path]:
        if not self.dir.is_dir():
            return []
        return sorted(p for p in self.dir.iterdir() if PART.match(p.name))

    def _next_seq(self) -> int:
        seqs = [int(m.group(1)) for p in (self.dir.iterdir() if self.dir.is_dir() else [])
                if (m := PART.match(p.name) or PENDING.match(p.name))]
        return max(seqs, default=0) + 1

    def _table(self, rows: list[dict[str, Any]] | pa.Table, schema: pa.Schema, metadata: dict[str, Any],
               extra: dict[bytes, bytes] | None = None) -> pa.Table:
        table = rows if isinstance(rows, pa.Table) else pa.Table.from_pylist(rows, schema=schema)
        meta = dict(schema.metadata or {})
        meta[META_KEY] = metadata_json(metadata).encode()
        meta.update(extra or {})
        table = table.replace_schema_metadata(meta)
        return table.replace_schema_metadata({**meta, FOOTER_KEY: _footer_digest(table.schema)})

    def write(self, rows: list[dict[str, Any]], schema: pa.Schema, metadata: dict[str, Any],
              allow_empty: bool = False) -> Path | None:
        """Append ``rows`` as one new part (atomically). No rows write nothing, unless
        ``allow_empty``: an empty part still carries the table's schema and metadata.
        The caller makes sure that no visible part holds their keys."""
        if not rows and not allow_empty:
            return None
        self.dir.mkdir(parents=True, exist_ok=True)
        data = encode_part(self._table(rows, schema, metadata))
        return _write_part(self.dir / part_name("part", self._next_seq(), data), data)

    def replace(self, rows: list[dict[str, Any]] | pa.Table, schema: pa.Schema, metadata: dict[str, Any],
                stage: str = "replace") -> Path:
        """Make ``rows`` the whole table (one part, even when empty), with no instant at
        which a plain reader sees a key twice (see the module docstring)."""
        self.dir.mkdir(parents=True, exist_ok=True)
        old = self.parts()
        seq = self._next_seq()
        names = [p.name for p in old]
        data = encode_part(self._table(rows, schema, metadata, {REPLACES_KEY: json.dumps(names).encode()}))
        pending = _write_part(self.dir / part_name(".compact", seq, data), data)
        final = self.dir / pending.name.lstrip(".").replace("compact-", "part-", 1)
        try:
            _fault(stage, "written")
            for i, p in enumerate(old):
                p.unlink(missing_ok=True)
                if i == 0:
                    _fault(stage, "unlinked-1")
            _fault(stage, "unlinked-all")
            os.replace(pending, final)
        except BaseException:  # Ctrl-C (or any error) midway: finish installing it, then go
            if pending.exists():
                self._install(pending, names)
            raise
        return final

    def _install(self, pending: Path, replaces: list[str]) -> None:
        for name in replaces:
            (self.dir / name).unlink(missing_ok=True)
        os.replace(pending, self.dir / pending.name.lstrip(".").replace("compact-", "part-", 1))

    def recover(self) -> None:
        """Finish the replacements a killed process left; remove its temporary files.
        Only the directory's writer (holding :meth:`lock`) calls this."""
        if not self.dir.is_dir():
            return
        for p in sorted(self.dir.iterdir()):
            m = PENDING.match(p.name)
            if m:
                try:
                    replaces = json.loads((pq.read_schema(p).metadata or {})[REPLACES_KEY])
                except (OSError, pa.ArrowException, KeyError, ValueError):
                    self.set_aside(p)  # cannot happen (written whole, then renamed): kept, never lost
                    continue
                self._install(p, replaces)
        for d in (self.dir, self.dir / "histories"):
            if d.is_dir():
                for p in d.iterdir():
                    if TEMPORARY.match(p.name) and p.is_file():
                        p.unlink(missing_ok=True)

    def set_aside(self, part: Path) -> Path:
        """Move a damaged part to ``_damaged/`` (never deleted); its new path."""
        dest_dir = self.dir / DAMAGED_DIR
        dest_dir.mkdir(exist_ok=True)
        dest = dest_dir / part.name.lstrip(".")
        n = 1
        while dest.exists():
            dest = dest_dir / f"{part.name.lstrip('.')}.{n}"
            n += 1
        os.replace(part, dest)
        return dest

    def set_aside_damaged(self) -> list[tuple[Path, Path, str]]:
        """Every damaged part moved aside: ``(part, where it went, why)``."""
        out = []
        for p in self.parts():
            try:
                read_part(p)
            except DamagedPart as err:
                out.append((p, self.set_aside(p), err.message.partition(";")[0]))
        return out

    @contextmanager
    def lock(self) -> Iterator[None]:
        """Hold the directory's lock; wait (one line on stderr) while another process holds it."""
        import fcntl

        try:
            self.dir.mkdir(parents=True, exist_ok=True)
            fd = os.open(self.dir / LOCK_FILE, os.O_RDWR | os.O_CREAT, PUBLIC)
        except OSError as err:
            raise InputError(f"cannot write a results table here: {err.strerror}", str(self.dir), param="out") from None
        try:
            try:
                fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except BlockingIOError:
                pid = os.pread(fd, 32, 0).decode(errors="replace").strip() or "?"
                print(f"rfbi: {self.dir} is in use by another sweep (pid {pid}); waiting for it", file=sys.stderr,
                      flush=True)
                fcntl.flock(fd, fcntl.LOCK_EX)
            os.ftruncate(fd, 0)
            os.pwrite(fd, f"{os.getpid()}\n".encode(), 0)
            _HELD.add(fd)
            yield
        finally:
            _HELD.discard(fd)
            os.close(fd)

    # ------------------------------------------------------------------ the owner

    def owner(self) -> dict[str, Any] | None:
        """The table's id and owning study (``.rfbi-table.json``), or None."""
        try:
            return json.loads((self.dir / OWNER_FILE).read_text())
        except (OSError, ValueError):
            return None

    def set_owner(self, table_id: str, meta: dict[str, Any]) -> None:
        write_json(self.dir / OWNER_FILE, {"table_id": table_id, "study_name": meta.get("study_name"),
                                           "study_file": meta.get("study_file"),
                                           "fingerprint": meta.get("fingerprint")}, mode=PUBLIC)

    def table_id(self, tables: list[tuple[Path, pa.Table]]) -> str | None:
        """The table's id: the owner file's, else the one most parts carry (None: none)."""
        owner = self.owner()
        if owner and owner.get("table_id"):
            return str(owner["table_id"])
        ids = Counter(i for _, t in tables if (i := part_metadata(t).get("table_id")))
        return ids.most_common(1)[0][0] if ids else None

    # ------------------------------------------------------------------ reading

    def files(self) -> list[Path]:
        """The files of the table as it stands committed: the parts, with a replacement
        being installed (or left by a killed process) in place of the parts it replaces."""
        parts = self.parts()
        pending = sorted(p for p in self.dir.iterdir() if PENDING.match(p.name)) if self.dir.is_dir() else []
        if not pending:
            return parts
        gone: set[str] = set()
        for p in pending:
            gone.update(json.loads((pq.read_schema(p).metadata or {})[REPLACES_KEY]))
        return sorted([q for q in parts if q.name not in gone] + pending, key=lambda q: q.name.lstrip(".").split("-")[1])

    def tables(self) -> list[tuple[Path, pa.Table]]:
        """Every part, verified whole and of this table (:class:`DamagedPart`, :class:`InputError`)."""
        for attempt in range(5):  # a writer renamed or removed a file between listing and reading: again
            try:
                tables = [(p, read_part(p)) for p in self.files()]
                break
            except FileNotFoundError:
                if attempt == 4:
                    raise
        tid = self.table_id(tables)
        for p, t in tables:
            meta = part_metadata(t)
            theirs = meta.get("table_id")
            if tid is not None and theirs is not None and theirs != tid:
                raise InputError(
                    f"a part of another table (study {meta.get('study_name')!r}, table {theirs}, this directory's "
                    f"is {tid}), copied in from elsewhere: move it out of {self.dir} (or rerun rfbi sweep with "
                    "--force to recompute a clean table, or give another --out)", str(p))
        return tables

    def read(self) -> pd.DataFrame:
        """The table: every part, the last row of each (case, configuration) kept."""
        import pandas as pd

        tables = self.tables()
        if not tables:
            raise InputError("no results table here (no part-*.parquet files)", str(self.dir))
        frame = pd.concat([t.to_pandas() for _, t in tables], ignore_index=True)
        frame = frame.drop_duplicates(KEY, keep="last")
        return frame.sort_values(["case_index", "configuration_index"], kind="stable").reset_index(drop=True)

    def read_table(self, schema: pa.Schema) -> pa.Table:
        """:meth:`read` as an Arrow table of ``schema``, without a frame (a sweep's
        compaction): the same rows in the same order, and NaN stored as null, as a frame
        converted back (``pa.Table.from_pandas``) has it."""
        tables = self.tables()
        if not tables:
            raise InputError("no results table here (no part-*.parquet files)", str(self.dir))
        table = pa.concat_tables([t for _, t in tables], promote_options="default")
        keys = zip(*(table.column(k).to_pylist() for k in KEY))
        last = sorted({k: i for i, k in enumerate(keys)}.values())  # each key's last row, in table order
        case, conf = table.column("case_index").to_pylist(), table.column("configuration_index").to_pylist()
        order = sorted(last, key=lambda i: (case[i] is None, case[i] or 0, conf[i] is None, conf[i] or 0))
        table = table.take(order)
        columns = []
        for f in schema:
            col = table.column(f.name).cast(f.type)
            if pa.types.is_floating(f.type):
                import pyarrow.compute as pc

                col = pc.if_else(pc.is_nan(col), pa.scalar(None, f.type), col)
            columns.append(col)
        return pa.Table.from_arrays(columns, schema=schema)

    def metadata(self) -> dict[str, Any]:
        parts = self.files()
        if not parts:
            raise InputError("no results table here (no part-*.parquet files)", str(self.dir))
        try:
            meta = pq.read_schema(parts[-1]).metadata or {}
            return json.loads(meta.get(META_KEY, b"{}"))
        except (OSError, pa.ArrowException, ValueError):
            read_part(parts[-1])  # names the damage
            raise

    def schema(self) -> pa.Schema:
        """The newest part's schema, without metadata."""
        return pq.read_schema(self.files()[-1]).remove_metadata()


def part_metadata(table: pa.Table) -> dict[str, Any]:
    """The rfbi metadata of a part's table."""
    return json.loads((table.schema.metadata or {}).get(META_KEY, b"{}"))
