"""The scenario kind ``compliance`` (registered through ``deorbit.compliance.KIND``)."""

from deorbit.compliance.scenario import ComplianceScenario
from deorbit.sims.registry import DurationField, SimKind

MIN_HORIZON_DAYS = 2.0
"""Shortest horizon a `--duration-days` gives: the lifetime propagators refuse a space-weather table that ends
less than a day after the epoch (i20core's check), which a shorter horizon makes."""

KIND = SimKind(
    name="compliance",
    scenario_model=ComplianceScenario,
    job="deorbit.compliance.job:run",
    duration=DurationField("max_years", unit="years", at_least_days=MIN_HORIZON_DAYS, shortens_only=True),
)

__all__ = ["KIND"]
