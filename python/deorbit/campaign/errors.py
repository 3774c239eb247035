"""Errors raised by the campaign engine."""

from __future__ import annotations

from deorbit.errors import InputError


class CampaignError(InputError, ValueError):
    """A campaign file, its base scenario or an output directory is unusable.

    The message names the offending item (file, dispersion index and path, run index) and what is allowed.
    """


__all__ = ["CampaignError"]
