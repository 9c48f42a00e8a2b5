"""The results store: one study per table, no duplicate key for a plain reader at any
instant, damage detected and never propagated, one sweep per directory at a time,
incomplete tables, file modes and temporary files."""

from __future__ import annotations

import json
import os
import shutil
import signal
import stat
import subprocess
import sys
import time
from pathlib import Path

import pandas as pd
import pytest

from rfbi_cli.study.merge import merge_shards
from rfbi_cli.study.spec import load_study
from rfbi_cli.study.store import FAULTS_ENV as STORE_FAULTS_ENV
from rfbi_cli.study.store import ResultStore
from rfbi_cli.study.sweep import sweep_study

from ..conftest import ROOT, assert_input_error, table, write_study
from .test_ci_batch import run
from .test_sweep import SMALL

#: The small study of test_sweep, its periods a placeholder.
STUDY = SMALL.replace("building.period: [0.2, 1.0]", "building.period: [{periods}]")

KEY = ["case_id", "configuration"]


def study(directory: Path, periods: str = "0.2, 1.0", name: str = "study.yaml", text: str = STUDY) -> Path:
    return write_study(directory, text.format(periods=periods), name)


def sweep(f: Path, out: Path, **kw):
    return sweep_study(load_study(f), out, jobs=kw.pop("jobs", 2), progress=False, **kw)


def plain(directory: Path) -> pd.DataFrame:
    """The table as the README's reader sees it."""
    return pd.read_parquet(directory)


def same_table(got: Path, want: Path) -> None:
    pd.testing.assert_frame_equal(table(got), table(want))


def popen(*args: str, env: dict | None = None) -> subprocess.Popen:
    return subprocess.Popen([sys.executable, "-m", "rfbi_cli", *args], cwd=ROOT, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, start_new_session=True,
                            env={**os.environ, **(env or {})})


def cli(*args: str, env: dict | None = None) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "rfbi_cli", *args], cwd=ROOT, capture_output=True, text=True,
                          env={**os.environ, **(env or {})}, timeout=300)


def wait_for(cond, timeout: float = 120) -> None:
    deadline = time.time() + timeout
    while time.time() < deadline and not cond():
        time.sleep(0.02)
    assert cond(), "timed out"


@pytest.fixture(scope="module")
def ref(tmp_path_factory):
    """Fresh runs of the study, of a shrunk one and of one with a value prepended."""
    base = tmp_path_factory.mktemp("ref")
    out = {}
    for label, periods in (("whole", "0.2, 1.0"), ("shrunk", "1.0"), ("prepended", "0.1, 0.2, 1.0")):
        d = base / label
        d.mkdir()
        f = study(d, periods)
        sweep(f, d / "res")
        out[label] = d / "res"
    return out


# --------------------------------------------------------------------------- one study per table


def test_a_shrunk_study_drops_its_stale_rows(ref, tmp_path):
    out = tmp_path / "res"
    shutil.copytree(ref["whole"], out)
    s = sweep(study(tmp_path, "1.0"), out)
    assert s.ran == 0 and (s.rows_reused, s.rows_added, s.rows_dropped) == (6, 0, 6)
    same_table(out, ref["shrunk"])
    assert len(plain(out)) == 6


def test_a_prepended_value_renumbers_case_index_and_runs_only_what_is_new(ref, tmp_path):
    out = tmp_path / "res"
    shutil.copytree(ref["whole"], out)
    s = sweep(study(tmp_path, "0.1, 0.2, 1.0"), out)
    assert s.ran == 5 and (s.rows_reused, s.rows_added, s.rows_dropped) == (12, 6, 0)
    got = table(out)
    assert got.groupby("case_index")["case_id"].nunique().max() == 1
    same_table(out, ref["prepended"])


def test_an_extended_study_reports_reused_added_dropped_in_one_line(ref, tmp_path):
    out = tmp_path / "res"
    shutil.copytree(ref["whole"], out)
    f = study(tmp_path, "0.1, 1.0")  # 0.2 gone, 0.1 new
    res = cli("sweep", str(f), "--out", str(out), "-q", "-j", "2")
    assert res.returncode == 0, res.stderr
    lines = [ln for ln in res.stdout.splitlines() if "reused" in ln and "dropped" in ln]
    assert lines == [f"rfbi: {out}: the study changed: 6 rows reused, 6 added, 6 dropped"], res.stdout
    assert len(table(out)) == 12 and sorted(table(out)["building.period"].unique()) == [0.1, 1.0]


def test_a_rerun_of_the_same_study_resumes_without_a_line(ref, tmp_path):
    out = tmp_path / "res"
    shutil.copytree(ref["whole"], out)
    res = cli("sweep", str(study(tmp_path)), "--out", str(out), "-q")
    assert res.returncode == 0 and "0 ran, 10 reused" in res.stdout and "changed" not in res.stdout, res.stdout


def test_another_study_is_refused_with_force_offered(ref, tmp_path):
    out = tmp_path / "res"
    shutil.copytree(ref["whole"], out)
    before = table(out)
    other = study(tmp_path, "0.2, 1.0", "other.yaml", STUDY.replace("name: small", "name: other"))
    err = assert_input_error(cli("sweep", str(other), "--out", str(out)), str(out), "'small'", "'other'", "--force",
                             "--out")
    assert "Traceback" not in err
    pd.testing.assert_frame_equal(table(out), before)
    # the same name, sharing none of the table's runs (another record duration: every run differs)
    alien = study(tmp_path, "0.2, 1.0", "alien.yaml", STUDY.replace("duration: 2.0", "duration: 2.5"))
    assert_input_error(cli("sweep", str(alien), "--out", str(out)), str(out), "none of its 10 runs", "--force")
    pd.testing.assert_frame_equal(table(out), before)
    # --force: a clean table of the new study
    s = sweep(other, out, force=True)
    assert s.ran == 10
    assert len(plain(out)) == 12 and ResultStore(out).metadata()["study_name"] == "other"


def test_a_part_copied_in_from_elsewhere_is_refused(ref, tmp_path):
    mine, theirs = tmp_path / "mine", tmp_path / "theirs"
    shutil.copytree(ref["whole"], mine)
    shutil.copytree(ref["shrunk"], theirs)
    # another directory's table (a copied part carries its table's id), under a later number
    foreign = mine / "part-000999.parquet"
    shutil.copy(ResultStore(theirs).parts()[0], foreign)
    assert_input_error(cli("sweep", str(study(tmp_path)), "--out", str(mine)), str(foreign), "another table")
    assert_input_error(cli("check", str(mine), "--max", "peak_disk_acc_g=100"), str(foreign), "another table")
    assert foreign.exists()


# --------------------------------------------------------------------------- a plain reader, any instant


def _no_duplicates(directory: Path) -> None:
    frame = plain(directory)
    assert not frame.duplicated(KEY).any(), f"{frame.duplicated(KEY).sum()} duplicate keys"


def test_a_killed_force_rerun_never_shows_a_duplicate(ref, tmp_path):
    out = tmp_path / "res"
    shutil.copytree(ref["whole"], out)
    f = study(tmp_path)
    first = set(p.name for p in ResultStore(out).parts())
    proc = popen("sweep", str(f), "--out", str(out), "--force", "-j", "1", "-q",
                 env={"RFBI_TEST_FAULTS": '{"building.period=1.0": "sleep:2"}'})
    def new_part():
        try:
            _no_duplicates(out)  # at every poll, not only at the end
            return bool({p.name for p in ResultStore(out).parts()} - first) and len(plain(out)) > 0
        except FileNotFoundError:  # a part removed between listing and reading: look again
            return False

    try:
        wait_for(new_part)
    finally:
        os.killpg(proc.pid, signal.SIGKILL)
        proc.wait()
    _no_duplicates(out)
    sweep(f, out)
    same_table(out, ref["whole"])


#: Five runs of 0.6 s more, one process: the sweep flushes parts at least twice (every
#: second), so that the final compaction has parts to replace.
SEVERAL_PARTS = {"RFBI_TEST_FAULTS": '{"building.period=1.0": "sleep:0.6"}'}


@pytest.mark.parametrize("point", ["replace:written", "replace:unlinked-1", "replace:unlinked-all"])
def test_a_kill_inside_the_compaction_never_shows_a_duplicate(ref, tmp_path, point):
    """The process kills itself (SIGKILL) at a point of the final compaction."""
    out = tmp_path / "res"
    f = study(tmp_path)
    res = cli("sweep", str(f), "--out", str(out), "-q", "-j", "1", env={STORE_FAULTS_ENV: f"finish:{point}", **SEVERAL_PARTS})
    assert res.returncode == -signal.SIGKILL, (res.returncode, res.stderr)
    _no_duplicates(out)
    assert len(plain(out)) <= 12
    assert len(ResultStore(out).read()) == 12  # rfbi's readers see the replacement committed
    res = cli("sweep", str(f), "--out", str(out), "-q")
    assert res.returncode == 0 and "0 ran" in res.stdout, res.stdout + res.stderr
    _no_duplicates(out)
    same_table(out, ref["whole"])
    assert [p.name for p in out.iterdir() if p.name.startswith(".") and p.name != ".lock"] == [".rfbi-table.json"]


def test_a_kill_inside_the_start_of_a_force_rerun_never_shows_a_duplicate(ref, tmp_path):
    out = tmp_path / "res"
    shutil.copytree(ref["whole"], out)
    f = study(tmp_path)
    res = cli("sweep", str(f), "--out", str(out), "-q", "--force", env={STORE_FAULTS_ENV: "reconcile:replace:written"})
    assert res.returncode == -signal.SIGKILL
    _no_duplicates(out)
    sweep(f, out)
    same_table(out, ref["whole"])


def test_ctrl_c_inside_the_compaction_leaves_the_whole_table(ref, tmp_path):
    out = tmp_path / "res"
    f = study(tmp_path)
    res = cli("sweep", str(f), "--out", str(out), "-q", "-j", "1",
              env={STORE_FAULTS_ENV: "finish:replace:unlinked-1:sigint", **SEVERAL_PARTS})
    assert res.returncode == 130, res.stderr
    _no_duplicates(out)
    same_table(out, ref["whole"])  # complete already: the compaction was finished, not left half done


# --------------------------------------------------------------------------- one sweep at a time


def test_a_second_sweep_on_one_out_waits_for_the_first(ref, tmp_path):
    out = tmp_path / "res"
    f = study(tmp_path)
    slow = {"RFBI_TEST_FAULTS": '{"building.period=1.0": "sleep:1"}'}
    a = popen("sweep", str(f), "--out", str(out), "-j", "1", "-q", env=slow)
    wait_for(lambda: (out / ".lock").exists() and (out / ".lock").read_text().strip() != "")
    b = popen("sweep", str(f), "--out", str(out), "-j", "1", "-q")
    out_a, err_a = a.communicate(timeout=120)
    out_b, err_b = b.communicate(timeout=120)
    assert a.returncode == 0 and b.returncode == 0, (err_a, err_b)
    assert "10 ran" in out_a and "0 ran, 10 reused" in out_b, (out_a, out_b)
    assert err_b.strip().splitlines() == [f"rfbi: {out} is in use by another sweep (pid {a.pid}); waiting for it"]
    _no_duplicates(out)
    same_table(out, ref["whole"])


def test_the_lock_dies_with_its_process_not_with_its_workers(ref, tmp_path):
    """kill -9 of the sweep alone (its forked workers may outlive it): the next sweep does not wait."""
    out = tmp_path / "res"
    f = study(tmp_path)
    a = popen("sweep", str(f), "--out", str(out), "-j", "2", "-q",
              env={"RFBI_TEST_FAULTS": '{"building.period=1.0": "sleep:3"}'})
    try:
        wait_for(lambda: (out / ".lock").exists() and (out / ".lock").read_text().strip() == str(a.pid))
        time.sleep(1.0)  # the pool's workers forked, holding a copy of every descriptor
        os.kill(a.pid, signal.SIGKILL)
        a.wait()
        res = cli("sweep", str(f), "--out", str(out), "-q", "-j", "2")
        assert res.returncode == 0 and "waiting" not in res.stderr, res.stderr
    finally:
        try:
            os.killpg(a.pid, signal.SIGKILL)  # its orphans, if any
        except ProcessLookupError:
            pass
    same_table(out, ref["whole"])


def test_shards_into_one_directory_at_once_both_land(ref, tmp_path):
    out = tmp_path / "res"
    f = study(tmp_path)
    procs = [popen("sweep", str(f), "--out", str(out), "--shard", f"{k}/2", "-j", "1", "-q") for k in (1, 2)]
    for p in procs:
        _, err = p.communicate(timeout=120)
        assert p.returncode == 0, err
    _no_duplicates(out)
    same_table(out, ref["whole"])


# --------------------------------------------------------------------------- damage


def _flip(path: Path) -> None:
    """Flip one bit near the end of the column chunk of ``peak_disk_acc_g`` (in its page's
    values, past the page header)."""
    import pyarrow.parquet as pq

    meta = pq.ParquetFile(path).metadata
    j = meta.schema.names.index("peak_disk_acc_g")
    col = meta.row_group(0).column(j)
    start = col.dictionary_page_offset or col.data_page_offset
    offset = start + col.total_compressed_size - 3
    data = bytearray(path.read_bytes())
    data[offset] ^= 0x10
    path.write_bytes(bytes(data))


DAMAGE = {
    "flipped bit": _flip,
    "truncated": lambda p: p.write_bytes(p.read_bytes()[: p.stat().st_size // 2]),
    "zero length": lambda p: p.write_bytes(b""),
    "garbage": lambda p: p.write_bytes(os.urandom(3000)),
}


@pytest.mark.parametrize("how", list(DAMAGE))
def test_a_damaged_part_is_named_by_readers_and_recomputed_by_sweep(ref, tmp_path, how):
    out = tmp_path / "res"
    shutil.copytree(ref["whole"], out)
    part = ResultStore(out).parts()[0]
    DAMAGE[how](part)
    for args in (["show", str(out)], ["check", str(out), "--max", "peak_disk_acc_g=100"],
                 ["merge", str(tmp_path / "m"), str(out)]):
        assert_input_error(run(*args), str(part), "damaged")
    res = run("sweep", str(study(tmp_path)), "--out", str(out), "-q")
    assert res.returncode == 0, res.stderr
    aside = out / "_damaged" / part.name
    assert aside.exists() and str(aside) in res.stderr and len(res.stderr.strip().splitlines()) == 1
    assert "10 ran" in res.stdout
    same_table(out, ref["whole"])
    assert len(plain(out)) == 12  # the plain reader skips the part set aside


def test_parts_carry_page_checksums(ref):
    import pyarrow.parquet as pq

    part = ResultStore(ref["whole"]).parts()[0]
    # pyarrow verifies a page checksum only when the page carries one
    copy = part.with_name("copy.parquet")
    shutil.copy(part, copy)
    try:
        _flip(copy)
        with pytest.raises(OSError, match="CRC|checksum"):
            pq.ParquetFile(copy, page_checksum_verification=True).read()
    finally:
        copy.unlink()


@pytest.mark.parametrize("named", [True, False], ids=["digest-in-name", "older-part"])
def test_no_flipped_bit_anywhere_in_a_part_goes_unseen(ref, tmp_path, named):
    """A bit flipped at 600 places spread over a part: every read of a part names the damage
    (the digest of its bytes is in its name). A part written before the digest was named
    (``part-NNNNNN.parquet``) is checked by its page and footer checksums: every read names
    the damage or gives the very values and names written (a flip in statistics no reader
    uses is harmless)."""
    import numpy as np

    from rfbi_cli.study.store import DamagedPart, read_part

    part = ResultStore(ref["whole"]).parts()[0]
    assert PART_NAME.match(part.name), part.name
    good = part.read_bytes()
    want = read_part(part).to_pandas()
    copy = tmp_path / (part.name if named else "part-000001.parquet")
    detected = 0
    for i, offset in enumerate(np.linspace(0, len(good) - 1, 600).astype(int)):
        data = bytearray(good)
        data[offset] ^= 1 << (i % 8)
        copy.write_bytes(bytes(data))
        try:
            got = read_part(copy).to_pandas()
        except DamagedPart:
            detected += 1
            continue
        assert not named, f"a flip at byte {offset} went unseen"
        assert got.equals(want) and list(got.columns) == list(want.columns), f"a flip at byte {offset} went unseen"
    assert detected == 600 if named else detected > 300  # (most of a part is checksummed pages and the footer)


#: A part's name: its sequence number and the digest of its bytes.
PART_NAME = __import__("re").compile(r"^part-\d{6}-[0-9a-f]{16}\.parquet$")


def _page_header_flips(path: Path, width: int = 32, every: int = 5) -> list[tuple[int, int]]:
    """(byte, bit) flips in the first ``width`` bytes of the first page of every
    ``every``-th column chunk: its page header (type, sizes, CRC, statistics...)."""
    import pyarrow.parquet as pq

    meta = pq.ParquetFile(path).metadata
    out = []
    for j in range(0, meta.num_columns, every):
        col = meta.row_group(0).column(j)
        start = col.dictionary_page_offset if col.dictionary_page_offset is not None else col.data_page_offset
        out += [(start + k, (j + k) % 8) for k in range(width)]
    return out


def test_a_flipped_byte_in_a_page_header_is_detected_and_named(ref, tmp_path):
    """Page checksums cover the pages, not their headers: a flip there (in the statistics of
    a page, say) passes pyarrow's own checks. The digest of every byte of the part sees it."""
    import pyarrow as pa
    import pyarrow.parquet as pq

    from rfbi_cli.study.store import DamagedPart, read_part

    part = ResultStore(ref["whole"]).parts()[0]
    good = part.read_bytes()
    copy = tmp_path / part.name
    passes_pyarrow = []
    flips = _page_header_flips(part)
    for offset, bit in flips:
        data = bytearray(good)
        data[offset] ^= 1 << bit
        try:
            pq.ParquetFile(pa.BufferReader(bytes(data)), page_checksum_verification=True).read()
            passes_pyarrow.append((offset, bit))
        except (OSError, pa.ArrowException):
            pass
        copy.write_bytes(bytes(data))
        with pytest.raises(DamagedPart, match="do not match the SHA-256 in its name"):
            read_part(copy)
    assert passes_pyarrow, "no page-header flip passed pyarrow's checks: the test shows nothing"
    # one that pyarrow alone would let through, in a results directory: named, set aside, recomputed
    out = tmp_path / "res"
    shutil.copytree(ref["whole"], out)
    target = ResultStore(out).parts()[0]
    offset, bit = passes_pyarrow[len(passes_pyarrow) // 2]
    data = bytearray(target.read_bytes())
    data[offset] ^= 1 << bit
    target.write_bytes(bytes(data))
    for args in (["check", str(out), "--max", "peak_disk_acc_g=100"], ["show", str(out)]):
        assert_input_error(run(*args), str(target), "damaged", "SHA-256")
    res = run("sweep", str(study(tmp_path)), "--out", str(out), "-q")
    assert res.returncode == 0, res.stderr
    assert str(out / "_damaged" / target.name) in res.stderr and len(res.stderr.strip().splitlines()) == 1
    same_table(out, ref["whole"])


# --------------------------------------------------------------------------- incomplete tables


def test_check_fails_an_incomplete_table_with_the_missing_rows_per_configuration(ref, tmp_path):
    f = study(tmp_path)
    for k in (1, 2, 3):
        sweep(f, tmp_path / f"s{k}", shard=(k, 3))
    report = merge_shards(tmp_path / "m", [tmp_path / "s1", tmp_path / "s3"])
    assert report.missing_shards == [2]
    expected = {c: 4 - int((table(tmp_path / "m")["configuration"] == c).sum())
                for c in ("fixed", "rotor-structure-rfbi", "rotor-rfbi-structure")}
    assert sum(expected.values()) == 12 - len(table(tmp_path / "m")) > 0
    res = run("check", str(tmp_path / "m"), "--max", "peak_disk_acc_g=100", "--summary-json", str(tmp_path / "c.json"))
    assert res.returncode == 1, res.stdout + res.stderr
    summary = json.loads((tmp_path / "c.json").read_text())
    assert summary["missing_rows"] == {c: n for c, n in expected.items() if n} and summary["verdict"] == "fail"
    counts = ", ".join(f"{n} {c}" for c, n in expected.items() if n)
    assert f"incomplete: {sum(expected.values())} of 12 rows missing ({counts})" in res.stdout + res.stderr
    ok = run("check", str(tmp_path / "m"), "--max", "peak_disk_acc_g=100", "--allow-incomplete")
    assert ok.returncode == 0, ok.stdout + ok.stderr
    assert run("check", str(ref["whole"]), "--max", "peak_disk_acc_g=100").returncode == 0


def test_check_fails_an_interrupted_sweep(tmp_path):
    out = tmp_path / "res"
    f = study(tmp_path)
    proc = popen("sweep", str(f), "--out", str(out), "-j", "1", "-q",
                 env={"RFBI_TEST_FAULTS": '{"building.period=1.0": "sleep:2"}'})
    wait_for(lambda: len(ResultStore(out).parts()) > 0 and len(plain(out)) > 0)
    os.killpg(proc.pid, signal.SIGINT)
    proc.communicate(timeout=60)
    n = len(plain(out))
    assert 0 < n < 12
    res = run("check", str(out), "--max", "peak_disk_acc_g=100")
    assert res.returncode == 1 and f"{12 - n} of 12 rows missing" in res.stdout + res.stderr


# --------------------------------------------------------------------------- files


def test_every_output_file_respects_the_umask(ref, tmp_path):
    old = os.umask(0o022)
    try:
        out = tmp_path / "res"
        f = study(tmp_path)
        assert run("sweep", str(f), "--out", str(out), "-q", "--summary-json", str(tmp_path / "s.json")).returncode == 0
        assert run("merge", str(tmp_path / "m"), str(out)).returncode == 0
        run("check", str(out), "--max", "peak_disk_acc_g=100", "--junit", str(tmp_path / "j.xml"),
            "--summary-json", str(tmp_path / "c.json"))
        cfg = ROOT / "configs" / "paper.yaml"
        assert run("eigen", "--config", str(cfg), "--out", str(tmp_path / "e.parquet")).returncode == 0
        files = [*ResultStore(out).parts(), *ResultStore(tmp_path / "m").parts(), tmp_path / "s.json",
                 tmp_path / "j.xml", tmp_path / "c.json", tmp_path / "e.parquet"]
        modes = {p.name: oct(stat.S_IMODE(p.stat().st_mode)) for p in files}
        assert set(modes.values()) == {"0o644"}, modes
    finally:
        os.umask(old)


def test_temporary_files_of_a_killed_process_are_cleaned_at_the_next_run(ref, tmp_path):
    out = tmp_path / "res"
    shutil.copytree(ref["whole"], out)
    (out / "histories").mkdir()
    left = [out / ".tmp-1a2b3c4d.parquet", out / ".part-000002.parquet.deadbeef.tmp",
            out / "histories" / ".u.parquet.0badf00d.tmp"]
    for p in left:
        p.write_bytes(b"half")
    assert run("sweep", str(study(tmp_path)), "--out", str(out), "-q").returncode == 0
    assert not any(p.exists() for p in left)


def test_the_compaction_keeps_what_a_frame_read_back_would(tmp_path):
    """finish() compacts with Arrow alone (read_table): the rows, their order and every value
    those of the table read as a frame and converted back (the earlier pandas compaction):
    each key's last row, sorted by case and configuration, NaN stored as null, ints with nulls."""
    import math

    import pyarrow as pa

    schema = pa.schema([("case_index", pa.int64()), ("case_id", pa.string()), ("configuration", pa.string()),
                        ("configuration_index", pa.int64()), ("peak", pa.float64()), ("steps", pa.int64()),
                        ("bounded", pa.bool_()), ("message", pa.string())])
    store = ResultStore(tmp_path / "t")

    def row(case, conf, peak, steps, bounded, message):
        return {"case_index": case, "case_id": f"c{case}", "configuration": conf, "configuration_index": int(conf == "b"),
                "peak": peak, "steps": steps, "bounded": bounded, "message": message}

    store.write([row(2, "a", 1.5, 10, True, ""), row(0, "b", math.nan, None, None, None), row(1, "a", -0.0, 3, False, "x")],
                schema, {"table_id": "t1"})
    store.write([row(0, "a", 2.5, 7, True, "y"), row(2, "a", math.nan, 11, False, "again"), row(0, "b", 0.25, 1, True, "")],
                schema, {"table_id": "t1"})
    got = store.read_table(schema)
    frame = store.read()
    want = pa.Table.from_pandas(frame[schema.names], schema=schema, preserve_index=False)
    assert got.replace_schema_metadata(None).equals(want.replace_schema_metadata(None))
    assert got.column("case_id").to_pylist() == ["c0", "c0", "c1", "c2"]
    assert got.column("peak").to_pylist() == [2.5, 0.25, -0.0, None]  # the later row of c2/a: NaN, stored as null
    assert got.column("peak").null_count == 1 and got.column("steps").to_pylist() == [7, 1, 3, 11]
