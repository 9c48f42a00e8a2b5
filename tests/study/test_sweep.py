"""Study files, expansion, the dispatcher, the results store and `rfbi sweep`."""

from __future__ import annotations

import json
import os
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from rfbi_cli.config import load_config
from rfbi_cli.errors import InputError
from rfbi_cli.case.simulate import run_case
from rfbi_cli.study.expand import expand_sweep
from rfbi_cli.study.spec import load_study
from rfbi_cli.study.store import ResultStore
from rfbi_cli.study.sweep import sweep_study

from ..conftest import ROOT, assert_input_error, table, write_study

SMALL = """\
name: small
set:
  excitation.duration: 2.0
configurations: [fixed, rotor-structure-rfbi, rotor-rfbi-structure]
sweep:
  grid:
    - building.period: [0.2, 1.0]
    - zip:
        isolators.machine.mu: [0.05, 0.2]
        isolators.building.mu: [0.05, 0.2]
"""

#: The runs at T_s = 1.0 s take 2 s longer (RFBI_TEST_FAULTS): a part is on disk after the
#: first of them and at least four remain, so a kill always lands mid-study, however fast
#: the machine.
SLOW_T1 = {**os.environ, "RFBI_TEST_FAULTS": '{"building.period=1.0": "sleep:2"}'}


# --------------------------------------------------------------------------- expansion


def test_grid_zip_nested_cases_and_ranges():
    g = expand_sweep({"grid": {"a": [1, 2, 3], "b": ["x", "y"]}})
    assert len(g) == 6 and g[0] == {"a": 1, "b": "x"} and g[1] == {"a": 1, "b": "y"}
    z = expand_sweep({"zip": {"a": [1, 2], "b": [3, 4]}})
    assert z == [{"a": 1, "b": 3}, {"a": 2, "b": 4}]
    nested = expand_sweep({"grid": [{"t": {"start": 0.1, "stop": 0.3, "step": 0.1}},
                                    {"zip": {"m": [0.1, 0.2], "n": [0.1, 0.2]}}]})
    assert [c["t"] for c in nested] == [0.1, 0.1, 0.2, 0.2, 0.3, 0.3]
    assert all(c["m"] == c["n"] for c in nested)
    assert expand_sweep({"cases": [{"a": 1}, {"a": 5, "b": 2}]}) == [{"a": 1}, {"a": 5, "b": 2}]
    assert expand_sweep({"x": {"start": 0.0, "stop": 1.0, "num": 5}})[-1] == {"x": 1.0}
    logs = [c["x"] for c in expand_sweep({"x": {"start": 1, "stop": 100, "num": 3, "log": True}})]
    assert logs == [1.0, 10.0, 100.0]
    # T_s 0.1..2.0 by 0.05: 39 values, 2.0 included, no float noise
    ts = [c["t"] for c in expand_sweep({"t": {"start": 0.1, "stop": 2.0, "step": 0.05}})]
    assert len(ts) == 39 and ts[-1] == 2.0 and ts[3] == 0.25
    assert len(expand_sweep({"grid": [{"zip": {"a": [1, 2]}}, {"grid": {"b": [1, 2], "c": [1, 2, 3]}}]})) == 12


def test_shipped_friction_study_counts():
    st = load_study(ROOT / "studies" / "friction.yaml")
    assert len(st.cases) == 39 * 5
    from rfbi_cli.study.sweep import plan

    p = plan(st, Path("/tmp/unused"))
    assert p.n_rows == 39 * 5 * 4
    assert len(p.tasks) == 39 + 39 * 5 * 3  # fixed once per T_s


def test_ids_are_stable_across_processes(tmp_path):
    f = write_study(tmp_path, SMALL)
    from rfbi_cli.study.sweep import plan

    here = sorted(plan(load_study(f), tmp_path).tasks)
    code = ("import sys; from pathlib import Path; from rfbi_cli.study.spec import load_study;"
            "from rfbi_cli.study.sweep import plan;"
            f"print(','.join(sorted(plan(load_study(Path({str(f)!r})), Path('.')).tasks)))")
    other = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=ROOT,
                           env={**os.environ, "PYTHONHASHSEED": "123"}).stdout.strip().split(",")
    assert here == other and len(here) == 10


# --------------------------------------------------------------------------- sweeps


@pytest.fixture(scope="module")
def small_runs(tmp_path_factory):
    base = tmp_path_factory.mktemp("small")
    f = write_study(base, SMALL)
    st = load_study(f)
    out = {}
    for label, kw in (("jobs1", dict(jobs=1)), ("jobs2", dict(jobs=2)), ("dask", dict(jobs=2, executor="dask"))):
        sweep_study(st, base / label, progress=False, **kw)
        out[label] = table(base / label)
    return st, out


def test_same_table_for_any_jobs_and_executor(small_runs):
    _, t = small_runs
    assert len(t["jobs1"]) == 12
    pd.testing.assert_frame_equal(t["jobs1"], t["jobs2"])
    pd.testing.assert_frame_equal(t["jobs1"], t["dask"])


def test_each_row_equals_rfbi_run_of_that_case(small_runs):
    st, t = small_runs
    frame = t["jobs1"]
    for _, row in frame.iterrows():
        case = st.cases[row["case_index"]]
        cfg = st.case_config(case)
        ref = run_case(cfg, [row["configuration"]])[0].row
        for col in ("peak_disk_acc_m_s2", "peak_slip_machine_m", "peak_slip_building_m", "transitions_machine", "steps"):
            assert row[col] == ref[col], (col, row["configuration"], case)
    fixed = frame[frame.configuration == "fixed"]
    # fixed does not depend on friction: one run, its rows equal
    assert fixed.groupby("building.period")["peak_disk_acc_m_s2"].nunique().max() == 1


def test_resume_after_kill_equals_an_uninterrupted_run(tmp_path):
    text = SMALL.replace("duration: 2.0", "duration: 12.0")
    f = write_study(tmp_path, text)
    ref_dir = tmp_path / "ref"
    sweep_study(load_study(f), ref_dir, jobs=2, progress=False)
    out = tmp_path / "res"
    proc = subprocess.Popen([sys.executable, "-m", "rfbi_cli", "sweep", str(f), "--out", str(out), "--jobs", "1", "--quiet"],
                            cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE, start_new_session=True,
                            env=SLOW_T1)
    # kill the whole process group (dispatcher and worker) once a first part is on disk
    deadline = time.time() + 120
    while time.time() < deadline and not list(out.glob("part-*.parquet")):
        time.sleep(0.02)
    os.killpg(proc.pid, signal.SIGKILL)
    proc.wait()
    partial = ResultStore(out).read()
    assert 0 < len(partial) < 12
    proc2 = subprocess.run([sys.executable, "-m", "rfbi_cli", "sweep", str(f), "--out", str(out), "--jobs", "2", "--quiet"],
                           cwd=ROOT, capture_output=True, text=True)
    assert proc2.returncode == 0, proc2.stderr
    assert "reused" in proc2.stdout and " 0 reused" not in proc2.stdout
    final = table(out)
    assert not final.duplicated(["case_id", "configuration"]).any()
    pd.testing.assert_frame_equal(final, table(ref_dir))
    assert not list(out.glob(".tmp-*"))
    assert len(list(out.glob("part-*.parquet"))) == 1  # compacted


def test_ctrl_c_stops_cleanly_with_a_readable_table(tmp_path):
    f = write_study(tmp_path, SMALL.replace("duration: 2.0", "duration: 12.0"))
    out = tmp_path / "res"
    proc = subprocess.Popen([sys.executable, "-m", "rfbi_cli", "sweep", str(f), "--out", str(out), "--jobs", "1"],
                            cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, start_new_session=True,
                            env=SLOW_T1)
    deadline = time.time() + 120
    while time.time() < deadline and not list(out.glob("part-*.parquet")):
        time.sleep(0.02)
    os.killpg(proc.pid, signal.SIGINT)  # what Ctrl-C sends to the terminal's process group
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 130, err
    assert "interrupted" in err and "Traceback" not in err
    frame = ResultStore(out).read()
    assert 0 < len(frame) < 12 and (frame["status"] == "ok").all()


def test_failures_are_recorded_and_the_study_goes_on(tmp_path, monkeypatch):
    text = """\
name: faults
set:
  excitation.duration: 8.0
configurations: [rotor-structure-rfbi]
sweep:
  machine.speed_rpm: [880, 1111, 2222, 2700, 1000]
"""
    f = write_study(tmp_path, text)
    monkeypatch.setenv("RFBI_TEST_FAULTS", json.dumps({"machine.speed_rpm=1111.0": "raise",
                                                       "machine.speed_rpm=2222.0": "kill"}))
    st = load_study(f)
    summary = sweep_study(st, tmp_path / "out", jobs=2, progress=False, flush_every=1)
    frame = ResultStore(tmp_path / "out").read().set_index("machine.speed_rpm")
    assert len(frame) == 5 and summary.failed == 2, frame[["status", "message"]].to_string()
    assert frame.loc[1111.0, "status"] == "failed" and "fault injected" in frame.loc[1111.0, "message"]
    assert frame.loc[2222.0, "status"] == "failed" and "died twice" in frame.loc[2222.0, "message"]
    assert frame.loc[2700.0, "status"] == "diverged" and not frame.loc[2700.0, "bounded"]
    for rpm in (880.0, 1000.0):
        assert frame.loc[rpm, "status"] == "ok" and frame.loc[rpm, "peak_disk_acc_m_s2"] > 0
    # resume reruns only the failed ones
    monkeypatch.delenv("RFBI_TEST_FAULTS")
    again = sweep_study(st, tmp_path / "out", jobs=2, progress=False)
    assert again.ran == 2 and again.reused == 3 and again.failed == 0
    assert (ResultStore(tmp_path / "out").read()["status"] != "failed").all()


def test_worker_killed_once_is_retried(tmp_path, monkeypatch):
    """A worker that dies once (the retry succeeds): the row is right."""
    marker = tmp_path / "killed-once"
    text = SMALL.replace("configurations: [fixed, rotor-structure-rfbi, rotor-rfbi-structure]",
                         "configurations: [fixed]")
    f = write_study(tmp_path, text)
    st = load_study(f)
    import rfbi_cli.study.worker as worker

    real = worker.run_unit

    def flaky(task):
        if not marker.exists():
            marker.write_text("x")
            os._exit(9)
        return real(task)

    monkeypatch.setattr(worker, "run_unit", flaky)
    import rfbi_cli.study.dispatch as dispatch

    monkeypatch.setattr(dispatch, "run_unit", flaky)
    sweep_study(st, tmp_path / "o", jobs=1, progress=False)
    frame = ResultStore(tmp_path / "o").read()
    assert (frame["status"] == "ok").all() and len(frame) == 4


# --------------------------------------------------------------------------- dask, real processes


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def test_dask_cluster_of_separate_processes_survives_a_killed_worker(tmp_path, small_runs):
    _, t = small_runs
    bindir = Path(sys.executable).parent
    dask = str(bindir / "dask") if (bindir / "dask").exists() else "dask"
    port = _free_port()
    env = {**os.environ, "PYTHONPATH": str(ROOT) + os.pathsep + os.environ.get("PYTHONPATH", "")}
    logs = open(tmp_path / "dask.log", "w")
    sched = subprocess.Popen([dask, "scheduler", "--host", "127.0.0.1", "--port", str(port), "--no-dashboard"],
                             env=env, stdout=logs, stderr=logs)
    addr = f"tcp://127.0.0.1:{port}"
    workers = [subprocess.Popen([dask, "worker", addr, "--nthreads", "1", "--nworkers", "1", "--no-dashboard",
                                 "--no-nanny"], env=env, stdout=logs, stderr=logs) for _ in range(2)]
    try:
        from distributed import Client

        with Client(addr, timeout=60) as c:
            c.wait_for_workers(2, timeout=60)
        f = write_study(tmp_path, SMALL.replace("duration: 2.0", "duration: 2.0\n  solver.substeps: 30"))
        st = load_study(f)
        import threading

        def kill_one():
            time.sleep(1.0)
            workers[0].kill()

        threading.Thread(target=kill_one, daemon=True).start()
        sweep_study(st, tmp_path / "d", executor="dask", scheduler=addr, progress=False)
    finally:
        for p in workers + [sched]:
            p.kill()
            p.wait()
        logs.close()
    got = table(tmp_path / "d")
    assert workers[0].returncode is not None
    assert (got["status"] == "ok").all()
    cols = ["case_id", "configuration", "peak_disk_acc_m_s2", "peak_slip_machine_m", "transitions_machine"]
    ref = t["jobs1"]
    merged = got[cols].merge(ref[cols], on=["case_id", "configuration"], suffixes=("", "_ref"))
    assert len(merged) == 12
    # substeps differ from the reference run, so compare to the solver's own precision
    assert np.allclose(merged["peak_disk_acc_m_s2"], merged["peak_disk_acc_m_s2_ref"], rtol=5e-3)
    assert (merged["transitions_machine"] == merged["transitions_machine_ref"]).all()


# --------------------------------------------------------------------------- CLI and bad input


def test_cli_validate_dry_run_sweep_show(cli, tmp_path):
    f = write_study(tmp_path, SMALL)
    v = cli("validate", str(f))
    assert v.returncode == 0 and "4 cases x 3 configurations = 12 rows, 10 distinct runs" in v.stdout
    d = cli("sweep", str(f), "--dry-run")
    assert d.returncode == 0 and d.stdout.count("building.period=") == 4
    out = tmp_path / "r"
    s = cli("sweep", str(f), "--out", str(out), "--jobs", "2")
    assert s.returncode == 0, s.stderr
    assert "\r" not in s.stderr  # no progress bar when not on a terminal
    sh = cli("show", str(out), "--rows", "building.period", "--columns", "configuration")
    assert sh.returncode == 0 and "4 cases, 12 rows: 12 ok" in sh.stdout and "rotor-rfbi-structure" in sh.stdout
    assert_input_error(cli("show", str(out), "--value", "peak_disk_accc"), "did you mean 'peak_disk_acc_g'")
    assert_input_error(cli("show", str(tmp_path)), "no results table")
    meta = ResultStore(out).metadata()
    assert meta["study_text"] == SMALL and meta["package_version"]
    assert any(k.startswith("horizontal:") for k in meta["records"])


@pytest.mark.parametrize("text,key,line,needle", [
    ("name: x\nsweeps:\n  a: [1]\n", "sweeps", 2, "unknown key; did you mean 'sweep'"),
    ("sweep:\n  building.perod: [0.1, 0.2]\n", "building.perod", 2, "did you mean 'building.period'"),
    ("sweep:\n  grid:\n    building.period: {start: 1.0, stop: 0.5, step: 0.1}\n", "sweep.grid.building.period", 3, "empty range"),
    ("sweep:\n  grid:\n    building.period: []\n", "sweep.grid.building.period", 3, "empty list"),
    ("sweep:\n  isolators.machine.mu: [0.1, -0.2]\n", "isolators.machine.mu", 2, "expected a number in [0, 1e+06], got -0.2"),
    ("sweep:\n  building.period: [0.2, abc]\n", "building.period", 2, "valid number"),
    ("sweep:\n  zip:\n    a.b: [1, 2]\n    c.d: [1]\n", "sweep.zip", 2, "equal length"),
    ("configurations: [fixed, rotor-on-roof]\n", "configurations.1", 1, "expected"),
    ("outputs: [peak_disk_accel]\n", "outputs.0", 1, "did you mean 'peak_disk_acc_g'"),
    ("set:\n  building.period: 0\n", "building.period", 2, "expected a number in [0.0001, 100] s, got 0"),
])
def test_bad_study_names_file_key_and_line(tmp_path, cli, text, key, line, needle):
    f = write_study(tmp_path, text)
    with pytest.raises(InputError) as exc:
        load_study(f)
    msg = str(exc.value)
    assert msg.startswith(f"{f}:{line}: {key}"), msg
    assert needle in msg, msg
    assert_input_error(cli("validate", str(f)), str(f), needle)


def test_a_plan_parses_each_record_once(tmp_path, monkeypatch):
    """Checking the records and the window's length (the runs' cost) share one parse per
    record: a plan over a scale sweep of two records parses two files, each once, and a
    file edited since is parsed again."""
    import shutil

    from rfbi_cli.case import excitation
    from rfbi_cli.motions import find_record
    from rfbi_cli.study.sweep import plan

    for name in ("elcentro-ns", "elcentro-up"):
        shutil.copy(find_record(name), tmp_path / f"{name}.AT2")
    study_file = write_study(tmp_path, """\
name: parse-once
configurations: [fixed]
set:
  excitation.horizontal: {record: elcentro-ns.AT2}
  excitation.vertical: {record: elcentro-up.AT2}
  excitation.duration: 1.0
sweep:
  grid:
    - excitation.horizontal.scale: [0.5, 1.0, 2.0]
""")
    parsed = []
    real = excitation.load_record

    def counting(path, **kwargs):
        parsed.append(Path(path).name)
        return real(path, **kwargs)

    monkeypatch.setattr(excitation, "load_record", counting)
    study = load_study(study_file)
    p = plan(study, tmp_path / "out")
    assert sorted(parsed) == ["elcentro-ns.AT2", "elcentro-up.AT2"], parsed
    assert {t.window_s for t in p.tasks.values()} == {1.0} and len(p.tasks) == 3
    os.utime(tmp_path / "elcentro-up.AT2", ns=(1, 1))
    plan(load_study(study_file), tmp_path / "out2")
    assert sorted(parsed) == ["elcentro-ns.AT2", "elcentro-up.AT2", "elcentro-up.AT2"], parsed
