"""Kind ``p2``: drag-modulated re-entry targeting with the D3 drag device (Omar & Bevilacqua 2019).

``scenario`` (the pydantic model), ``config`` (scenario -> core config), ``job`` (``deorbit run`` and
``deorbit guidance``: core -> files, plots, summary), ``plots`` (the paper's figures), ``campaign`` (Monte
Carlo runner and statistics). Importing this package loads only the scenario model; the rest loads when used.
"""

from deorbit.sims.p2.scenario import P2Scenario
from deorbit.sims.registry import DurationField, SimKind

KIND = SimKind(
    name="p2",
    scenario_model=P2Scenario,
    job="deorbit.sims.p2.job:run",
    campaign_runner="deorbit.sims.p2.campaign:run",
    campaign_validators=("deorbit.sims.p2.campaign:validate",),
    campaign_summary="deorbit.sims.p2.campaign:summarize_runs",
    campaign_figures="deorbit.sims.p2.campaign:campaign_figures",
    histograms_first=("guidance_error_km", "tracking_error_km_at_120km"),
    metric_labels={
        "guidance_error_km": "guidance error [km]",
        "tracking_error_km_at_120km": "tracking error at 120 km [km]",
    },
    duration=DurationField("orbit.lifetime_days", clears=("orbit.altitude_km",)),  # the start altitude follows
    overrides={"target_lat_deg": "target.lat_deg", "target_lon_deg": "target.lon_deg"},
)

__all__ = ["KIND", "P2Scenario"]
