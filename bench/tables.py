"""The printed tables: the run's summary (``table``) and the README's tables (``markdown``, ``--markdown``)."""

from __future__ import annotations

from typing import Any

from .results import lookup


def _fmt(v: Any, unit: str = "") -> str:
    if v is None:
        return "-"
    if isinstance(v, str):
        return v
    if unit == "ms":
        return f"{v:.1f} ms"
    if unit == "%":
        return f"{v:.3f} %"
    if unit == "x":
        return f"{v:.2f}x"
    if unit == "s":
        return f"{v:.3f} s"
    if unit == "MB":
        return f"{v:.0f} MB"
    return f"{v:.3g}"


def table(results: dict[str, Any]) -> str:
    """The summary printed at the end of a run: each section's figures, then the targets."""
    out: list[str] = []
    sec = {}
    for name, v in results.get("sections", {}).items():
        if "error" in v or "skipped" in v:
            out.append(f"section {name}: {'ERROR ' + v['error'] if 'error' in v else 'skipped: ' + v['skipped']}")
        else:
            sec[name] = v
    cases = lookup(sec, "cases", "cases", default=[])
    acc = {c["case"]: c for c in lookup(sec, "accuracy", "cases", default=[])}
    if cases:
        out.append("Per case (El Centro x+y 20 s; median of fresh cases; errors vs converged reference)")
        out.append(f"  {'case':42s} {'exact':>9s} {'reused':>9s} {'newmark':>9s} {'ratio':>7s} "
                   f"{'err exact':>10s} {'err nmk':>10s} {'events':>6s}")
        for c in cases:
            a = acc.get(c["case"], {})
            ee, en = lookup(a, "exact", "max_rel"), lookup(a, "newmark", "max_rel")
            out.append(f"  {c['case']:42s} {c['exact']['fresh_s']['median'] * 1e3:7.1f}ms "
                       f"{c['exact']['reused_s']['median'] * 1e3:7.1f}ms {c['newmark']['fresh_s']['median'] * 1e3:7.0f}ms "
                       f"{c['ratio_newmark_over_exact']:6.1f}x {_fmt(None if ee is None else ee * 100, '%'):>10s} "
                       f"{_fmt(None if en is None else en * 100, '%'):>10s} {c['exact']['events']:6d}")
    elif acc:
        out.append("Accuracy (max relative peak error vs converged reference)")
        for name, a in acc.items():
            out.append(f"  {name:42s} exact {_fmt(a['exact']['max_rel'] * 100, '%')}  "
                       f"newmark {_fmt(a['newmark']['max_rel'] * 100, '%')}")
    d = sec.get("duration")
    if d:
        pts = ", ".join(f"{p['duration_s']:g}s: {p['time_s']['median'] * 1e3:.0f} ms" for p in d["points"])
        aff = d.get("fit_affine", {})
        out.append(f"Duration scaling: {pts}; exponent {d['fit']['exponent']:.2f} (between points: "
                   + ", ".join(f"{v:.2f}" for v in d.get("local_exponents", []))
                   + f"); affine fit {aff.get('fixed', float('nan')) * 1e3:.0f} ms + "
                   f"{aff.get('per_unit', float('nan')) * 1e3:.1f} ms per record second")
    e = sec.get("elements")
    if e:
        pts = ", ".join(f"{p['n_elements']} el ({p['rotor_dof']} DOF): {p['time_s']['median'] * 1e3:.0f} ms"
                        for p in e["points"])
        out.append(f"Rotor scaling ({e['duration_s']:g} s): {pts}; exponent vs rotor DOF "
                   f"{e['fit_rotor_dof']['exponent']:.2f} (between points: "
                   + ", ".join(f"{v:.2f}" for v in e.get("local_exponents_rotor_dof", [])) + ")")
    s = sec.get("sweep")
    if s:
        out.append(f"Sweep throughput ({s['cases']} cases, {s['runs']} runs): jobs 1 {s['jobs_1']['runs_per_s']:.2f} "
                   f"runs/s ({s['jobs_1']['cases_per_s']:.2f} cases/s), jobs 2 {s['jobs_2']['runs_per_s']:.2f} runs/s "
                   f"({s['jobs_2']['cases_per_s']:.2f} cases/s); efficiency {s['efficiency']:.2f}"
                   + (f" (median of the paired repeats {s['efficiency_per_pair']:.2f}; the machine's own on a "
                      f"LAPACK loop {s['machine']['efficiency']:.2f})" if "machine" in s else ""))
    f = sec.get("friction")
    if f and "wall_s" in f:
        out.append(f"friction.yaml, --jobs 2: {f['wall_s']:.1f} s ({f['runs']} runs, {f['runs_per_s']:.2f} runs/s)")
        c = f.get("command")
        if c:
            out.append(f"friction.yaml as a command: --jobs 1 {c['jobs_1_s']['median']:.1f} s, --jobs 2 "
                       f"{c['jobs_2_s']['median']:.1f} s; efficiency {c['efficiency']:.2f} (median of the paired "
                       f"repeats {c['efficiency_per_pair']:.2f})")
    g = sec.get("eigen")
    if g:
        out.append(f"Eigen ({g['speeds']} speeds): compute {g['compute_s']['median']:.3f} s "
                   f"({g['per_speed_s'] * 1e3:.1f} ms/speed), command {g['command_s']['median']:.3f} s "
                   f"(python start {g['python_start_s']['median']:.3f} s, import rfbi_cli.cli.app "
                   f"{g['import_cli_s']['median']:.3f} s)")
    m = sec.get("memory_worker")
    if m:
        out.append("Worker memory (one full case): " + ", ".join(
            f"{k} {v['peak_mb']:.0f} MB (after imports {v['rss_after_imports_mb']:.0f} MB)"
            for k, v in m["methods"].items()))
    ms = sec.get("memory_sweep")
    if ms and "at" in ms:
        pts = ", ".join(f"{int(p['fraction'] * 100)}%: dispatcher {p['dispatcher_mb']:.0f} MB, worker "
                        f"{p['workers_max_mb']:.0f} MB" for p in ms["at"] if p)
        out.append(f"Memory over {ms['cases']} cases ({ms['sweep_s']:.0f} s): {pts}; flat: {ms['flat']}")
    out.append("")
    out.append(f"  {'target':52s} {'wanted':>17s} {'measured':>14s}  status")
    for t in results.get("targets", []):
        status = {True: "met", False: "NOT MET", None: "not measured"}[t["met"]]
        meas = t["measured"]
        meas = meas if isinstance(meas, str) else _fmt(meas, t["unit"])
        if isinstance(t["measured"], str):
            out.append(f"  {t['target']:52s} {t['wanted']:>17s}  {status}: {meas}")
        else:
            out.append(f"  {t['target']:52s} {t['wanted']:>17s} {meas:>14s}  {status}")
    return "\n".join(out)


def _fmt_ms(s: float) -> str:
    return f"{s * 1e3:.0f} ms"


def _pct(x: float | None) -> str:
    return "-" if x is None else f"{x * 100:.3f}%"


def markdown(results: dict[str, Any]) -> str:
    """The README's two performance tables (per case; targets) from a results file."""
    sec = results.get("sections", {})
    acc = {c["case"]: c for c in lookup(sec, "accuracy", "cases", default=[])}
    lines = ["| case (El Centro x+y, 20 s) | exact | exact, phases reused | Newmark | ratio "
             "| peak error exact / Newmark | events |", "|---|---|---|---|---|---|---|"]
    for c in lookup(sec, "cases", "cases", default=[]):
        mu = "" if c.get("mu") is None else f", mu = {c['mu']:.2f}"
        a = acc.get(c["case"], {})
        err = f"{_pct(lookup(a, 'exact', 'max_rel'))} / {_pct(lookup(a, 'newmark', 'max_rel'))}"
        where = "the default config" if c.get("period") is None else f"T_s = {c['period']:.1f} s{mu}"
        lines.append(f"| `{c['configuration']}`, {where} | {_fmt_ms(c['exact']['fresh_s']['median'])} "
                     f"| {_fmt_ms(c['exact']['reused_s']['median'])} | {_fmt_ms(c['newmark']['fresh_s']['median'])} "
                     f"| {c['ratio_newmark_over_exact']:.1f}x | {err} | {c['exact']['events']} |")
    lines += ["", "| target (issues 5 and 12) | wanted | measured | met |", "|---|---|---|---|"]
    for t in results.get("targets", []):
        m = t["measured"]
        shown = m if isinstance(m, str) else (f"{m:.3g} {t['unit']}".strip() if m is not None else "-")
        met = {True: "yes", False: "no", None: "not measured"}[t["met"]]
        lines.append(f"| {t['target']} | {t['wanted']} | {shown} | {met} |")
    when = sorted(v["section"]["measured_at"] for v in sec.values() if "measured_at" in v.get("section", {}))
    span = f"sections measured {when[0]} to {when[-1]}" if when else "no section measured"
    lines += ["", f"(`bench/results.json`: {span}; commit {str(results.get('machine', {}).get('commit', '?'))[:10]})"]
    return "\n".join(lines)
