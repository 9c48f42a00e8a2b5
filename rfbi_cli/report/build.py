"""``rfbi report``: run the studies and the eigen analysis, draw, check the findings, write."""

from __future__ import annotations

import platform
from collections import Counter
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from datetime import datetime, timezone
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from .. import __version__
from . import findings as fnd
from .document import Bullets, Document, Heading, Image, Para, Table, to_html, to_markdown
from .figures import FigureRef, eigen_figures, study_figures
from .collect import (OTHER_SHAFT, OTHER_SHAFT_RERUNS, Log, StudyRun, run_eigen_set, run_stability_set, run_studies,
                      shaft_checks, study_files, study_overrides)

TITLE = "Seismic response of rotating machine-structure-RFBI systems: the paper reproduced"
#: The paper's threshold speed (Figures 10-11) [rpm].
PAPER_THRESHOLD = 2150.0


@dataclass
class ReportResult:
    """What ``build_report`` wrote and found."""

    markdown: Path | None
    html: Path | None
    findings: list[fnd.Finding] = field(default_factory=list)
    sweeps: list[StudyRun] = field(default_factory=list)
    figures: list[FigureRef] = field(default_factory=list)
    interrupted: bool = False
    comparisons: list[fnd.Finding] = field(default_factory=list)  # the isolator types compared

    def verdict_counts(self) -> dict[str, int]:
        c = Counter(f.verdict for f in self.findings)
        return {v: c[v] for v in fnd.VERDICTS if c[v]}


def build_report(studies: Path, out: Path, *, results_dir: Path, rpm: np.ndarray, jobs: int | None = None,
                 executor: str = "process", scheduler: str | None = None, force: bool = False,
                 progress: bool = False, log: Log = None, time_check: Mapping[str, Any] | None = None) -> ReportResult:
    """Run (or resume) every study in ``studies`` into ``results_dir`` and the eigen analysis,
    then write ``out/index.md``, ``out/index.html`` and the figures (PNG).

    Parameters
    ----------
    studies : Path
        A directory of study files, or one study file.
    out : Path
        The report's directory.
    results_dir : Path
        One results directory per study (``results_dir/<study name>``) and the eigen tables
        (``results_dir/eigen``); a rerun resumes from them.
    rpm : ndarray
        Speeds of the eigen analysis [rpm].
    jobs, executor, scheduler, force, progress
        As for ``rfbi sweep``.
    log : callable, optional
        Receives one line per step.
    time_check : mapping, optional
        Overrides of :data:`~.collect.TIME_THRESHOLD` (the time-domain threshold check).
    """
    files = study_files(studies)
    runs, interrupted = run_studies(files, results_dir, executor=executor, jobs=jobs, scheduler=scheduler,
                                    force=force, progress=progress, log=log)
    if interrupted:
        return ReportResult(None, None, sweeps=list(runs.values()), interrupted=True)
    eigen, symmetric, eigen_info = run_eigen_set(results_dir, rpm, log)
    stability = run_stability_set(results_dir, rpm, log, time_check)
    tables: dict[str, Any] = {name: r.frame for name, r in runs.items()}
    tables.update(eigen=eigen, eigen_symmetric=symmetric, stability=stability)
    tables["rotor_modes"] = shaft_checks(rpm)
    if OTHER_SHAFT in runs:
        tables["other_shaft_modes"] = shaft_checks(rpm, study_overrides(runs[OTHER_SHAFT]))
        tables["other_shaft_pairs"] = {n: (tables[n], tables[f"{OTHER_SHAFT}_{n}"]) for n in OTHER_SHAFT_RERUNS
                                       if n in tables and f"{OTHER_SHAFT}_{n}" in tables}
    found = fnd.compute_findings(tables)
    compared = fnd.compute_comparisons(tables)
    out.mkdir(parents=True, exist_ok=True)
    if log:
        log(f"report: figures -> {out}")
    figures = study_figures(runs, out)
    at = next((i for i, f in enumerate(figures) if f.study == "speed"), len(figures))
    figures[at:at] = eigen_figures(eigen, out)  # Figure 10 before Figure 11
    doc = document(found, runs, figures, eigen, symmetric, eigen_info, results_dir, stability, compared)
    md, page = out / "index.md", out / "index.html"
    md.write_text(to_markdown(doc))
    page.write_text(to_html(doc, fnd.VERDICTS))
    return ReportResult(md, page, found, list(runs.values()), figures, comparisons=compared)


# ------------------------------------------------------------------------ the document

def document(found: Sequence[fnd.Finding], runs: Mapping[str, StudyRun], figures: Sequence[FigureRef],
             eigen: Mapping[str, Any], symmetric: Mapping[str, Any], eigen_info: Mapping[str, Any],
             results_dir: Path, stability: Mapping[str, Any] | None = None,
             compared: Sequence[fnd.Finding] = ()) -> Document:
    """The report as a :class:`Document`."""
    doc = Document(TITLE)
    counts = Counter(f.verdict for f in found)
    doc.add(Para(
        "This page is generated by `rfbi report studies/ --out docs/paper-reproduction/` (`make report`). It runs "
        "every shipped study (`studies/*.yaml`, resumed from the tables in `" + str(results_dir) + "`) and the "
        "eigen analysis, redraws the paper's Figures 4-11 from this tool's results, and checks each finding of "
        "the paper against them. The paper's figures are lost (its text survives), so the comparison is with "
        "the numbers and statements of its text. Every verdict below is computed from the results tables by "
        "`rfbi_cli/report/findings/`; none is written by hand."),
        Para(CITATION),
        Para("Verdicts: " + ", ".join(f"{counts[v]} {v}" for v in fnd.VERDICTS if counts[v])
             + (f" ({sum(1 for f in found if f.by_construction)} of the agreements by construction)"
                if any(f.by_construction for f in found) else "")
             + "".join(f"; `{f.key}` ({f.verdict}) is {fnd.CHECKS[f.key]}" for f in found if f.key in fnd.CHECKS)
             + "."))
    doc.add(Heading("The paper's findings"))
    doc.add(Table(["finding", "where in the paper", "verdict", "effect size"],
                  [[f"`{f.key}` {f.title}", f.source, f.verdict,
                    (f.effect or "-") + (" (by construction)" if f.by_construction else "")] for f in found]))
    doc.add(Para(RULES))
    for f in found:
        doc.add(Heading(f"{f.key}: {f.verdict}" + (" (by construction)" if f.by_construction else ""), 3),
                Bullets(finding_lines(f)))
    loaded = {name: r.frame for name, r in runs.items() if name == "mass_ratio_loaded"}
    if loaded:
        doc.add(Heading("Figure 6 with T_s of the loaded building"))
        doc.add(Para("The same criteria on `mass_ratio_loaded` (`building.period_basis: loaded`: T_s is the first "
                     "period of the building with the machine and its mat on board, so a heavy machine no longer "
                     "detunes the building). These readings are beside the verdicts above, not counted in them."))
        doc.add(Table(["finding", "verdict (T_s bare)", "verdict (T_s loaded)", "effect size (loaded)"],
                      [[f"`{b.key}` {b.title}", b.verdict, l_.verdict, l_.effect or "-"]
                       for b, l_ in zip([f for f in found if f.key in MASS_KEYS], mass_findings(loaded["mass_ratio_loaded"]))]))
    other = next((f for f in found if f.key == "F10-other-shaft" and f.numbers.get("verdicts")), None)
    if other:
        doc.add(Heading("The friction study with a second shaft of the same threshold"))
        doc.add(Para("`studies/other_shaft.yaml`: the friction study's grid with a shaft 0.30 m across and 2.945 m "
                     "long, its length chosen, like the default's, for the paper's threshold speed. Each counted "
                     "finding is computed from the friction table and the rotor's frequencies alone, for either shaft "
                     "(so a finding that also reads other studies may differ from its verdict above); the share that "
                     "keeps its verdict is the verdict of `F10-other-shaft`. The rows not counted come from the "
                     "mass-ratio, shaft and bearing studies rerun with the second shaft (`other_shaft_<study>`, "
                     "written by the report into the results' `supplementary/`): a secondary reading. The eigen and "
                     "speed findings are not rerun with the second shaft."))
        doc.add(Table(["finding", "verdict (default shaft)", "verdict (second shaft)", "counted in F10-other-shaft"],
                      [[f"`{k}`", a, b, "yes"] for k, (a, b) in other.numbers["verdicts"].items()]
                      + [[f"`{k}`", a, b, "no (secondary: the other studies rerun)"]
                         for k, (a, b) in other.numbers.get("secondary_verdicts", {}).items()]))
    if "isolators" in runs:
        isolator_section(doc, compared, runs)
    doc.add(Heading("Figures"))
    for ref in figures:
        doc.add(Image(ref.file, ref.caption))
    doc.add(Heading("Key tables"))
    doc.add(Heading("Threshold speeds of instability (T_s = 0.2 s, mu = 0.1; friction linearised as a permanent "
                    "slide, sgn = +1, as the paper's Figure 10)", 3), threshold_table(eigen, symmetric))
    if stability:
        doc.add(Heading("Threshold speeds by linearisation and in the time domain", 3),
                Para("The eigen analysis's threshold of a configuration with a sliding isolator depends on how its "
                     "friction is linearised (`rfbi eigen --linearisation`): held (`stick`), sliding for good with "
                     "sgn = +1 (`slide+`, the paper's) or -1 (`slide-`), or without friction (`free`). The time-domain "
                     "check (`rfbi threshold`) linearises nothing: it runs the record followed by "
                     f"{stability['settings']['tail']:g} s of free decay and bisects in rpm, to "
                     f"{stability['settings']['tolerance']:g} rpm, on whether the journals' motion decays."),
                stability_table(stability))
    doc.add(Heading("Critical speeds (whirl frequency = running speed, 1X)", 3), critical_table(eigen))
    if "friction" in runs:
        doc.add(Heading("Peak disk acceleration [g] of the friction study at four periods", 3),
                peak_table(runs["friction"].frame))
    rows_table = linear_rows_table(runs)
    if rows_table.rows:
        doc.add(Heading("Rows linearly unstable at the operating speed, and rows with journal contact", 3),
                Para("Per study and configuration: the rows whose linearised coupled system is unstable at the "
                     "running speed (`linear_stable` false; its largest real part `linear_max_real_1_s`), and those "
                     "whose journal went beyond one bearing clearance (`journal_contact`), where the linear bearing "
                     "coefficients are not valid. A finding built on such rows reads a response that would grow "
                     "without the record's end, or one the bearing model does not cover."),
                rows_table)
    doc.add(Heading("Run metadata"))
    doc.add(*metadata_blocks(runs, eigen_info, results_dir))
    return doc


def isolator_section(doc: Document, compared: Sequence[fnd.Finding], runs: Mapping[str, StudyRun]) -> None:
    """The isolator types compared (issue 16): the table and the comparison's findings."""
    from .findings import isolators as iso

    suite = runs["isolators-suite"].frame if "isolators-suite" in runs else None
    doc.add(Heading("Isolator types compared"))
    doc.add(Para("`studies/isolators.yaml` (El Centro 1940, 20 s) and, where it has run, "
                 "`studies/isolators_suite.yaml` (the 8 records of `studies/suite.yaml`, 10 s, fewer T_s): every "
                 "isolator type at both sites at equal isolation period (4 s) and comparable damping and friction "
                 "(docs/model.md 4.1), 880 rpm. Per configuration and type, ordered by the median ratio: the peak "
                 "disk acceleration over fixed's at the same T_s (and record; the suite's row is the mean over the "
                 "records at each T_s), the periods where the type is the lowest, and the displacement it costs "
                 "(the larger peak slip of the configuration's isolators) and the residual offset it leaves. The "
                 "verdicts below are expectations a practitioner brings to the choice, not claims of the paper, "
                 "and are not counted with the paper's findings; each criterion was written before the data were "
                 "read (`rfbi_cli/report/findings/criteria.py`)."))
    doc.add(Table(iso.COLUMNS, iso.comparison_rows(runs["isolators"].frame, suite)))
    doc.add(Table(["comparison", "verdict", "effect size"],
                  [[f"`{f.key}` {iso.TITLES[f.key]}", f.verdict, f.effect or "-"] for f in compared]))
    for f in compared:
        lines = finding_lines(f)
        lines[0] = f"The expectation ({f.source}): {f.claim}"
        doc.add(Heading(f"{f.key}: {f.verdict}", 3), Bullets(lines))


def linear_rows_table(runs: Mapping[str, StudyRun]) -> Table:
    """Rows not linearly stable at the operating speed, or in journal contact, per study and
    configuration (only the groups that have any)."""
    rows = []
    for name, run in runs.items():
        f = run.frame
        if "linear_stable" not in f.columns:
            continue
        contact = f["journal_contact"].fillna(False).astype(bool) if "journal_contact" in f.columns else None
        for conf, g in f.groupby("configuration", sort=False):
            unstable = ~g["linear_stable"].fillna(True).astype(bool)
            touch = int(contact.loc[g.index].sum()) if contact is not None else 0
            if unstable.any() or touch:
                worst = float(g.loc[unstable, "linear_max_real_1_s"].max()) if unstable.any() else float("nan")
                rows.append([f"`{name}`", f"`{conf}`", f"{int(unstable.sum())} of {len(g)}",
                             f"{worst:.4g}" if unstable.any() else "-", f"{touch}"])
    return Table(["study", "configuration", "linearly unstable rows", "largest real part [1/s]",
                  "rows with journal contact"], rows)


#: The paper and the closest related work (the OCR copy of the paper has no journal or author line).
CITATION = ("The paper: \"Seismic response of rotating machines-structure-RFBI systems\", John Wiley & Sons, "
            "2000 (its copyright line; the copy this project works from has no journal or author line). Closely "
            "related: Wen-Chyi Su's 1998 Oregon State University PhD thesis \"Seismic Protection of Flexible "
            "Rotating Machines Using Base Isolators\" (advisor Solomon C. S. Yim), which compares the R-FBI with laminated rubber bearings.")

RULES = ("How the verdicts are reached: each finding has one criterion (`rfbi_cli/report/findings/criteria.py`), "
         "written before the results were read, with a minimum effect size (\"raises\" or \"exceeds\" means at "
         "least 5% higher; \"no significant effect\" at most 10%). A claim that fails its criterion disagrees; a "
         "claim about several configurations is partly right when it holds for some of them. A rule thought of "
         "after the results is shown as a secondary reading and never changes a verdict. An agreement by "
         "construction (a default chosen to give the paper's number) is labelled so. Where the tool and the paper "
         "differ, the finding says which is more plausible from the physics and names the experiment that would "
         "settle it.")

#: The mass-ratio findings (Figure 6), run again on the loaded-basis table.
MASS_KEYS = ("C2", "F6a-constant", "F6b-resonance", "F6-compare")


def mass_findings(frame: pd.DataFrame) -> list[fnd.Finding]:
    fns = [fn for fn, needs in fnd.FINDINGS if needs == ("mass_ratio",)]
    return [fn(frame) for fn in fns]


def finding_lines(f: fnd.Finding) -> list[str]:
    """The bullets of one finding: the claim, the criterion, what this tool computes, the effect size,
    and where they apply a secondary reading, the construction, the difference and its physics."""
    lines = [f"The paper ({f.source}): {f.claim}"]
    if f.criterion:
        lines.append(f"Criterion: {f.criterion}")
    lines.append(f"This tool: {f.computed}")
    if f.effect:
        lines.append(f"Effect size: {f.effect}.")
    if f.secondary:
        lines.append(f"Secondary reading (not part of the verdict): {f.secondary}.")
    if f.by_construction:
        lines.append(f"By construction: {f.by_construction}")
    if f.note:
        lines.append(f"{'Note' if f.verdict == fnd.AGREES else 'Why they differ'}: {f.note}")
    if f.physics:
        lines.append(f"Physics: {f.physics}")
    return lines


def threshold_table(eigen: Mapping[str, Any], symmetric: Mapping[str, Any]) -> Table:
    """Threshold speed per model, beside the paper and the symmetrised-stiffness check."""
    paper = {"fixed": "about 2150 (almost the same)", "rotor-structure-rfbi": "about 2150",
             "rotor-rfbi-structure": "almost that of fixed", "rotor-rfbi-structure-rfbi": "different from fixed"}
    rows = []
    for conf, t in eigen.items():
        thr = f"{t.threshold.rpm:.0f}" if t.threshold.rpm is not None else t.threshold.status
        s = symmetric.get(conf)
        sym = "-" if s is None else (f"{s.threshold.rpm:.0f}" if s.threshold.rpm is not None else s.threshold.status)
        rows.append([f"`{conf}`", thr, paper.get(conf, "-"), sym])
    return Table(["model", "this tool [rpm]", "the paper [rpm]", "stiffness symmetrised [rpm]"], rows)


def stability_table(stability: Mapping[str, Any]) -> Table:
    """Per configuration: the threshold under each linearisation, and the time-domain bracket."""
    lins = ("stick", "slide+", "slide-", "free")

    def cell(v: Any) -> str:
        return f"{v:.0f}" if isinstance(v, (int, float)) else str(v)

    rows = []
    for conf, t in stability.get("time", {}).items():
        lin = stability.get("linearised", {}).get(conf, {})
        timed = (f"{t['low']:.0f}-{t['high']:.0f}" if t["status"] == "found" else t["status"])
        rows.append([f"`{conf}`"] + [cell(lin[x]) if x in lin else "-" for x in lins] + [timed])
    return Table(["model"] + [f"eigen, {x} [rpm]" for x in lins] + ["time domain (bounded-unbounded) [rpm]"], rows)


def critical_table(eigen: Mapping[str, Any], n: int = 6) -> Table:
    rows = []
    for conf, t in eigen.items():
        rotor = [c for c in t.critical_speeds if c.is_rotor]  # a building or isolator mode at 1X is not one
        crit = ", ".join(f"{c.rpm:.0f} ({c.whirl[0].upper()}, mode {c.mode})" for c in rotor[:n])
        rows.append([f"`{conf}`", crit or "none in the range"])
    return Table(["model", "critical speeds [rpm] (F forward, B backward whirl)"], rows)


def peak_table(friction: pd.DataFrame, periods: Sequence[float] = (0.2, 0.5, 1.0, 2.0)) -> Table:
    """Peak disk acceleration by configuration and mu at a few periods."""
    mus = sorted(friction[fnd.MU].unique())
    rows = []
    for conf in fnd.ALL:
        sub = friction[friction["configuration"] == conf]
        if sub.empty:
            continue
        for t in periods:
            at = sub[np.isclose(sub[fnd.TS].to_numpy(float), t)]
            if at.empty:
                continue
            vals = at.groupby(fnd.MU)[fnd.PEAK].max()
            rows.append([f"`{conf}`", f"{t:g}"] + [f"{vals.get(m, float('nan')):.3f}" for m in mus])
    return Table(["configuration", "T_s [s]"] + [f"mu = {m:g}" for m in mus], rows)


def _solver_time(frame: pd.DataFrame) -> float:
    """The solvers' wall time of the table's runs (each run once), whenever they ran."""
    if "wall_time_s" not in frame.columns:
        return float("nan")
    return float(frame.drop_duplicates("unit_id")["wall_time_s"].sum()) if "unit_id" in frame.columns \
        else float(frame["wall_time_s"].sum())


def _versions() -> str:
    import matplotlib
    import scipy

    return (f"Python {platform.python_version()}, numpy {np.__version__}, scipy {scipy.__version__}, "
            f"pandas {pd.__version__}, matplotlib {matplotlib.__version__}")


def metadata_blocks(runs: Mapping[str, StudyRun], eigen_info: Mapping[str, Any], results_dir: Path) -> list[Any]:
    """rfbi's version, the records, each study's sweep and the eigen grid."""
    records: dict[str, str] = {}
    for r in runs.values():
        records.update(r.metadata.get("records", {}))
    blocks: list[Any] = [Bullets([
        f"rfbi {__version__}; generated {datetime.now(timezone.utc).strftime('%Y-%m-%d %H:%M UTC')}; {_versions()}",
        "records: " + "; ".join(f"`{k}` SHA-256 {v[:16]}..." for k, v in sorted(records.items())),
        f"results: `{results_dir}` (one Parquet dataset per study; `rfbi show DIR` summarises one)",
        f"eigen analysis: {', '.join(eigen_info.get('set', []))}; {eigen_info.get('rpm', ['?'])[0]:g}-"
        f"{eigen_info.get('rpm', ['?', '?'])[-1]:g} rpm, {eigen_info.get('n_speeds')} speeds; tables in "
        f"`{results_dir / 'eigen'}`",
    ])]
    rows = []
    for r in runs.values():
        statuses = ", ".join(f"{n} {s}" for s, n in sorted(r.statuses.items()))
        rows.append([f"`{r.name}`" + (" (supplementary)" if r.supplementary else ""), f"`{r.file}`",
                     str(r.metadata.get("study_checksum", ""))[:12], str(r.sweep.rows), str(r.sweep.units), str(r.sweep.ran),
                     str(r.sweep.reused), statuses, f"{_solver_time(r.frame):.1f}", f"{r.sweep.wall_time_s:.1f}"])
    blocks.append(Table(["study", "file", "SHA-256", "rows", "runs", "ran", "reused", "rows by status",
                         "solver time [s]", "this sweep [s]"], rows))
    bad = [(r.name, row) for r in runs.values() for _, row in r.frame.iterrows() if row["status"] != "ok"]
    if bad:
        blocks.append(Para("Rows not `ok`:"))
        blocks.append(Bullets([f"`{name}` case {row['case_index']} `{row['configuration']}`: {row['status']}: "
                               f"{row['message']}" for name, row in bad[:20]]))
    return blocks
