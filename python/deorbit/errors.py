"""Exceptions raised by deorbit.

Every error a user can cause is a :class:`DeorbitError`; :class:`InputError` (also a ``ValueError``
in spirit) names the offending field and what is allowed.
"""

from __future__ import annotations

from deorbit._native import DataError, DeorbitError, InputError, IntegrationError


class ScenarioError(InputError):
    """A scenario or campaign file is missing a field, has a mistyped one, or a value out of range."""


__all__ = ["DataError", "DeorbitError", "InputError", "IntegrationError", "ScenarioError"]
