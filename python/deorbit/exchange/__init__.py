"""The files the field exchanges: CCSDS Re-entry Data Messages (508.1-B-1, KVN), CCSDS Orbit Ephemeris
Messages (502.0-B) and CZML documents for Cesium.

RDM and OEM are built with ``ccsds-ndm-py`` (MPL-2.0; its Rust core imported as ``ccsds_ndm.ccsds_ndm``, the
extension module, because the GPL-3.0 ``ccsds-ndm`` reader that the tests use installs into the same
``ccsds_ndm`` package folder); CZML with ``czml3``.
"""

from __future__ import annotations

__all__ = ["RDM_UNITS", "p2_czml", "prediction_czml", "rdm_text", "write_czml", "write_oem", "write_rdm"]

_LAZY = {  # loaded on first use: `deorbit.exchange.cli` is imported at every start of the command line
    "p2_czml": "deorbit.exchange.czml",
    "prediction_czml": "deorbit.exchange.czml",
    "write_czml": "deorbit.exchange.czml",
    "write_oem": "deorbit.exchange.oem",
    "RDM_UNITS": "deorbit.exchange.rdm",
    "rdm_text": "deorbit.exchange.rdm",
    "write_rdm": "deorbit.exchange.rdm",
}


def __getattr__(name: str):
    if name in _LAZY:
        import importlib

        return getattr(importlib.import_module(_LAZY[name]), name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
