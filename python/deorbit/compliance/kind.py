"""The scenario kind ``compliance`` (registered through ``deorbit.compliance.KIND``)."""

from deorbit.compliance.scenario import ComplianceScenario
from deorbit.sims.registry import SimKind

KIND = SimKind(
    name="compliance",
    scenario_model=ComplianceScenario,
    job="deorbit.compliance.job:run",
)

__all__ = ["KIND"]
