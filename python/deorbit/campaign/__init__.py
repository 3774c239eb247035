"""Monte Carlo campaigns: dispersed scenarios, run on local processes or Dask, persisted incrementally.

Typical use::

    from deorbit.campaign import run_campaign, resume_campaign, summarize, plot_histograms
    run_campaign("scenarios/p1/montecarlo.toml", "out/p1-mc", backend="local")
    resume_campaign("out/p1-mc")            # after an interruption: runs only the missing runs
    summarize("out/p1-mc")                  # dict of statistics
    plot_histograms("out/p1-mc", "out/p1-mc/histograms.png")

The campaign file format is described in ``docs/campaigns.md``. The base scenario's ``kind`` picks the
simulation (runner, input validators, summary statistics) from the kind registry, :mod:`deorbit.sims`.
"""

from .engine import CampaignReport, CampaignWarning, resume_campaign, run_campaign
from .errors import CampaignError
from .paths import ParameterPath
from .physical import check_campaign, check_physical
from .runners import get_runner, get_validators, register_runner, register_validator
from .seeds import run_seed
from .spec import CampaignSpec, load_campaign
from .store import load_results, read_manifest
from .summary import plot_histograms, summarize

__all__ = [
    "CampaignError",
    "CampaignReport",
    "CampaignSpec",
    "CampaignWarning",
    "ParameterPath",
    "check_campaign",
    "check_physical",
    "get_runner",
    "get_validators",
    "load_campaign",
    "load_results",
    "plot_histograms",
    "read_manifest",
    "register_runner",
    "register_validator",
    "resume_campaign",
    "run_campaign",
    "run_seed",
    "summarize",
]
