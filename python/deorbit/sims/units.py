"""Time units shared by the simulation kinds (the core works in seconds)."""

DAY_S = 86_400.0
HOUR_S = 3_600.0
YEAR_DAYS = 365.25
"""The Julian year in days (the lifetime horizons)."""

__all__ = ["DAY_S", "HOUR_S", "YEAR_DAYS"]
