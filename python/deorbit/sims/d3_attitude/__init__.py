"""Kind ``d3_attitude``: the attitude of the D3 dart (Omar & Bevilacqua 2019 §2, §8.1) — B-dot detumble with
the D3 torquers after ISS deployment, boom deployment, passive aerodynamic and gravity-gradient stabilisation.

``scenario`` (the pydantic model), ``job`` (``deorbit run``: core -> time series, summary, plots), ``plots``.
Importing this package loads only the scenario model; the rest loads when used.
"""

from deorbit.sims.d3_attitude.scenario import D3AttitudeScenario
from deorbit.sims.registry import DurationField, SimKind

KIND = SimKind(
    name="d3_attitude",
    scenario_model=D3AttitudeScenario,
    job="deorbit.sims.d3_attitude.job:run",
    duration=DurationField("simulation.duration_s", unit="s"),
)

__all__ = ["KIND", "D3AttitudeScenario"]
