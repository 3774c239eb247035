"""Compatibility: the P1 kind now lives in :mod:`deorbit.sims.p1` (``job``, ``config``, ``campaign``).

These names keep working, including the campaign runner path ``deorbit.p1:run_for_campaign`` stored in the
manifests of campaigns created before the move (so that they can be resumed).
"""

from deorbit.sims.p1.campaign import run as run_for_campaign
from deorbit.sims.p1.campaign import validate as validate_for_campaign
from deorbit.sims.p1.config import core_config
from deorbit.sims.p1.job import run as run_p1_scenario
from deorbit.sims.p1.job import series_columns, simulate, summary_dict
from deorbit.sims.p1.scenario import P1Scenario

__all__ = [
    "P1Scenario",
    "core_config",
    "run_for_campaign",
    "run_p1_scenario",
    "series_columns",
    "simulate",
    "summary_dict",
    "validate_for_campaign",
]
