"""The CLI package: no import cycle, every command registered in help order whatever is
imported first, and a light ``import rfbi_cli.cli.app`` (the library loads per command)."""

from __future__ import annotations

import ast
import json
import subprocess
import sys

import pytest

from ..conftest import ROOT

CLI = ROOT / "rfbi_cli" / "cli"
GROUPS = ["case", "study", "info", "spectra", "ci", "report"]
#: ``rfbi --help`` lists the commands in this order (the workflow's: cli.app.COMMAND_ORDER).
HELP_ORDER = ["run", "eigen", "threshold", "sweep", "validate", "show", "stats", "plot", "plot-eigen", "plot-modes",
              "plot-history", "plot-spectra",
              "check", "merge", "report", "spectra", "records", "keys", "version"]
#: Not loaded by ``import rfbi_cli.cli.app``: each command imports what it needs when it runs.
HEAVY = ["pandas", "pyarrow", "matplotlib", "scipy", "pydantic", "yaml", "rfbi_cli.config", "rfbi_cli.case",
         "rfbi_cli.study", "rfbi_cli.solve", "rfbi_cli.model", "rfbi_cli.motions", "rfbi_cli.plots",
         "rfbi_cli.report"]


def _fresh(code: str) -> str:
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=ROOT, timeout=120)
    assert proc.returncode == 0, proc.stderr
    return proc.stdout


@pytest.mark.parametrize("module", ["rfbi_cli.cli", "rfbi_cli.cli.app"] + [f"rfbi_cli.cli.{g}" for g in GROUPS])
def test_each_cli_module_imports_first_and_yields_the_commands_in_help_order(module):
    out = _fresh(f"import json, typer, {module}; from rfbi_cli.cli.app import app; "
                 "print(json.dumps(typer.main.get_command(app).list_commands(None)))")
    assert json.loads(out) == HELP_ORDER


def test_importing_the_app_loads_no_library_and_no_heavy_dependency():
    out = _fresh("import json, sys, rfbi_cli.cli.app; "
                 f"print(json.dumps([m for m in {HEAVY!r} if m in sys.modules]))")
    assert json.loads(out) == []


def _cli_imports(path, top_level_only: bool) -> set[str]:
    """The rfbi_cli.cli modules ``path`` imports (relative ``from . import x`` / ``from .x import``)."""
    tree = ast.parse(path.read_text())
    nodes = tree.body if top_level_only else list(ast.walk(tree))
    found = set()
    for node in nodes:
        if isinstance(node, ast.ImportFrom) and node.level == 1:
            if node.module:
                found.add(node.module.split(".")[0])
            else:
                found.update(a.name for a in node.names)
        elif isinstance(node, ast.ImportFrom) and node.module and node.module.startswith("rfbi_cli.cli."):
            found.add(node.module.split(".")[2])
    return found


def test_app_imports_no_command_module_and_groups_import_only_app():
    assert _cli_imports(CLI / "app.py", top_level_only=False) == set()
    for g in GROUPS:
        assert _cli_imports(CLI / f"{g}.py", top_level_only=False) == {"app"}, g
    # the package registers the groups in help order
    assert [a.name for n in ast.parse((CLI / "__init__.py").read_text()).body if isinstance(n, ast.ImportFrom)
            for a in n.names] == GROUPS
    assert sorted(p.stem for p in CLI.glob("*.py")) == sorted(["__init__", "app"] + GROUPS)
