"""Time units shared by the simulation kinds (the core works in seconds)."""

DAY_S = 86_400.0
HOUR_S = 3_600.0

__all__ = ["DAY_S", "HOUR_S"]
