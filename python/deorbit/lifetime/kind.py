"""The scenario kind ``lifetime`` (registered through ``deorbit.lifetime.KIND``)."""

from deorbit.lifetime.scenario import LifetimeScenario
from deorbit.sims.registry import DurationField, SimKind

KIND = SimKind(
    name="lifetime",
    scenario_model=LifetimeScenario,
    job="deorbit.lifetime.job:run",
    campaign_runner="deorbit.lifetime.campaign:run",
    campaign_validators=("deorbit.lifetime.campaign:validate",),
    histograms_first=("lifetime_days",),
    metric_labels={"lifetime_days": "orbital lifetime [days]"},
    duration=DurationField("max_years", unit="years", at_least_days=1.0, shortens_only=True),
)

__all__ = ["KIND"]
