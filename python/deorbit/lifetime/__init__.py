"""Orbital lifetime and re-entry prediction from tracking data (issue 20).

* :mod:`~deorbit.lifetime.tle`, :mod:`~deorbit.lifetime.omm`: TLE / 3LE and CCSDS OMM histories (SGP4);
* :mod:`~deorbit.lifetime.fit`: the ballistic coefficient fitted to the decay of the mean semi-major axis;
* :mod:`~deorbit.lifetime.job`: one prediction (fit, forecast, propagation, runs) and its files;
* :mod:`~deorbit.lifetime.hindcast`: predictions cut at horizons before a known re-entry, and their errors;
* ``deorbit lifetime`` / ``deorbit hindcast`` (:mod:`~deorbit.lifetime.cli`) and the scenario kind ``lifetime``.

Importing this package is cheap (the command line lists its sub-commands at start-up); the names below load
on first use.
"""

from __future__ import annotations

__all__ = [
    "KIND",
    "ElementSet",
    "FitResult",
    "SpaceWeatherSource",
    "TrackingDataError",
    "TrackingHistory",
    "fit_ballistic_coefficient",
    "hindcast",
    "plot_space_weather",
    "predict_lifetime",
    "read_tracking",
    "space_weather_source",
]

_LAZY = {
    "KIND": "deorbit.lifetime.kind",
    "ElementSet": "deorbit.lifetime.tle",
    "TrackingDataError": "deorbit.lifetime.tle",
    "TrackingHistory": "deorbit.lifetime.tle",
    "read_tracking": "deorbit.lifetime.tle",
    "FitResult": "deorbit.lifetime.fit",
    "fit_ballistic_coefficient": "deorbit.lifetime.fit",
    "predict_lifetime": "deorbit.lifetime.job",
    "hindcast": "deorbit.lifetime.hindcast",
    "SpaceWeatherSource": "deorbit.lifetime.space_weather",
    "plot_space_weather": "deorbit.lifetime.space_weather",
    "space_weather_source": "deorbit.lifetime.space_weather",
}


def __getattr__(name: str) -> object:
    import importlib

    module = _LAZY.get(name)
    if module is None:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    value = getattr(importlib.import_module(module), name)
    globals()[name] = value
    return value
