"""Kind ``mission``: the whole D3 mission, ISS deployment to re-entry, with the flight software (``deorbit.fsw``)
in the loop against the simulated spacecraft (docs/mission.md).

``scenario`` (the pydantic model), ``sim`` (the loop), ``hardware`` (the simulated devices behind the
flight-software interfaces), ``services`` (guidance, tracking and detumble over the core), ``job`` (files),
``plots``, ``ground`` (``--ground``: against Yamcs). Importing this package loads only the scenario model.
"""

from deorbit.sims.mission.scenario import MissionScenario
from deorbit.sims.registry import DurationField, SimKind

KIND = SimKind(
    name="mission",
    scenario_model=MissionScenario,
    job="deorbit.sims.mission.job:run",
    duration=DurationField("mission.max_days"),
)

__all__ = ["KIND", "MissionScenario"]
