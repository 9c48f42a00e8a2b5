"""``rfbi report``: the paper's findings reproduced, as Markdown and HTML with figures.

- :mod:`.runner`: runs (or resumes) every study and the eigen analysis;
- :mod:`.findings`: each finding of the paper as a function of the results tables;
- :mod:`.figures`: the paper's Figures 4-11 redrawn;
- :mod:`.document`: one document model, rendered as Markdown and HTML;
- :mod:`.build`: puts them together.
"""

from __future__ import annotations

from .build import ReportResult, build_report
from .findings import Finding, compute_findings

__all__ = ["Finding", "ReportResult", "build_report", "compute_findings"]
