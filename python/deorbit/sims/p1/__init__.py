"""Kind ``p1``: electric-thruster deorbit with the geomagnetic field tracker (Morales et al. 2019).

``scenario`` (the pydantic model), ``config`` (scenario -> core config), ``job`` (``deorbit run``: core ->
files, plots, summary), ``plots`` (the paper's figures), ``campaign`` (Monte Carlo runner and statistics).
Importing this package loads only the scenario model; the rest loads when used.
"""

from deorbit.sims.p1.scenario import P1Scenario
from deorbit.sims.registry import DurationField, SimKind

KIND = SimKind(
    name="p1",
    scenario_model=P1Scenario,
    job="deorbit.sims.p1.job:run",
    campaign_runner="deorbit.sims.p1.campaign:run",
    campaign_validators=("deorbit.sims.p1.campaign:validate",),
    campaign_summary="deorbit.sims.p1.campaign:summarize_runs",
    histograms_first=("deorbit_time_days",),
    metric_labels={"deorbit_time_days": "deorbit time [days]"},
    duration=DurationField("simulation.duration_days"),
)

__all__ = ["KIND", "P1Scenario"]
