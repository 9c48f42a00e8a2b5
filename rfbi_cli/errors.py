"""The one error form for bad input.

Every problem with a user's input (a config file, a ``--set`` value, a record file, a
command-line option) is raised as :class:`InputError` and printed by the CLI as one line::

    FILE:LINE: KEY: what was expected

followed by exit code 2. Missing parts are left out (no line for a ``--set`` value, no
key for a malformed record line), so the form stays the same everywhere.

A value given to a library function as a parameter (an output path, a configuration, a
``where`` filter) is named by that parameter (``param="out"``); only the CLI knows that
the user typed it as ``--out``: it shows the error through :func:`for_options`, which
renames the parameter by :data:`OPTION_NAMES`.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, replace


@dataclass
class InputError(Exception):
    """Bad user input, reported as ``source:line: key: message``.

    Parameters
    ----------
    message
        What was expected (and, where it helps, what was found).
    source
        The file the value came from, or a pseudo-source such as ``--set``.
    key
        The dotted name of the offending value (``machine.shaft.length``).
    line
        1-based line number in ``source``, when known.
    param
        The library parameter the value was given as (``out``, ``where``), when it did
        not come from a config key; the CLI shows its option name instead (:func:`for_options`).

    Examples
    --------
    >>> str(InputError("expected a number > 0, got -1", "case.yaml", "building.period", 4))
    'case.yaml:4: building.period: expected a number > 0, got -1'
    >>> str(InputError("no row has status=okk", key="status", param="where"))
    'where: status: no row has status=okk'
    """

    message: str
    source: str | None = None
    key: str | None = None
    line: int | None = None
    param: str | None = None

    def __str__(self) -> str:
        where = ""
        if self.source:
            where = self.source + (f":{self.line}" if self.line else "") + ": "
        param = f"{self.param}: " if self.param else ""
        key = f"{self.key}: " if self.key else ""
        return f"{where}{param}{key}{self.message}"


#: Library parameter -> the command-line option that sets it. The library never reads
#: this table; the CLI's error printer does (:func:`for_options`).
OPTION_NAMES: dict[str, str] = {
    "campbell": "--campbell",
    "columns": "--columns",
    "configuration": "--configuration",
    "damping": "--damping",
    "executor": "--executor",
    "facet": "--facet",
    "history": "--history",
    "hue": "--hue",
    "jobs": "--jobs",
    "junit": "--junit",
    "linearisation": "--linearisation",
    "location": "--location",
    "max": "--max",
    "modes": "--modes",
    "method": "--method",
    "min": "--min",
    "out": "--out",
    "out_dir": "OUT_DIR",
    "rows": "--rows",
    "rpm": "--rpm",
    "scheduler": "--scheduler",
    "shard": "--shard",
    "spectra": "--spectra",
    "stat": "--stat",
    "suite": "--suite",
    "shard_dirs": "SHARD_DIRS",
    "summary_json": "--summary-json",
    "value": "--value",
    "where": "--where",
    "x": "--x",
    "y": "--y",
}


def for_options(err: InputError, names: Mapping[str, str] = OPTION_NAMES) -> InputError:
    """``err`` as the command line shows it: its parameter under its option's name.

    Examples
    --------
    >>> str(for_options(InputError("expected a .png or .svg file name, got 'f.pdf'", param="out")))
    "--out: expected a .png or .svg file name, got 'f.pdf'"
    """
    if err.param is None or err.param not in names:
        return err
    return replace(err, param=names[err.param])


class Interrupted(KeyboardInterrupt):
    """A stop asked by a signal: SIGINT (Ctrl-C), SIGTERM or SIGHUP.

    A :class:`KeyboardInterrupt`, so that every code path that stops cleanly on Ctrl-C
    stops the same way on the others; :attr:`exit_code` is the shell's ``128 + signal``
    (130, 143, 129).
    """

    def __init__(self, signum: int = 2):
        super().__init__(signum)
        self.signum = signum

    @property
    def exit_code(self) -> int:
        return 128 + self.signum


def interrupt_code(exc: BaseException | None) -> int:
    """The exit code of an interruption: ``128 + signal`` (130 for a plain Ctrl-C)."""
    return exc.exit_code if isinstance(exc, Interrupted) else 130
