"""Lifetime and re-entry prediction from tracking data (issue 20)."""

from deorbit.lifetime.space_weather import SpaceWeatherSource, plot_space_weather, space_weather_source

__all__ = ["SpaceWeatherSource", "plot_space_weather", "space_weather_source"]
