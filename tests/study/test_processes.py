"""Every way a sweep's process can end: SIGINT, SIGTERM, SIGHUP, a SIGKILL of the main
process (no worker survives it), a Dask scheduler lost mid-study, a Dask LocalCluster's worker
or its sweep killed (what a plain reader sees, the resumed table, no process left). Real
processes, real signals."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import psutil
import pytest

from rfbi_cli.study.store import ResultStore

from ..conftest import ROOT, write_study
from .test_sweep import SLOW_T1, SMALL


@pytest.fixture
def started():
    """Start ``rfbi sweep`` on SMALL (12 s records, the T_s = 1 s runs 2 s slower); return
    once a first part is on disk. Whatever the test leaves alive is killed afterwards (by pid)."""
    procs: list[psutil.Process] = []

    def start(tmp_path, *extra: str, jobs: int = 1):
        f = write_study(tmp_path, SMALL.replace("duration: 2.0", "duration: 12.0"))
        out = tmp_path / "res"
        # stderr to a file: a surviving worker holding a pipe would block the test
        err = open(tmp_path / "stderr", "w+")  # noqa: SIM115
        proc = subprocess.Popen([sys.executable, "-m", "rfbi_cli", "sweep", str(f), "--out", str(out),
                                 "--jobs", str(jobs), *extra], cwd=ROOT, stdout=subprocess.DEVNULL, stderr=err,
                                text=True, start_new_session=True, env=SLOW_T1)
        procs.append(psutil.Process(proc.pid))
        deadline = time.time() + 120
        while time.time() < deadline and not list(out.glob("part-*.parquet")):
            assert proc.poll() is None, (tmp_path / "stderr").read_text()
            time.sleep(0.02)
        procs.extend(procs[0].children(recursive=True))
        return proc, out, tmp_path / "stderr"

    yield start
    for p in procs:
        try:
            p.kill()
        except psutil.NoSuchProcess:
            pass


def _stderr(proc: subprocess.Popen, path) -> str:
    proc.wait(timeout=60)
    return path.read_text()


@pytest.mark.parametrize(("signame", "code"), [("SIGTERM", 143), ("SIGHUP", 129), ("SIGINT", 130)])
def test_a_stop_signal_flushes_rows_and_writes_an_interrupted_summary(tmp_path, started, signame, code):
    summary = tmp_path / "s.json"
    proc, out, errf = started(tmp_path, "--summary-json", str(summary), "--quiet")
    os.kill(proc.pid, getattr(signal, signame))  # to the main process alone (what `kill` and a closed terminal do)
    err = _stderr(proc, errf)
    assert proc.returncode == code, err
    assert "Traceback" not in err and len(err.strip().splitlines()) == 1 and "interrupted" in err, err
    frame = ResultStore(out).read()
    assert 0 < len(frame) < 12 and (frame["status"] == "ok").all()
    doc = json.loads(summary.read_text())
    assert doc["verdict"] == "interrupted" and doc["exit_code"] == code
    assert doc["counts"]["rows_in_table"] == len(frame)


def test_ctrl_c_to_the_process_group_prints_no_worker_traceback(tmp_path, started):
    proc, out, errf = started(tmp_path, "--quiet", jobs=2)
    os.killpg(proc.pid, signal.SIGINT)  # the terminal sends it to every process of the group
    err = _stderr(proc, errf)
    assert proc.returncode == 130, err
    assert "Traceback" not in err and "KeyboardInterrupt" not in err, err
    assert err.strip().splitlines() == ["rfbi: interrupted; the table holds every case finished so far (rerun to resume)"]


def test_no_worker_outlives_a_killed_main_process(tmp_path, started):
    proc, out, _ = started(tmp_path, "--quiet", jobs=2)
    children = psutil.Process(proc.pid).children(recursive=True)
    assert len(children) >= 2  # the two workers (and possibly a resource tracker)
    os.kill(proc.pid, signal.SIGKILL)  # the main process alone: its workers are mid-run
    proc.wait(timeout=30)
    _, alive = psutil.wait_procs(children, timeout=10)
    assert not alive, [p.pid for p in alive]


def test_losing_the_dask_scheduler_keeps_the_finished_rows(tmp_path):
    from .test_sweep import _free_port

    bindir = Path(sys.executable).parent
    dask = str(bindir / "dask") if (bindir / "dask").exists() else "dask"
    port = _free_port()
    env = {**SLOW_T1, "PYTHONPATH": str(ROOT) + os.pathsep + os.environ.get("PYTHONPATH", "")}
    logs = open(tmp_path / "dask.log", "w")  # noqa: SIM115
    addr = f"tcp://127.0.0.1:{port}"
    sched = subprocess.Popen([dask, "scheduler", "--host", "127.0.0.1", "--port", str(port), "--no-dashboard"],
                             env=env, stdout=logs, stderr=logs)
    worker = subprocess.Popen([dask, "worker", addr, "--nthreads", "1", "--nworkers", "1", "--no-dashboard",
                               "--no-nanny"], env=env, stdout=logs, stderr=logs)
    f = write_study(tmp_path, SMALL.replace("duration: 2.0", "duration: 12.0"))
    out, summary = tmp_path / "res", tmp_path / "s.json"
    try:
        proc = subprocess.Popen([sys.executable, "-m", "rfbi_cli", "sweep", str(f), "--out", str(out), "--quiet",
                                 "--executor", "dask", "--scheduler", addr, "--summary-json", str(summary)],
                                cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env)
        deadline = time.time() + 120
        while time.time() < deadline and not list(out.glob("part-*.parquet")) and proc.poll() is None:
            time.sleep(0.02)
        sched.kill()
        _, err = proc.communicate(timeout=120)
    finally:
        for p in (worker, sched):
            p.kill()
            p.wait()
        logs.close()
    assert proc.returncode == 1, err
    assert "Traceback" not in err and "ClosedClientError" not in err, err
    lines = err.strip().splitlines()
    assert len(lines) == 1 and "lost the Dask scheduler" in lines[0] and "not run" in lines[0], err
    frame = ResultStore(out).read()
    assert 0 < len(frame) < 12 and (frame["status"] == "ok").all()
    doc = json.loads(summary.read_text())
    assert doc["exit_code"] == 1 and doc["lost"] and doc["counts"]["not_run"] > 0
    assert doc["counts"]["ran"] + doc["counts"]["not_run"] + doc["counts"]["reused"] == doc["counts"]["runs"]


# --------------------------------------------------------------------------- a Dask LocalCluster, killed

#: SMALL on 3 s records: 12 rows, 10 runs (the T_s = 1 s runs 2 s slower under SLOW_T1).
DASK_SMALL = SMALL.replace("duration: 2.0", "duration: 3.0")


@pytest.fixture(scope="module")
def dask_reference(tmp_path_factory):
    """The uninterrupted table of DASK_SMALL (local process pool, in this process)."""
    from rfbi_cli.study.spec import load_study
    from rfbi_cli.study.sweep import sweep_study

    tmp = tmp_path_factory.mktemp("dask-ref")
    sweep_study(load_study(write_study(tmp, DASK_SMALL)), tmp / "ref", jobs=2, progress=False)
    return _exact(ResultStore(tmp / "ref").read())


def _exact(frame):
    """A table as compared bit for bit: without its wall times, in study order."""
    return frame.drop(columns=["wall_time_s"]).sort_values(["case_index", "configuration_index"]).reset_index(drop=True)


def _marked(mark: str) -> list[psutil.Process]:
    """Every live process whose environment carries ``RFBI_TEST_MARK=mark`` (a sweep and
    whatever it started, re-parented or not)."""
    out = []
    for p in psutil.process_iter():
        try:
            if p.environ().get("RFBI_TEST_MARK") == mark and p.status() != psutil.STATUS_ZOMBIE:
                out.append(p)
        except (psutil.NoSuchProcess, psutil.AccessDenied, psutil.ZombieProcess):
            pass
    return out


def _plain_read(out: Path):
    """What ``pandas.read_parquet(DIR)`` sees (again when a part went between listing and reading)."""
    import pandas as pd

    for _ in range(20):
        try:
            return pd.read_parquet(out)
        except FileNotFoundError:
            time.sleep(0.01)
    raise AssertionError("the plain reader never read the table")


def _trustworthy(frame, reference) -> None:
    """No key twice; every row finished and equal, bit for bit, to the uninterrupted run's."""
    import pandas as pd

    assert not frame.duplicated(["case_id", "configuration"]).any()
    assert (frame["status"] == "ok").all()
    got = _exact(frame)
    want = reference.set_index(["case_id", "configuration"]).loc[list(zip(got["case_id"], got["configuration"]))]
    pd.testing.assert_frame_equal(got, want.reset_index()[got.columns], check_exact=True, check_dtype=False)


@pytest.fixture
def dask_sweep(tmp_path):
    """Start ``rfbi sweep --executor dask --jobs 2`` (a LocalCluster) on DASK_SMALL, its
    processes marked; return once a first part is on disk. Whatever is left is killed."""
    import uuid

    mark = uuid.uuid4().hex
    f = write_study(tmp_path, DASK_SMALL)
    out = tmp_path / "res"

    def start():
        err = open(tmp_path / "stderr", "w+")  # noqa: SIM115
        proc = subprocess.Popen([sys.executable, "-m", "rfbi_cli", "sweep", str(f), "--out", str(out), "--jobs", "2",
                                 "--executor", "dask", "--quiet"], cwd=ROOT, stdout=subprocess.DEVNULL, stderr=err,
                                text=True, start_new_session=True, env={**SLOW_T1, "RFBI_TEST_MARK": mark})
        deadline = time.time() + 120
        while time.time() < deadline and not list(out.glob("part-*.parquet")):
            assert proc.poll() is None, (tmp_path / "stderr").read_text()
            time.sleep(0.02)
        return proc, out, mark, tmp_path / "stderr"

    yield start
    for p in _marked(mark):
        p.kill()


def _dask_workers(proc: subprocess.Popen) -> list[psutil.Process]:
    """The LocalCluster's worker processes (spawned interpreters) of a sweep."""
    return [c for c in psutil.Process(proc.pid).children(recursive=True)
            if any("spawn_main" in a for a in c.cmdline())]


@pytest.mark.slow
def test_dask_local_cluster_survives_a_worker_killed_mid_study(dask_sweep, dask_reference):
    proc, out, mark, errf = dask_sweep()
    workers = _dask_workers(proc)
    assert len(workers) == 2, workers
    workers[0].kill()  # SIGKILL, mid-run: its nanny starts another, the scheduler runs its task again
    assert not psutil.wait_procs([workers[0]], timeout=10)[1]
    while proc.poll() is None:  # meanwhile a plain reader sees only finished rows, never a key twice
        _trustworthy(_plain_read(out), dask_reference)
        time.sleep(0.05)
    err = errf.read_text()
    assert proc.returncode == 0, err
    assert "Traceback" not in err, err
    final = _plain_read(out)
    assert len(final) == 12
    _trustworthy(final, dask_reference)
    import pandas as pd

    pd.testing.assert_frame_equal(_exact(ResultStore(out).read()), dask_reference, check_exact=True)
    _, alive = psutil.wait_procs(_marked(mark), timeout=10)
    assert not alive, [(p.pid, p.cmdline()[:3]) for p in alive]  # no worker outlives the sweep


@pytest.mark.slow
def test_dask_local_cluster_after_the_sweep_is_killed(dask_sweep, dask_reference):
    proc, out, mark, _ = dask_sweep()
    assert len(_dask_workers(proc)) == 2
    os.kill(proc.pid, signal.SIGKILL)  # the sweep process alone: its cluster's workers are mid-run
    proc.wait(timeout=30)
    _, alive = psutil.wait_procs(_marked(mark), timeout=10)
    assert not alive, [(p.pid, p.cmdline()[:3]) for p in alive]  # none survives it by 10 s
    partial = _plain_read(out)
    assert 0 < len(partial) < 12
    _trustworthy(partial, dask_reference)
    proc2, _, mark2, errf = dask_sweep()  # resumed (with the same cluster kind)
    proc2.wait(timeout=120)
    assert proc2.returncode == 0, errf.read_text()
    import pandas as pd

    final = _plain_read(out)
    assert len(final) == 12 and not final.duplicated(["case_id", "configuration"]).any()
    pd.testing.assert_frame_equal(_exact(final), dask_reference, check_exact=True)
    pd.testing.assert_frame_equal(_exact(ResultStore(out).read()), dask_reference, check_exact=True)
    _, alive = psutil.wait_procs(_marked(mark2), timeout=10)
    assert not alive, [(p.pid, p.cmdline()[:3]) for p in alive]
