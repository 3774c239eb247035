"""The files the field exchanges: CCSDS Re-entry Data Messages (508.1-B-1, KVN), CCSDS Orbit Ephemeris
Messages (502.0-B) and CZML documents for Cesium.

RDM and OEM are built with ``ccsds-ndm-py`` (MPL-2.0; its Rust core imported as ``ccsds_ndm.ccsds_ndm``, the
extension module, because the GPL-3.0 ``ccsds-ndm`` reader that the tests use installs into the same
``ccsds_ndm`` package folder); CZML with ``czml3``.
"""

from __future__ import annotations

from deorbit.exchange.czml import p2_czml, prediction_czml, write_czml
from deorbit.exchange.oem import write_oem
from deorbit.exchange.rdm import RDM_UNITS, rdm_text, write_rdm

__all__ = ["RDM_UNITS", "p2_czml", "prediction_czml", "rdm_text", "write_czml", "write_oem", "write_rdm"]
