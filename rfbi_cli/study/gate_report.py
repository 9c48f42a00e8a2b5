"""The outcomes of design gates written out for people and CI: the report text of ``rfbi
check`` (and of a sweep's checks), and JUnit XML (one test case per gate and configuration).

The gates and their outcomes are those of :mod:`.gates`.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from collections.abc import Mapping, Sequence
from typing import Any

from ..outputs import COLUMNS
from .gates import Outcome


def unit_suffix(column: str) -> str:
    """`` g`` for a column in g (its unit in the row schema); empty when dimensionless or unknown.

    Examples
    --------
    >>> unit_suffix("peak_disk_acc_g"), unit_suffix("peak_journal_ratio")
    (' g', '')
    """
    stat, _, plain = column.rpartition(":")
    col = COLUMNS.get(plain)
    if stat == "beta":  # a dispersion is dimensionless
        return ""
    return "" if col is None or col.unit == "-" else f" {col.unit}"


def _fmt_params(params: Mapping[str, Any]) -> str:
    return ", ".join(f"{k}={v:g}" if isinstance(v, float) else f"{k}={v}" for k, v in params.items())


def report_text(outcomes: Sequence[Outcome], failed: int, allow_failures: bool, top: int = 5) -> str:
    """One line per outcome, the worst violating cases under each, and the verdict."""
    lines = []
    for o in outcomes:
        tag = o.verdict.upper()
        u = unit_suffix(o.gate.column)
        if o.verdict == "fail":
            w = o.violations[0]
            lines.append(f"  {tag:<7} {o.label}: {len(o.violations)} of {o.evaluated} cases violate; "
                         f"worst {w.value:.4g}{u} (margin {w.margin:+.3g}{u})")
            for r in o.violations[:top]:
                lines.append(f"            case {r.case_index} ({_fmt_params(r.parameters) or r.case_id}): "
                             f"{r.value:.4g}{u} (margin {r.margin:+.3g}{u}){'' if r.status == 'ok' else ', ' + r.status}")
            if len(o.violations) > top:
                lines.append(f"            ... and {len(o.violations) - top} more")
        elif o.verdict == "skipped":
            lines.append(f"  {tag:<7} {o.label}: no values ({o.rows} rows)")
        else:
            w = o.worst
            extra = f"; {o.failed_cases} case(s) failed to run" if o.failed_cases else ""
            lines.append(f"  {tag:<7} {o.label}: {o.evaluated} cases, worst {w.value:.4g}{u} "
                         f"(margin {w.margin:+.3g}{u}) at case {w.case_index}{extra}"
                         if w else f"  {tag:<7} {o.label}: {o.rows} rows{extra}")
    if failed:
        lines.append(f"{failed} row(s) failed to run (status failed or timeout)"
                     + ("; allowed (--allow-failures)" if allow_failures else ""))
    lines.append("verdict: " + verdict_line(outcomes, failed, allow_failures))
    return "\n".join(lines)


def verdict_line(outcomes: Sequence[Outcome], failed: int, allow_failures: bool) -> str:
    """``PASS: 8 checks passed`` or ``FAIL: 1 of 8 checks failed`` (and why)."""
    n_bad = sum(o.verdict in ("fail", "error") for o in outcomes)
    skipped = sum(o.verdict == "skipped" for o in outcomes)
    more = f", {skipped} skipped (no values)" if skipped else ""
    if n_bad:
        return f"FAIL: {n_bad} of {len(outcomes)} checks failed{more}"
    if failed and not allow_failures:
        return (f"FAIL: {failed} row(s) failed to run (--allow-failures accepts them); "
                f"{len(outcomes) - skipped} checks passed{more}")
    return f"PASS: {len(outcomes) - skipped} checks passed{more}"


def junit_xml(outcomes: Sequence[Outcome], suite: str, classname: str = "rfbi", top: int = 10) -> ET.ElementTree:
    """JUnit XML: one ``<testcase>`` per outcome, ``<failure>`` where a gate is violated,
    ``<error>`` where cases failed to run, ``<skipped>`` where there is nothing to check."""
    counts = {v: sum(o.verdict == v for o in outcomes) for v in ("fail", "error", "skipped")}
    attrs = {"name": suite, "tests": str(len(outcomes)), "failures": str(counts["fail"]),
             "errors": str(counts["error"]), "skipped": str(counts["skipped"]), "time": "0"}
    root = ET.Element("testsuites", attrs)
    ts = ET.SubElement(root, "testsuite", attrs)
    for o in outcomes:
        tc = ET.SubElement(ts, "testcase", {"classname": f"{classname}.{o.configuration}", "name": o.gate.label,
                                            "time": "0"})
        if o.verdict == "fail":
            w = o.violations[0]
            msg = f"{len(o.violations)} of {o.evaluated} cases violate {o.gate.label}; worst {w.value:.6g} " \
                  f"(margin {w.margin:+.3g})"
            body = "\n".join(f"case {r.case_index} {r.case_id} ({_fmt_params(r.parameters)}): {r.value:.6g} "
                             f"(margin {r.margin:+.3g})" for r in o.violations[:top])
            ET.SubElement(tc, "failure", {"message": msg, "type": "gate"}).text = body
        elif o.verdict == "error":
            ET.SubElement(tc, "error", {"message": f"{o.failed_cases} case(s) failed to run", "type": "failed-case"})
        elif o.verdict == "skipped":
            ET.SubElement(tc, "skipped", {"message": f"no values to check ({o.rows} rows)"})
        elif o.worst is not None:
            ET.SubElement(tc, "system-out").text = (f"{o.evaluated} cases; worst {o.worst.value:.6g} "
                                                    f"(margin {o.worst.margin:+.3g}) at case {o.worst.case_index}")
    ET.indent(root)
    return ET.ElementTree(root)
