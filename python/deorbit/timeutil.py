"""Epoch parsing through the core (one parser for the whole toolkit)."""

from __future__ import annotations

from deorbit import _native


def parse_epoch(text: str) -> str:
    """Validates an ISO UTC epoch; raises InputError naming `epoch` if malformed."""
    # The cheapest core call that parses an epoch: a field query at a fixed valid point.
    _native.check_epoch(text)
    return text
