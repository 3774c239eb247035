"""CCSDS Re-entry Data Message (CCSDS 508.1-B-1), KVN, from a lifetime or compliance summary.

What goes in: the header (CCSDS_RDM_VERS, CREATION_DATE, ORIGINATOR, MESSAGE_ID), the metadata (OBJECT_NAME,
INTERNATIONAL_DESIGNATOR, CATALOG_NAME / OBJECT_DESIGNATOR when the object comes from a catalogue, CONTROLLED_
REENTRY, CENTER_NAME, TIME_SYSTEM, EPOCH_TZERO = the prediction epoch, the models: GRAVITY_MODEL (J2-J4),
N_BODY_PERTURBATIONS (MOON, SUN where the prediction included them), SOLAR_RAD_PRESSURE (NO), ATMOSPHERIC_MODEL,
SOLAR_FLUX_PREDICTION, REENTRY_UNCERTAINTY_METHOD, DRAG_PARAMETERS_SOURCE), the atmospheric
re-entry parameters (ORBIT_LIFETIME and its 5-95 % window in days from EPOCH_TZERO, REENTRY_ALTITUDE,
NOMINAL_REENTRY_EPOCH = the median, REENTRY_WINDOW_START/END = the 5 % and 95 % epochs,
ORBIT_LIFETIME_CONFIDENCE_LEVEL = 90 %) and the spacecraft's BALLISTIC_COEFF.

Units: the RDM's BALLISTIC_COEFF is m / (C_D A) in kg/m² — the reciprocal of our C_b = C_D A / m. The library
writes values without units; :data:`RDM_UNITS` appends each keyword's unit in brackets, as KVN allows (the
units are those of the standard's tables), so that readers which require them find them.
"""

from __future__ import annotations

import datetime as _dt
import re
from pathlib import Path
from typing import Any

from deorbit.errors import InputError
from deorbit.exchange._ndm import kvn_epoch, ndm

ORIGINATOR = "DEORBIT"
CONFIDENCE_LEVEL_PERCENT = 90.0  # the 5-95 % window
RDM_UNITS = {
    "ORBIT_LIFETIME": "d",
    "ORBIT_LIFETIME_WINDOW_START": "d",
    "ORBIT_LIFETIME_WINDOW_END": "d",
    "REENTRY_ALTITUDE": "km",
    "ORBIT_LIFETIME_CONFIDENCE_LEVEL": "%",
    "BALLISTIC_COEFF": "kg/m**2",
    "WET_MASS": "kg",
    "DRY_MASS": "kg",
    "DRAG_AREA": "m**2",
    "DRAG_PARAMETERS_ALTITUDE": "km",
}
_KVN_LINE = re.compile(r"^(\w+)(\s*=\s*)(\S.*?)\s*$")


def _with_units(text: str) -> str:
    out = []
    for line in text.splitlines():
        m = _KVN_LINE.match(line)
        if m and m.group(1) in RDM_UNITS and "[" not in m.group(3):
            line = f"{line.rstrip()} [{RDM_UNITS[m.group(1)]}]"
        out.append(line)
    return "\n".join(out) + "\n"


def _flux_prediction(mode: str) -> str:
    """SOLAR_FLUX_PREDICTION: how the indices after the epoch were obtained."""
    if mode.startswith("file:"):
        return "PREDICTED (user forecast file)"
    return {"as-of": "PREDICTED (as-of forecast)", "observed": "OBSERVED (hindcast)",
            "constant": "CONSTANT"}.get(mode, "PREDICTED")


def rdm_text(summary: dict[str, Any], *, object_name: str | None = None, message_id: str | None = None,
             creation_date: str | None = None) -> str:
    """The KVN text of the RDM of a lifetime (or compliance) summary (``deorbit.lifetime`` keys)."""
    n = ndm()
    if summary.get("lifetime_days") is None:
        raise InputError(
            "no RDM for a prediction that does not re-enter within the horizon (--max-years): "
            "ORBIT_LIFETIME is mandatory"
        )
    at = kvn_epoch(summary["at_utc"])
    created = creation_date or _dt.datetime.now(_dt.UTC).strftime("%Y-%m-%dT%H:%M:%S")
    obj_id = summary.get("object_id")
    name = object_name or summary.get("object_name") or summary.get("name") or "UNKNOWN"
    header = n.RdmHeader(
        originator=ORIGINATOR, creation_date=created,
        message_id=message_id or f"{ORIGINATOR}-{obj_id or name}-{at[:19]}".replace(" ", "_"),
    )
    catalogued = {"catalog_name": "SATCAT", "object_designator": str(obj_id)} if obj_id else {}
    mode = str(summary.get("space_weather_mode", ""))
    meta = n.RdmMetadata(
        object_name=str(name), international_designator=str(summary.get("international_designator") or "UNKNOWN"),
        epoch_tzero=at, controlled_reentry="NO", center_name="EARTH", time_system="UTC",
        # the lifetime propagators' models (docs/models.md): zonal J2-J4, the Moon and the Sun beyond LEO, no SRP
        gravity_model="J2-J4 (zonal)", atmospheric_model="NRLMSISE-00",
        n_body_perturbations="MOON, SUN" if summary.get("third_bodies") else None,
        solar_rad_pressure="NO",
        solar_flux_prediction=_flux_prediction(mode),
        reentry_uncertainty_method="STOCHASTIC" if summary.get("runs", 1) > 1 else "NONE",
        drag_parameters_source="FIT" if summary.get("fit_sets_used") else "GIVEN",
        comment=[f"deorbit {summary.get('method', '')} propagator; space weather: {summary.get('space_weather', '')}"],
        **catalogued,
    )
    p05, p95 = summary.get("lifetime_days_p05"), summary.get("lifetime_days_p95")
    window = {}
    if p05 is not None and p95 is not None:
        window = {
            "orbit_lifetime_window_start": float(p05), "orbit_lifetime_window_end": float(p95),
            "reentry_window_start": kvn_epoch(summary["reentry_utc_p05"]),
            "reentry_window_end": kvn_epoch(summary["reentry_utc_p95"]),
            "orbit_lifetime_confidence_level": CONFIDENCE_LEVEL_PERCENT,
        }
    arp = n.AtmosphericReentryParameters(
        orbit_lifetime=float(summary["lifetime_days"]), reentry_altitude=float(summary["reentry_altitude_km"]),
        nominal_reentry_epoch=kvn_epoch(summary["reentry_utc"]), **window,
    )
    sc = n.RdmSpacecraftParameters()
    cb = summary.get("ballistic_coefficient_m2_kg")
    if cb:
        sc.ballistic_coeff = 1.0 / float(cb)
    comments = [_assumptions(summary)]
    data = n.RdmData(atmospheric_reentry_parameters=arp, spacecraft_parameters=sc if cb else None,
                     comment=comments)
    msg = n.Rdm(header=header, segment=n.RdmSegment(metadata=meta, data=data))
    problems = msg.validate()
    if problems:
        raise InputError(f"the RDM does not validate: {'; '.join(problems)}")
    return _with_units(msg.to_str("kvn"))


def _assumptions(summary: dict[str, Any]) -> str:
    """The runs and the ballistic and density assumptions, in one comment line (C_b to 4 digits, its 1 sigma to
    2, the density error in %; what a prediction did not sample is left out rather than written as None)."""
    runs = summary.get("runs")
    parts = [f"runs {runs}" + ("; window = 5-95 % of the runs" if runs and runs > 1 else "; no window (one run)")]
    cb, sigma = summary.get("ballistic_coefficient_m2_kg"), summary.get("ballistic_coefficient_sigma_m2_kg")
    if cb:
        parts.append(f"C_b = C_d A / m = {float(cb):.4g} m**2/kg" + (f", 1 sigma {float(sigma):.2g}" if sigma else ""))
    density = summary.get("density_sigma_rel")
    if density is not None:
        parts.append(f"density error 1 sigma {100.0 * float(density):.3g} %")
    return "; ".join(parts)


def write_rdm(path: str | Path, summary: dict[str, Any], **kwargs: Any) -> Path:
    from deorbit._io import atomic_path

    text = rdm_text(summary, **kwargs)
    with atomic_path(path) as tmp:
        tmp.write_text(text, encoding="utf-8")
    return Path(path)
