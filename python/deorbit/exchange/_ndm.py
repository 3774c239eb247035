"""The ccsds-ndm-py extension module, with a clear error where it is missing."""

from __future__ import annotations

from typing import Any

from deorbit.errors import InputError


def ndm() -> Any:
    try:
        from ccsds_ndm import ccsds_ndm  # the Rust extension of ccsds-ndm-py (MPL-2.0)
    except ImportError:
        raise InputError(
            "writing CCSDS messages needs the ccsds-ndm-py package (pip install ccsds-ndm-py)"
        ) from None
    return ccsds_ndm


def kvn_epoch(text: str) -> str:
    """``2024-01-01T12:00:00.000Z`` -> ``2024-01-01T12:00:00.000`` (NDM epochs carry no zone letter; the
    time system is named in the metadata)."""
    return text.removesuffix("Z")
