"""Study files written for a section, and one timed sweep into a fresh directory."""

from __future__ import annotations

import gc
import shutil
import subprocess
import sys
import textwrap
import time
from pathlib import Path
from typing import Any

from .context import ROOT, log, sub_env


def write_study(path: Path, name: str, grid_yaml: str, configurations: str, set_yaml: str = "") -> Path:
    """Write a study file (its ``sweep.grid`` and optional ``set`` given as YAML text) and return its path."""
    path.write_text(textwrap.dedent(f"""\
        name: {name}
        description: written by bench/run.py
        configurations: {configurations}
        """) + set_yaml + "sweep:\n  grid:\n" + grid_yaml)
    return path


def sweep_once(study, directory: Path, jobs: int) -> tuple[float, Any]:
    """``sweep_study`` into an emptied ``directory``, timed: (wall time, summary); the directory is removed after."""
    from rfbi_cli.study.sweep import sweep_study

    if directory.exists():
        shutil.rmtree(directory)
    gc.collect()
    t0 = time.perf_counter()
    summ = sweep_study(study, directory, jobs=jobs, progress=False)
    wall = time.perf_counter() - t0
    shutil.rmtree(directory, ignore_errors=True)
    return wall, summ


def command_walls(study: Path, tmp: Path, repeats: int, section: str) -> dict[int, list[float]]:
    """``python -m rfbi_cli sweep STUDY --jobs J --quiet`` in fresh interpreters and fresh
    directories under ``tmp``, J = 1 then 2 in each repeat (so that a drift of the machine's speed hits
    both alike): the wall of the whole command as a user sees it (imports, the kernels'
    load, planning, the workers, Parquet)."""
    walls: dict[int, list[float]] = {1: [], 2: []}
    for k in range(repeats):
        for jobs in (1, 2):
            log(f"{section}: the command, repeat {k + 1}/{repeats}, --jobs {jobs}")
            out = tmp / f"cmd-{jobs}"
            shutil.rmtree(out, ignore_errors=True)
            t0 = time.perf_counter()
            p = subprocess.run([sys.executable, "-m", "rfbi_cli", "sweep", str(study), "--jobs", str(jobs), "--quiet",
                                "--out", str(out)], cwd=ROOT, env=sub_env(), capture_output=True, text=True)
            walls[jobs].append(time.perf_counter() - t0)
            if p.returncode != 0:
                raise RuntimeError(f"rfbi sweep exited {p.returncode}: {p.stderr.strip()[-500:]}")
            shutil.rmtree(out, ignore_errors=True)
    return walls
