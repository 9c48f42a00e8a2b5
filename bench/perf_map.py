"""Where the compiled solver spends its time, by function: a perf map for numba's kernels.

Not a section. ``perf`` (Debian's linux-perf) samples numba's compiled code as anonymous
``[JIT]`` addresses; this script compiles the kernels in its own process (into an empty
numba cache, so that the compiled modules, and with them the functions' names, are in
memory: a kernel loaded from the cache has no module to name its functions), writes
``/tmp/perf-PID.map`` (the file ``perf report`` reads for a process's JIT code), then
solves one case again and again::

    perf record -e cpu-clock -F 2000 -o perf.data python -m bench.perf_map --seconds 10
    perf report -i perf.data --time 80%-100% --no-children --sort dso,sym -g none

(the first part of the record is the compilation: ``--time`` keeps the loop). Where the
machine has no hardware counters, ``-e cpu-clock`` samples on the clock; numba's code keeps
no frame pointers, so callers are not attributed (``-g`` gives nothing useful). Each
map entry's size is the distance to the next function's address (a function's true size
is not known here; the last gets 4 kB).
"""

from __future__ import annotations

import argparse
import os
import sys
import tempfile
import time
from collections.abc import Iterable
from pathlib import Path


def map_lines(entries: Iterable[tuple[int, str]], last_size: int = 4096) -> list[str]:
    """The lines of a perf map (``START SIZE NAME``, hexadecimal, sorted by address) for
    ``(address, name)`` pairs; each size runs to the next address, duplicates dropped.

    Examples
    --------
    >>> map_lines([(0x2000, "b"), (0x1000, "a"), (0x1000, "a")])
    ['1000 1000 a', '2000 1000 b']
    """
    pairs = sorted(set(entries))
    out = []
    for i, (addr, name) in enumerate(pairs):
        size = pairs[i + 1][0] - addr if i + 1 < len(pairs) else last_size
        out.append(f"{addr:x} {max(size, 1):x} {name}")
    return out


def short_name(mangled: str) -> str:
    """A numba function's mangled LLVM name as its Python name (perf prints names whole,
    and numba's run to hundreds of characters): the last of the length-prefixed names after
    ``_ZN`` (numba's ABI tags ``B...`` follow it), marked where it is the CPython wrapper or
    the C entry of a compiled function; other names (NRT_incref, say) as they are.

    Examples
    --------
    >>> short_name("_ZN8rfbi_cli5solve7kernels7advanceB3v64B52c8tJTIeFIjx")
    'advance'
    >>> short_name("_ZN7cpython8rfbi_cli5solve13event_kernels5marchB2v3B40c8t")
    'march (cpython wrapper)'
    >>> short_name("NRT_incref")
    'NRT_incref'
    """
    name, mark = mangled, ""
    if name.startswith("cfunc."):
        name, mark = name[len("cfunc."):], " (C entry)"
    if not name.startswith("_ZN"):
        return mangled[:80]
    parts, i = [], 3
    while i < len(name) and name[i].isdigit():
        j = i
        while j < len(name) and name[j].isdigit():
            j += 1
        n = int(name[i:j])
        parts.append(name[j:j + n])
        i = j + n
    if parts and parts[0] == "cpython":
        parts, mark = parts[1:], " (cpython wrapper)"
    return (parts[-1] if parts else mangled[:80]) + mark


def compiled_functions(modules) -> list[tuple[int, str]]:
    """``(address, name)`` of every function defined in the compiled code of the numba
    dispatchers of ``modules`` (each dispatcher's library holds the kernels it calls)."""
    out = []
    for mod in modules:
        for f in vars(mod).values():
            for cres in getattr(f, "overloads", {}).values():
                lib = cres.library
                try:
                    functions = lib._final_module.functions
                except Exception:  # loaded from numba's cache: no module to read names from
                    continue
                for fn in functions:
                    if fn.is_declaration:
                        continue
                    try:
                        addr = lib.get_pointer_to_function(fn.name)
                    except Exception:
                        continue
                    if addr:
                        out.append((int(addr), short_name(fn.name)))
    return out


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m bench.perf_map", description=__doc__.split("\n\n")[0])
    ap.add_argument("--seconds", type=float, default=10.0, help="how long to solve again and again (default 10)")
    ap.add_argument("--period", type=float, default=0.1, help="T_s of the case (default 0.1: the friction study's run with the most events)")
    ap.add_argument("--mu", type=float, default=0.05, help="mu of both isolators (default 0.05)")
    ap.add_argument("--fresh", action="store_true", help="a fresh system each solve (the phases decomposed each time)")
    args = ap.parse_args(argv)
    os.environ["NUMBA_CACHE_DIR"] = tempfile.mkdtemp(prefix="rfbi-perf-map-")  # compile here: names in memory
    sys.path.insert(0, str(Path(__file__).resolve().parent.parent))
    from bench.case_set import FULL, Case
    from rfbi_cli.case.simulate import coupled_system
    from rfbi_cli.solve import METHODS, SolverOptions, event_kernels, kernels

    cfg, exc, parts, omega = Case(FULL, args.period, args.mu).prepare()
    system = coupled_system(parts, FULL, omega, cfg.solver.rotor_modes)
    METHODS["exact"](SolverOptions()).solve(system, exc)  # compiles
    lines = map_lines(compiled_functions([kernels, event_kernels]))
    path = Path(f"/tmp/perf-{os.getpid()}.map")
    path.write_text("\n".join(lines) + "\n")
    print(f"{path}: {len(lines)} compiled functions; solving for {args.seconds:g} s", file=sys.stderr, flush=True)
    t0, n = time.perf_counter(), 0
    while time.perf_counter() - t0 < args.seconds:
        if args.fresh:
            system = coupled_system(parts, FULL, omega, cfg.solver.rotor_modes)
        METHODS["exact"](SolverOptions()).solve(system, exc)
        n += 1
    print(f"{n} solves, {1e3 * (time.perf_counter() - t0) / n:.1f} ms each", file=sys.stderr)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
