"""Bad input: one line naming what is wrong, exit 2, before any work, nothing overwritten
(each of these gave a traceback before)."""

from __future__ import annotations

import os
import shutil
from pathlib import Path

import pytest

from ..conftest import ROOT, assert_input_error, write_study

SHORT = ["--set", "excitation.duration=1", "--configuration", "fixed"]


@pytest.mark.parametrize("item,needles", [
    ("machine.speed_rpm=.inf", ["machine.speed_rpm", "in [0, 100000] rpm", "got inf"]),
    ("machine.speed_rpm=1e308", ["machine.speed_rpm", "in [0, 100000] rpm", "got 1e308"]),
    ("machine.material.E=1e999", ["machine.material.E", "in [1e+06, 1e+13] Pa"]),
    ("building.period=1e-300", ["building.period", "in [0.0001, 100] s", "got 1e-300"]),
    ("building.damping=1", ["building.damping", "in [0, 1)"]),
    ("machine.bearings.1.node=0", ["machine.bearings.1.node", "one bearing per node", "bearings.0 is on node 0"]),
    ("machine.bearings.1.node=-15", ["machine.bearings.1.node", "-15 is node 0 of the 15-node shaft"]),
])
def test_set_values_out_of_range_or_twice_on_a_node(cli, item, needles):
    assert_input_error(cli("run", "--set", item, *SHORT), "--set", *needles)


def test_two_disks_on_one_node(cli):
    assert_input_error(cli("run", "--set", "machine.disks=[{node: mid}, {node: 7}]", *SHORT),
                       "machine.disks.1.node", "one disk per node")


def test_a_config_file_that_is_not_utf8(cli, tmp_path):
    f = tmp_path / "bad.yaml"
    f.write_bytes(b"building:\n  period: 0.5 \xff\xfe\n")
    assert_input_error(cli("run", str(f), *SHORT), f"{f}:2:", "expected UTF-8 text", "0xff")


def test_eigen_speeds_out_of_range(cli):
    assert_input_error(cli("eigen", "--rpm", "1e308"), "--rpm", "speeds > 0 and at most 100000 rpm")
    assert_input_error(cli("eigen", "--rpm", "1:1e9:1e-9"), "--rpm", "at most 100000 speeds")


def test_output_paths_are_checked_before_any_work_and_name_their_option(cli, tmp_path):
    d = tmp_path / "d"
    d.mkdir()
    assert_input_error(cli("run", *SHORT, "--out", str(d)), "--out", "got the directory")
    out = tmp_path / "peaks.json"
    out.write_text("keep me")
    # --history h.txt: named as --history, and --out (valid) is not overwritten first
    assert_input_error(cli("run", *SHORT, "--out", str(out), "--history", str(tmp_path / "h.txt")),
                       "--history", ".parquet or .csv")
    assert out.read_text() == "keep me"
    assert_input_error(cli("eigen", "--rpm", "880", "--campbell", str(tmp_path / "c.txt")), "--campbell")
    assert_input_error(cli("eigen", "--rpm", "880", "--summary-json", str(d)), "--summary-json", "directory")


def test_sweep_out_file_scheduler_jobs_and_summary_paths(cli, tmp_path):
    st = write_study(tmp_path, "set:\n  excitation.duration: 1.0\nconfigurations: [fixed]\n"
                               "sweep:\n  building.period: [0.2]\n")
    f = tmp_path / "f"
    f.write_text("x")
    assert_input_error(cli("sweep", str(st), "--out", str(f)), "--out", "got the file")
    assert_input_error(cli("sweep", str(st), "--out", str(tmp_path / "r"), "--executor", "dask",
                           "--scheduler", "notaurl"), "--scheduler", "tcp://HOST:PORT")
    assert_input_error(cli("sweep", str(st), "--out", str(tmp_path / "r"), "--summary-json", str(tmp_path)),
                       "--summary-json", "directory")
    assert not (tmp_path / "r").exists()  # nothing ran
    ok = cli("sweep", str(st), "--out", str(tmp_path / "r"))
    assert ok.returncode == 0, ok.stderr
    # nothing left to run: the options are checked all the same
    assert_input_error(cli("sweep", str(st), "--out", str(tmp_path / "r"), "--jobs", "0"), "--jobs", ">= 1")


def _as_nobody() -> list[str] | None:
    """A command prefix that runs a process as the unprivileged user ``nobody`` (for root,
    whom no mode bits stop), or None when there is none that can run this interpreter."""
    import shutil
    import subprocess
    import sys

    setpriv = shutil.which("setpriv")
    if setpriv is None:
        return None
    prefix = [setpriv, "--reuid=65534", "--regid=65534", "--clear-groups"]
    probe = subprocess.run([*prefix, sys.executable, "-c", "import os, rfbi_cli; print(os.geteuid())"],
                           cwd=ROOT, capture_output=True, text=True)
    return prefix if probe.returncode == 0 and probe.stdout.strip() == "65534" else None


def _in_read_only_mount(directory) -> list[str] | None:
    """A command prefix that runs a process with ``directory`` bind-mounted read-only in a
    mount namespace of its own (which even root cannot write), or None where that is not
    permitted."""
    import shutil
    import subprocess

    unshare = shutil.which("unshare")
    if unshare is None:
        return None
    prefix = [unshare, "--mount", "--propagation", "private", "sh", "-c",
              'mount --bind -o ro "$0" "$0" && exec "$@"', str(directory)]
    probe = subprocess.run([*prefix, "sh", "-c", f'! touch "{directory}/probe" 2>/dev/null'], capture_output=True)
    return prefix if probe.returncode == 0 and not (directory / "probe").exists() else None


@pytest.mark.parametrize("how", ["mode", "mount"])
def test_a_read_only_results_directory(tmp_path, how):
    """A results directory the user may not write: one line naming --out, exit 2. Mode bits
    (0555) for any user but root, who writes anyway: root runs the command as ``nobody``;
    and a read-only mount, which stops root too."""
    import subprocess
    import sys
    import tempfile

    # a tree any user may read (pytest's tmp_path is private to its user)
    base = Path(tempfile.mkdtemp(prefix="rfbi-ro-", dir="/tmp" if os.path.isdir("/tmp") else None))
    try:
        base.chmod(0o755)
        st = write_study(base, "set:\n  excitation.duration: 1.0\nsweep:\n  building.period: [0.2]\n")
        st.chmod(0o644)
        ro = base / "ro"
        ro.mkdir()
        if how == "mode":
            ro.chmod(0o555)
            prefix = [] if os.geteuid() != 0 else _as_nobody()
            if prefix is None:
                pytest.skip("running as root and no unprivileged user can run this interpreter (setpriv)")
        else:
            prefix = _in_read_only_mount(ro)
            if prefix is None:
                pytest.skip("no read-only bind mount permitted here (unshare --mount)")
        for target in (ro, ro / "x"):
            proc = subprocess.run([*prefix, sys.executable, "-m", "rfbi_cli", "sweep", str(st), "--out", str(target)],
                                  cwd=ROOT, capture_output=True, text=True, timeout=300,
                                  env={**os.environ, "HOME": str(base)})
            assert_input_error(proc, "--out", "not writable", str(ro),
                               "(permission denied)" if how == "mode" else "(on a read-only file system)")
        assert list(ro.iterdir()) == []  # nothing written
    finally:
        (base / "ro").chmod(0o755)
        shutil.rmtree(base, ignore_errors=True)


def test_merge_refuses_files_for_directories(cli, tmp_path):
    f = tmp_path / "f"
    f.write_text("x")
    d = tmp_path / "d"
    d.mkdir()
    assert_input_error(cli("merge", str(tmp_path / "m"), str(f)), "SHARD_DIRS", "got the file")
    assert_input_error(cli("merge", str(f), str(d)), "OUT_DIR", "got the file")


def test_check_output_paths(cli, tmp_path):
    assert_input_error(cli("check", str(tmp_path), "--max", "peak_disk_acc_g=1", "--junit", str(tmp_path)),
                       "--junit", "directory")


def test_a_read_only_results_directory_in_process(tmp_path, monkeypatch):
    """As :func:`test_a_read_only_results_directory`, for any user (root included): the
    permission the system would refuse, refused."""
    from rfbi_cli import paths
    from rfbi_cli.errors import InputError

    ro = tmp_path / "ro"
    ro.mkdir()
    monkeypatch.setattr(paths.os, "access", lambda p, mode: os.path.abspath(p) != str(ro))
    for target in (ro, ro / "x"):
        with pytest.raises(InputError, match="not writable") as exc:
            paths.check_output_dir(target, "out")
        assert exc.value.param == "out"


def test_the_rpm_bound_of_eigen_is_that_of_the_schema():
    import annotated_types as at

    from rfbi_cli.cli.app import MAX_RPM
    from rfbi_cli.config.schema import Machine

    (le,) = [m.le for m in Machine.model_fields["speed_rpm"].metadata if isinstance(m, at.Le)]
    assert MAX_RPM == le
