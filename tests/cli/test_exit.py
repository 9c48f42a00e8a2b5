"""The console entry's exit: the command's code, atexit handlers run, streams flushed."""

from __future__ import annotations

import subprocess
import sys

from ..conftest import ROOT

SCRIPT = """
import atexit, sys
marker = sys.argv[1]
atexit.register(lambda: open(marker, "w").write("ran"))
sys.argv = ["rfbi", *sys.argv[2:]]
from rfbi_cli.cli.app import console_main
print("before", flush=False)
console_main()
print("never reached")
"""


def _run(tmp_path, *args: str) -> tuple[subprocess.CompletedProcess, str]:
    marker = tmp_path / "atexit.txt"
    proc = subprocess.run([sys.executable, "-c", SCRIPT, str(marker), *args], cwd=ROOT,
                          capture_output=True, text=True, timeout=120)
    return proc, marker.read_text() if marker.exists() else ""


def test_a_finished_command_exits_with_its_code_after_the_atexit_handlers(tmp_path):
    proc, ran = _run(tmp_path, "--version")
    assert proc.returncode == 0 and ran == "ran"
    assert proc.stdout.splitlines() == ["before", proc.stdout.splitlines()[1]]  # flushed, and nothing after
    assert "never reached" not in proc.stdout


def test_bad_input_keeps_exit_code_2_and_its_one_line(tmp_path):
    proc, ran = _run(tmp_path, "run", "--set", "no.such.key=1")
    assert proc.returncode == 2 and ran == "ran"
    assert proc.stderr.strip().splitlines() == ["rfbi: error: --set: no: unknown key"]
