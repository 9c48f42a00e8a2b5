"""Shared helpers for the tests."""

from __future__ import annotations

import signal
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]

# A test run started as a background job of a non-interactive shell (`make test &`) has
# SIGINT ignored, and so would every process it starts: the Ctrl-C tests would then see a
# sweep that never stops. A terminal's process gets it by default; so do the tests' processes.
if signal.getsignal(signal.SIGINT) is signal.SIG_IGN:
    signal.signal(signal.SIGINT, signal.default_int_handler)


def pytest_sessionstart(session):
    """Fill numba's cache once, before any test (and, under pytest-xdist, in the controller
    before the workers start). On a fresh clone the cache is empty, and the first compile
    takes a minute or more; without this each worker, and each command a test starts
    meanwhile, compiled the same kernels side by side."""
    if hasattr(session.config, "workerinput"):  # an xdist worker: the controller did it
        return
    # the two modules' kernels compile side by side (cold: about 30 and 60 s on 2 cores)
    jobs = [subprocess.Popen([sys.executable, "-c", f"from rfbi_cli.solve import {m}; {m}.warm_up()"], cwd=ROOT)
            for m in ("kernels", "event_kernels")]
    if any(job.wait() for job in jobs):
        raise pytest.UsageError("the compiled kernels failed to compile (see above)")
    from rfbi_cli.case.simulate import run_case
    from rfbi_cli.config import load_config

    run_case(load_config(sets=["excitation.duration=0.5"]))  # what a run compiles beyond those


def run_cli(*args: str, cwd: Path | None = None, timeout: float = 300) -> subprocess.CompletedProcess:
    """Run ``rfbi ARGS`` in a fresh interpreter (exit codes and stderr as a user sees them)."""
    return subprocess.run(
        [sys.executable, "-m", "rfbi_cli", *args],
        capture_output=True, text=True, cwd=cwd or ROOT, timeout=timeout,
    )


@pytest.fixture
def cli():
    return run_cli


def assert_input_error(proc: subprocess.CompletedProcess, *needles: str) -> str:
    """Exit code 2, one line on stderr naming every needle, no traceback."""
    assert proc.returncode == 2, (proc.returncode, proc.stdout, proc.stderr)
    err = proc.stderr.strip()
    assert "Traceback" not in err, err
    assert len(err.splitlines()) == 1, err
    for n in needles:
        assert n in err, (n, err)
    return err


def write_study(directory: Path, text: str, name: str = "study.yaml") -> Path:
    """Write a study file for a test."""
    f = directory / name
    f.write_text(text)
    return f


def table(directory: Path):
    """A results table without its wall times (the one column that may differ)."""
    from rfbi_cli.study.store import ResultStore

    return ResultStore(directory).read().drop(columns=["wall_time_s"])
