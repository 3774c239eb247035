"""Disposal rules and their verdicts from the runs of a lifetime prediction.

Each rule is a deadline counted from the end of the mission and a probability that the re-entry must meet
it with. The probability of a rule is the share of the runs that re-enter by the deadline (a run that does
not re-enter within the horizon misses every deadline); the rule is met when that share is at least the
required probability. The margin is the deadline minus the re-entry epoch at the required quantile of the
runs (for 0.9: the epoch that 90 % of the runs re-enter by): positive when the rule is met with room.

* FCC 47 CFR 25.283(e) (Second Report and Order, FCC 22-74, in force for applications from 2024-09-29):
  space stations ending their mission in or passing through LEO (below 2000 km) dispose by atmospheric
  re-entry as soon as practicable and within 5 years of the end of the mission. The rule names no
  probability; it is judged on the predicted lifetime, the median of the runs (required probability 0.5).
* ESA Space Debris Mitigation Requirements, ESSB-ST-U-007 Issue 1 (2023), §5.3.3.2: LEO disposal within 5
  years after the end of the mission, with a probability of successful disposal of at least 0.9.
* IADC Space Debris Mitigation Guidelines (IADC-02-01 Rev. 3, 2021) §5.3.2 and ISO 24113:2019 §6.3.3: 25
  years; ISO 24113 asks for a probability of successful disposal of at least 0.9, used here.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from datetime import datetime, timedelta
from typing import Any

import numpy as np

from deorbit.sims.units import YEAR_DAYS


@dataclass(frozen=True)
class Rule:
    name: str
    limit_years: float
    required_probability: float
    source: str


RULES: tuple[Rule, ...] = (
    Rule("FCC 47 CFR 25.283(e)", 5.0, 0.5, "re-entry within 5 years after the end of the mission (LEO)"),
    Rule("ESA ESSB-ST-U-007", 5.0, 0.9, "LEO disposal within 5 years, probability of success >= 0.9"),
    Rule("IADC / ISO 24113", 25.0, 0.9, "re-entry within 25 years (ISO 24113: probability >= 0.9)"),
)


def reentry_days(rows: list[dict[str, Any]], nominal_days: float | None) -> np.ndarray:
    """Re-entry times of the runs in days after the prediction epoch (inf: not within the horizon); with no
    runs, the nominal prediction alone."""
    ok = [r for r in rows if r.get("status") == "ok"]
    if not ok:
        return np.array([np.inf if nominal_days is None else float(nominal_days)])
    return np.array([np.inf if r.get("lifetime_days") is None else float(r["lifetime_days"]) for r in ok])


def evaluate(at: datetime, end_of_mission: datetime, days: np.ndarray,
             rules: tuple[Rule, ...] = RULES) -> list[dict[str, Any]]:
    """The verdict of each rule for the re-entry times ``days`` (after ``at``) of the runs."""
    from deorbit._input import ArgumentError
    from deorbit.lifetime.tle import iso  # the summary's other epochs' spelling (2024-01-01T00:00:00.000Z)

    try:
        days = np.asarray(days, dtype=float).reshape(-1)
    except (TypeError, ValueError):
        raise ArgumentError(f"invalid days: expected numbers of days, got {days!r}") from None
    if days.size == 0:
        raise ArgumentError("invalid days: no runs to judge")
    if np.isnan(days).any() or (days == -np.inf).any():
        raise ArgumentError("invalid days: each must be a number of days or inf (not re-entered), not NaN or -inf")
    eom_days = (end_of_mission - at) / timedelta(days=1)
    out = []
    for rule in rules:
        deadline = eom_days + rule.limit_years * YEAR_DAYS
        probability = float(np.mean(days <= deadline))
        q = float(np.quantile(days, rule.required_probability, method="inverted_cdf"))
        margin = deadline - q if math.isfinite(q) else None
        out.append(
            {
                "name": rule.name,
                "limit_years": rule.limit_years,
                "probability": probability,
                "required_probability": rule.required_probability,
                "compliant": probability >= rule.required_probability,
                "margin_days": margin,
                "deadline_utc": iso(end_of_mission + timedelta(days=rule.limit_years * YEAR_DAYS)),
                "requirement": rule.source,
            }
        )
    return out


__all__ = ["RULES", "YEAR_DAYS", "Rule", "evaluate", "reentry_days"]
