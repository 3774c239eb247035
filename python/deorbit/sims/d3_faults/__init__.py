"""Kind ``d3_faults``: one D3 boom deployer (the core's motor, gearbox, spool and encoder model) driven by the
flight-software deployer controller, with the Table 3 faults of Omar & Bevilacqua 2019 injected.

``scenario`` (the pydantic model), ``job`` (``deorbit run``: the coupled simulation -> time series, summary,
plot), ``plots``, ``campaign`` (fault campaigns: detection rate and latency per fault kind). Importing this
package loads only the scenario model; the rest loads when used.
"""

from deorbit.sims.d3_faults.scenario import D3FaultsScenario
from deorbit.sims.registry import DurationField, SimKind

KIND = SimKind(
    name="d3_faults",
    scenario_model=D3FaultsScenario,
    job="deorbit.sims.d3_faults.job:run",
    campaign_runner="deorbit.sims.d3_faults.campaign:run",
    campaign_validators=("deorbit.sims.d3_faults.campaign:validate",),
    campaign_summary="deorbit.sims.d3_faults.campaign:summarize_runs",
    histograms_first=("detection_latency_s",),
    metric_labels={"detection_latency_s": "detection latency [s]"},
    duration=DurationField("simulation.duration_s", unit="s"),
)

__all__ = ["KIND", "D3FaultsScenario"]
