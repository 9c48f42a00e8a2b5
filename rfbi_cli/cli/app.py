"""The ``rfbi`` application: the typer ``app``, the options and helpers its commands
share, and the console entry point :func:`main`.

The commands live in one module per group (:mod:`.case`, :mod:`.study`, :mod:`.info`,
:mod:`.ci`, :mod:`.report`) and register themselves on ``app``; the package
(:mod:`rfbi_cli.cli`) imports them; ``rfbi --help`` lists them in :data:`COMMAND_ORDER`.
This module imports none of them. Bad input (:class:`~rfbi_cli.errors.InputError`) becomes one line
on stderr and exit code 2.
"""

from __future__ import annotations

import os
import signal
import sys
import threading
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Annotated, Any, Optional

import numpy as np
import typer

from typer.core import TyperArgument, TyperGroup

from .. import __version__
from ..errors import InputError, Interrupted, for_options, interrupt_code

#: ``rfbi --help`` lists the commands in this order, the order of a study's work: one case,
#: a study, its tables and pictures, CI, the report, then what rfbi knows about itself.
#: A command not listed here comes after these, in the order it was registered.
COMMAND_ORDER: tuple[str, ...] = (
    "run", "eigen", "threshold", "sweep", "validate", "show", "stats", "plot", "plot-eigen", "plot-modes", "plot-history",
    "plot-spectra",
    "check", "merge", "report", "spectra", "records", "keys", "version",
)


class _Argument(TyperArgument):
    """A positional argument shown by its metavar alone (``STUDY``, ``[CASE]``), never by a
    Python type (``<path>``) or in braces (``{study}``)."""

    def display_type_rich(self, ctx: Any) -> str | None:
        return None if self.metavar else super().display_type_rich(ctx)

    def _usage_display_name(self) -> str:
        if not self.metavar:
            return super()._usage_display_name()
        return self.metavar if self.required else f"[{self.metavar}]"


#: Stands for a hyphen while help text is wrapped: textwrap breaks lines after a hyphen
#: (``rotor-`` / ``rfbi-structure``), never at this character, which is as wide.
_HYPHEN = "\u2011"


class _Formatter(typer.Context.formatter_class):  # type: ignore[misc,name-defined]
    """click's help formatter, which wraps lines at spaces only: a configuration name, an
    option or a file name in a help text stays whole, so that it can be copied."""

    def write_usage(self, prog: str, args: str = "", prefix: str | None = None) -> None:
        super().write_usage(prog.replace("-", _HYPHEN), args.replace("-", _HYPHEN), prefix)

    def write_text(self, text: str) -> None:
        super().write_text(text.replace("-", _HYPHEN))

    def write_dl(self, rows: Any, *args: Any, **kwargs: Any) -> None:
        rows = [tuple(cell.replace("-", _HYPHEN) for cell in row) for row in rows]
        super().write_dl(rows, *args, **kwargs)

    def getvalue(self) -> str:
        return super().getvalue().replace(_HYPHEN, "-")


class _Context(typer.Context):
    formatter_class = _Formatter


class _Group(TyperGroup):
    """The ``rfbi`` group: commands in :data:`COMMAND_ORDER`, arguments by their metavars,
    help wrapped at spaces only (:class:`_Formatter`)."""

    context_class = _Context

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        super().__init__(*args, **kwargs)
        for command in self.commands.values():
            command.context_class = _Context
            for param in command.params:
                if type(param) is TyperArgument:
                    param.__class__ = _Argument

    def list_commands(self, ctx: Any) -> list[str]:
        names = super().list_commands(ctx)
        rank = {name: i for i, name in enumerate(COMMAND_ORDER)}
        return sorted(names, key=lambda n: (rank.get(n, len(rank)), names.index(n)))


app = typer.Typer(
    cls=_Group,
    add_completion=False,
    no_args_is_help=True,
    rich_markup_mode=None,
    pretty_exceptions_enable=False,
    help="Seismic response of rotating machines in (base-isolated) buildings.\n\n"
    "\b\nExamples:\n"
    "  rfbi run                           # the built-in case, four configurations\n"
    "  rfbi run my-machine.yaml --out peaks.json\n"
    "  rfbi eigen --rpm 500:3000          # Campbell data, threshold speed\n"
    "  rfbi sweep studies/friction.yaml   # a parametric study\n"
    "  rfbi show results/friction --stat max\n"
    "  rfbi plot results/friction --hue isolators.machine.mu\n\n"
    "Each command's options: rfbi COMMAND --help.",
)


def _print_version(value: bool) -> None:
    if value:
        typer.echo(__version__)
        raise typer.Exit()


@app.callback()
def _root(
    version: Annotated[bool, typer.Option("--version", is_eager=True, callback=_print_version,
                                          help="Print the package version and exit.")] = False,
) -> None:
    pass


ConfigOpt = Annotated[
    Optional[list[Path]],
    typer.Option("--config", "-c", metavar="FILE", help="Config YAML file(s) over the built-in defaults (repeatable)."),
]
SetOpt = Annotated[
    Optional[list[str]],
    typer.Option("--set", "-s", metavar="KEY=VALUE", help="Override one value: KEY=VALUE with a dotted key (repeatable)."),
]


#: The highest speed ``--rpm`` accepts: that of ``machine.speed_rpm`` in the schema.
MAX_RPM = 1e5
#: The most speeds one ``--rpm`` range may hold.
MAX_SPEEDS = 100_000


def parse_rpm(spec: str) -> np.ndarray:
    """``START:STOP[:STEP]`` (inclusive, step 50 by default), ``A,B,C`` or one speed [rpm].

    Examples
    --------
    >>> parse_rpm("500:700").tolist()
    [500.0, 550.0, 600.0, 650.0, 700.0]
    >>> parse_rpm("880,1200").tolist()
    [880.0, 1200.0]
    """
    src = "--rpm"
    try:
        if ":" in spec:
            parts = [float(p) for p in spec.split(":")]
            if len(parts) not in (2, 3):
                raise InputError(f"expected START:STOP or START:STOP:STEP, got {spec!r}", src)
            start, stop = parts[0], parts[1]
            step = parts[2] if len(parts) == 3 else 50.0
            if step <= 0:
                raise InputError(f"expected a step > 0, got {step:g}", src)
            if stop < start:
                raise InputError(f"expected STOP >= START, got an empty range {spec!r}", src)
            n = (stop - start) / step + 1e-9
            if not np.isfinite(n) or n >= MAX_SPEEDS:
                raise InputError(f"expected at most {MAX_SPEEDS} speeds, got {spec!r}", src)
            rpm = start + step * np.arange(int(np.floor(n)) + 1)
        else:
            rpm = np.array([float(p) for p in spec.split(",") if p.strip() != ""])
    except ValueError:
        raise InputError(f"expected numbers, got {spec!r}", src) from None
    if rpm.size == 0:
        raise InputError(f"expected at least one speed, got {spec!r}", src)
    if np.any(rpm <= 0) or not np.all(np.isfinite(rpm)) or np.any(rpm > MAX_RPM):
        raise InputError(f"expected speeds > 0 and at most {MAX_RPM:g} rpm, got {spec!r}", src)
    if np.any(np.diff(rpm) <= 0):
        raise InputError(f"expected increasing speeds, got {spec!r}", src)
    return rpm


def in_ci() -> bool:
    """True when the ``CI`` environment variable is set (to anything but 0/false/no)."""
    return os.environ.get("CI", "").strip().lower() not in ("", "0", "false", "no")


def progress_wanted(force: bool, quiet: bool, stream: Any = None) -> bool:
    """A progress bar: when asked (``--progress``), else on a terminal outside CI and not ``--quiet``."""
    if force:
        return True
    if quiet or in_ci():
        return False
    stream = sys.stderr if stream is None else stream
    return bool(getattr(stream, "isatty", lambda: False)())


# --------------------------------------------------------------------------- signals
# SIGTERM and SIGHUP stop a command the way Ctrl-C does: they raise errors.Interrupted in
# the main thread, so that a sweep flushes its finished rows, writes its summary with the
# verdict ``interrupted`` and exits with 128 + the signal (143, 129; SIGINT 130).

#: The signals that stop a command cleanly (SIGINT is Python's KeyboardInterrupt already).
STOP_SIGNALS: tuple[int, ...] = tuple(s for s in (getattr(signal, "SIGTERM", None), getattr(signal, "SIGHUP", None))
                                      if s is not None)


def _raise(signum: int, frame) -> None:  # noqa: ANN001
    for s in STOP_SIGNALS:  # the first one stops; a second must not break the flush it started
        signal.signal(s, signal.SIG_IGN)
    raise Interrupted(signum)


@contextmanager
def stop_on_signals() -> Iterator[None]:
    """Within the block, SIGTERM and SIGHUP raise :class:`Interrupted` (then restored)."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    old = {s: signal.signal(s, _raise) for s in STOP_SIGNALS}
    try:
        yield
    finally:
        for s, h in old.items():
            signal.signal(s, h)


#: Warnings about the user's input, shown as one line ``rfbi: warning: ...`` (by their
#: class's name: this module does not import the library to know them).
INPUT_WARNINGS: tuple[str, ...] = ("MotionWarning",)


def _show_warning(message: Any, category: type, filename: str, lineno: int, file: Any = None,
                  line: Any = None, _default: Any = None) -> None:
    """A warning about the input as one line (no source file and line of rfbi's code);
    any other as Python shows it."""
    if category.__name__ in INPUT_WARNINGS:
        print(f"rfbi: warning: {message}", file=file or sys.stderr)
    else:
        _default(message, category, filename, lineno, file, line)


def main() -> None:
    """Console entry point: runs the app; bad input is one line and exit code 2."""
    import functools
    import warnings

    if not isinstance(warnings.showwarning, functools.partial):
        warnings.showwarning = functools.partial(_show_warning, _default=warnings.showwarning)
    try:
        with stop_on_signals():  # SIGTERM and SIGHUP stop like Ctrl-C (exit 143, 129)
            code = app(standalone_mode=False)  # click returns the code of a typer.Exit here
        if isinstance(code, int) and code:
            sys.exit(code)
    except InputError as exc:  # parameters shown as the options that set them
        typer.echo(f"rfbi: error: {for_options(exc)}", err=True)
        sys.exit(2)
    except typer.Exit as exc:
        sys.exit(exc.exit_code)
    except typer.Abort as exc:  # click's form of a KeyboardInterrupt (the signal is its cause)
        typer.echo("rfbi: interrupted", err=True)
        sys.exit(interrupt_code(exc.__cause__))
    except KeyboardInterrupt as exc:
        typer.echo("rfbi: interrupted", err=True)
        sys.exit(interrupt_code(exc))
    except Exception as exc:  # a bad option value or an unknown option: one line, click's exit code (2)
        if isinstance(exc, _usage_errors()):
            typer.echo(f"rfbi: error: {exc.format_message()}", err=True)
            sys.exit(exc.exit_code)
        raise


def console_main() -> None:
    """The ``rfbi`` command and ``python -m rfbi_cli``: :func:`main`, then an exit that skips
    the C++ libraries' teardown.

    pyarrow's native thread pools can abort the interpreter's final teardown ("terminate
    called without an active exception", SIGABRT: apache/arrow#34314), turning a finished
    command's exit code (0, or 2 for bad input) into -6 now and then. So once the command has
    ended, this runs what Python itself would (the threads' and the ``atexit`` handlers: Dask,
    multiprocessing, temporary files), flushes the standard streams and leaves with
    ``os._exit``. :func:`main` itself still raises ``SystemExit``, for callers in-process.
    """
    import os
    import threading
    import traceback

    try:
        main()
        code = 0
    except SystemExit as exc:
        code = exc.code if isinstance(exc.code, int) else (0 if exc.code is None else 1)
        if isinstance(exc.code, str):
            print(exc.code, file=sys.stderr)
    except BaseException:  # noqa: BLE001 - a bug: its traceback, exit 1, as Python does
        traceback.print_exc()
        code = 1
    try:
        threading._shutdown()  # type: ignore[attr-defined]  # (what finalisation does first)
        import atexit

        atexit._run_exitfuncs()
    finally:
        for stream in (sys.stdout, sys.stderr):
            try:
                stream.flush()
            except (OSError, ValueError):
                pass
        os._exit(code)


def _usage_errors() -> tuple[type, ...]:
    """click's exception classes: typer >= 0.2x vendors click (``typer._click``), older
    versions use the click package; either may be the one raising."""
    classes: list[type] = []
    try:
        from typer._click.exceptions import ClickException as Vendored  # type: ignore[import-not-found]

        classes.append(Vendored)
    except ImportError:
        pass
    try:
        import click

        classes.append(click.ClickException)
    except ImportError:
        pass
    return tuple(classes)
