"""Kind ``orbit``: a point-mass spacecraft with drag, propagated until re-entry or the end of the duration.

``scenario`` (the pydantic model), ``job`` (``deorbit run``: propagation -> trajectory, plots, summary),
``plots``, ``campaign`` (orbital lifetime Monte Carlo). The propagation API itself is :mod:`deorbit.orbit`.
Importing this package loads only the scenario model; the rest loads when used.
"""

from deorbit.sims.orbit.scenario import OrbitScenario
from deorbit.sims.registry import DurationField, SimKind

KIND = SimKind(
    name="orbit",
    scenario_model=OrbitScenario,
    job="deorbit.sims.orbit.job:run",
    campaign_runner="deorbit.sims.orbit.campaign:run",
    campaign_validators=("deorbit.sims.orbit.campaign:validate",),
    campaign_summary="deorbit.sims.orbit.campaign:summarize_runs",
    histograms_first=("lifetime_days",),
    metric_labels={"lifetime_days": "orbital lifetime [days]"},
    duration=DurationField("propagation.duration_days"),
)

__all__ = ["KIND", "OrbitScenario"]
