"""Exceptions raised by deorbit.

Every error a user can cause is a :class:`DeorbitError`; :class:`InputError` (also a ``ValueError``
in spirit) names the offending field and what is allowed. An input error of the core carries ``field``
(its path in the core's configuration) and ``reason`` as data, and a :class:`LimitError` also the interval
(``value``, ``lo``, ``hi``, ``lo_open``, ``hi_open``, ``unit``, ``quantity``, ``limit``), so that each kind tells it in the
scenario's names and units (`deorbit.sims.fields`).
"""

from __future__ import annotations

from deorbit._native import DataError, DeorbitError, InputError, IntegrationError, LimitError


class ScenarioError(InputError):
    """A scenario or campaign file is missing a field, has a mistyped one, or a value out of range."""


__all__ = ["DataError", "DeorbitError", "InputError", "IntegrationError", "LimitError", "ScenarioError"]
