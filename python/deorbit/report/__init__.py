"""Reports a person reads: one self-contained HTML page for any result directory (`deorbit report DIR`).

The page holds the headline figures of the run's ``summary.json`` (for a campaign directory, the campaign
summary), the rule table where the summary has one (``rules``: compliance), every plot of the directory
inlined as a data URI, the scenario it came from and the software version. It loads nothing: no network
request, no external style sheet or script.
"""

from __future__ import annotations

from deorbit.report.html import build_report, display_number, headline_rows, write_report

__all__ = ["build_report", "display_number", "headline_rows", "write_report"]
