"""The one error form for bad input.

Every problem with a user's input (a config file, a ``--set`` value, a record file, a
command-line option) is raised as :class:`InputError` and printed by the CLI as one line::

    FILE:LINE: KEY: what was expected

followed by exit code 2. Missing parts are left out (no line for a ``--set`` value, no
key for a malformed record line), so the form stays the same everywhere.
"""

from __future__ import annotations

from dataclasses import dataclass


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

    Examples
    --------
    >>> str(InputError("expected a number > 0, got -1", "case.yaml", "building.period", 4))
    'case.yaml:4: building.period: expected a number > 0, got -1'
    """

    message: str
    source: str | None = None
    key: str | None = None
    line: int | None = None

    def __str__(self) -> str:
        where = ""
        if self.source:
            where = self.source + (f":{self.line}" if self.line else "") + ": "
        key = f"{self.key}: " if self.key else ""
        return f"{where}{key}{self.message}"
