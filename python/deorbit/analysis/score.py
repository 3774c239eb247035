"""Mission success score of the D3 CubeSat (D3 paper §8.2, Fig 22).

Four objectives, 100 % in all:

* the D3 changes the drag area (30 %): the largest ballistic coefficient reached matches the full-deployment
  expectation (25 %); the spacecraft de-orbits within the specified interval (5 %);
* the D3 detumbles and stabilises the attitude (20 %): below 1 RPM with the D3 torquers alone (5 %, see
  below); velocity vector within 15 deg (13 %); gravity-gradient nadir within 15 deg (2 %);
* rendezvous with a fictitious satellite (20 %): floor((210 km - e_track) / 10 km) %, between 0 and 20;
* de-orbit near the target at 90 km (30 %): floor((1900 km - e_target) / 20 km) %, between 0 and 30, less
  5 % when the tracking did not reach 120 km and 5 % more when it did not reach 90 km (the 90 km point then
  estimated by simulation), never below 0.

The attitude items read 3 + 13 + 2 = 18 % in the figure while the objective carries 20 %, and both worked
examples of the paper (60 % and 95 %) need the full 20 %; so "< 1 RPM" is taken as 5 % here
(``RPM_WEIGHT_PCT``). ``rpm_weight_pct = RPM_WEIGHT_AS_PRINTED_PCT`` scores it as printed (total at most 98 %).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

from deorbit import _native

_CORE = _native.mission_score_constants()
"""The weights and thresholds, the core's (`sim::mission::score`): the score's numbers are computed there."""
CB_WEIGHT_PCT = _CORE["CB_WEIGHT_PCT"]
INTERVAL_WEIGHT_PCT = _CORE["INTERVAL_WEIGHT_PCT"]
RPM_WEIGHT_PCT = _CORE["RPM_WEIGHT_PCT"]
RPM_WEIGHT_AS_PRINTED_PCT = _CORE["RPM_WEIGHT_AS_PRINTED_PCT"]
VELOCITY_WEIGHT_PCT = _CORE["VELOCITY_WEIGHT_PCT"]
NADIR_WEIGHT_PCT = _CORE["NADIR_WEIGHT_PCT"]
ALIGNMENT_LIMIT_DEG = _CORE["ALIGNMENT_LIMIT_DEG"]
RDV_START_KM = _CORE["RDV_START_KM"]
RDV_STEP_KM = _CORE["RDV_STEP_KM"]
RDV_MAX_PCT = _CORE["RDV_MAX_PCT"]
TGT_START_KM = _CORE["TGT_START_KM"]
TGT_STEP_KM = _CORE["TGT_STEP_KM"]
TGT_MAX_PCT = _CORE["TGT_MAX_PCT"]
TRACKING_PENALTY_PCT = _CORE["TRACKING_PENALTY_PCT"]
CB_TOLERANCE_FRACTION = _CORE["CB_TOLERANCE_FRACTION"]
"""How close the largest C_b reached must be to the full-deployment value to count as "corresponds"."""
RPM_LIMIT = 1.0
TRACKING_HIGH_KM = 120.0
TRACKING_LOW_KM = 90.0
"""The altitudes down to which the tracking must hold for the target objective's full credit."""

P2_SUMMARY_FILE = "summary.json"
D3_RESULTS_FILE = "d3_results.json"
D3_KEYS = (
    "cb_max_achieved_m2_kg",
    "cb_expected_m2_kg",
    "deorbit_interval_days",
    "detumbled",
    "final_rate_rpm",
    "velocity_alignment_error_deg",
    "nadir_error_deg",
    "tracking_lost_altitude_km",
)
"""The keys read from a D3 results file (each optional)."""


@dataclass(frozen=True)
class MissionOutcome:
    """What a mission achieved; None = not known (the item scores 0, with a note)."""

    cb_max_m2_kg: float | None = None
    cb_expected_m2_kg: float | None = None
    deorbited_in_interval: bool | None = None
    detumbled_below_1rpm: bool | None = None
    velocity_alignment_error_deg: float | None = None
    nadir_error_deg: float | None = None
    tracking_error_km: float | None = None
    target_error_km_at_90km: float | None = None
    tracking_held_to_120km: bool | None = None
    tracking_held_to_90km: bool | None = None
    notes: tuple[str, ...] = field(default=())


OUTCOME_FLAGS = (
    "deorbited_in_interval",
    "detumbled_below_1rpm",
    "tracking_held_to_120km",
    "tracking_held_to_90km",
)
OUTCOME_NUMBERS = (
    "cb_max_m2_kg",
    "cb_expected_m2_kg",
    "velocity_alignment_error_deg",
    "nadir_error_deg",
    "tracking_error_km",
    "target_error_km_at_90km",
)


def _check(outcome: MissionOutcome) -> None:
    """The flags' types (a Python concern); the numbers are checked by the core."""
    from deorbit.errors import InputError

    for name in OUTCOME_FLAGS:
        value = getattr(outcome, name)
        if value is not None and not isinstance(value, bool):
            raise InputError(f"invalid {name}: must be true, false or None, got {value!r}")


def _core_score(
    outcome: MissionOutcome, rpm_weight_pct: float, cb_tolerance_fraction: float
) -> dict[str, float]:
    _check(outcome)
    fields = {k: v for k, v in vars(outcome).items() if k != "notes"}
    return _native.mission_score(fields, rpm_weight_pct, cb_tolerance_fraction)


def rendezvous_pct(tracking_error_km: float) -> float:
    """1 % per full 10 km below 210 km, between 0 and 20 % (the core's)."""
    return _core_score(
        MissionOutcome(tracking_error_km=tracking_error_km), RPM_WEIGHT_PCT, CB_TOLERANCE_FRACTION
    )["rendezvous_pct"]


def target_pct(target_error_km: float, held_to_120km: bool, held_to_90km: bool) -> float:
    """1 % per full 20 km below 1900 km (at most 30 %), less 5 % per tracking altitude not reached, >= 0 (the
    core's)."""
    o = MissionOutcome(  # (None for a 120 km not held: each altitude's penalty alone, as the paper's rule)
        target_error_km_at_90km=target_error_km,
        tracking_held_to_120km=True if held_to_120km else None,
        tracking_held_to_90km=held_to_90km,
    )
    return _core_score(o, RPM_WEIGHT_PCT, CB_TOLERANCE_FRACTION)["target_pct"]


def _item(name: str, weight: float, score: float, note: str = "") -> dict[str, Any]:
    return {"item": name, "weight_pct": weight, "score_pct": score, "note": note}


def _flag(name: str, weight: float, value: bool | None, key: str, score: float) -> dict[str, Any]:
    if value is None:
        return _item(name, weight, score, f"not reported ({key}): scored 0")
    return _item(name, weight, score)


def _within(name: str, weight: float, error_deg: float | None, key: str, score: float) -> dict[str, Any]:
    if error_deg is None:
        return _item(name, weight, score, f"not reported ({key}): scored 0")
    return _item(name, weight, score, f"{error_deg:.3g} deg")


def score(
    outcome: MissionOutcome,
    rpm_weight_pct: float = RPM_WEIGHT_PCT,
    cb_tolerance_fraction: float = CB_TOLERANCE_FRACTION,
) -> dict[str, Any]:
    """Each objective's score (items, weights, notes) and the total, in percent: the numbers are the core's
    (`_native.mission_score`), named and annotated here."""
    pct = _core_score(outcome, rpm_weight_pct, cb_tolerance_fraction)
    o = outcome
    if o.cb_max_m2_kg is None or o.cb_expected_m2_kg is None:
        missing = "cb_max_m2_kg" if o.cb_max_m2_kg is None else "cb_expected_m2_kg"
        cb_note = f"not reported ({missing}): scored 0"
    else:
        cb_note = f"{o.cb_max_m2_kg:.4g} vs {o.cb_expected_m2_kg:.4g} m^2/kg (tolerance {cb_tolerance_fraction:.0%})"
    cb = _item("max C_b matches full deployment", CB_WEIGHT_PCT, pct["cb_pct"], cb_note)
    if o.tracking_error_km is None:
        rdv_note = "not reported (tracking_error_km): scored 0"
    else:
        rdv_note = f"{o.tracking_error_km:.4g} km"
    rdv = _item("tracking error below 210 km", RDV_MAX_PCT, pct["rendezvous_pct"], rdv_note)
    if o.target_error_km_at_90km is None:
        tgt_note = "not reported (target_error_km_at_90km): scored 0"
    else:
        held120, held90 = bool(o.tracking_held_to_120km), bool(o.tracking_held_to_90km)
        tgt_note = f"{o.target_error_km_at_90km:.4g} km" + (
            "" if held120 else "; no tracking to 120 km: -5 %"
        )
        tgt_note += "" if held90 else "; no tracking to 90 km: -5 %"
    tgt = _item("target error at 90 km", TGT_MAX_PCT, pct["target_pct"], tgt_note)
    objectives = [
        (
            "D3 can modify the drag area",
            [
                cb,
                _flag(
                    "de-orbit within the interval",
                    INTERVAL_WEIGHT_PCT,
                    o.deorbited_in_interval,
                    "deorbited_in_interval",
                    pct["interval_pct"],
                ),
            ],
        ),
        (
            "D3 detumbles and stabilises the attitude",
            [
                _flag(
                    "below 1 RPM with the D3 torquers",
                    rpm_weight_pct,
                    o.detumbled_below_1rpm,
                    "detumbled_below_1rpm",
                    pct["rpm_pct"],
                ),
                _within(
                    "velocity vector within 15 deg",
                    VELOCITY_WEIGHT_PCT,
                    o.velocity_alignment_error_deg,
                    "velocity_alignment_error_deg",
                    pct["velocity_pct"],
                ),
                _within(
                    "nadir within 15 deg",
                    NADIR_WEIGHT_PCT,
                    o.nadir_error_deg,
                    "nadir_error_deg",
                    pct["nadir_pct"],
                ),
            ],
        ),
        ("rendezvous with a fictitious satellite", [rdv]),
        ("de-orbit within 1300 km of the target", [tgt]),
    ]
    out = []
    for name, items in objectives:
        out.append(
            {
                "objective": name,
                "weight_pct": sum(i["weight_pct"] for i in items),
                "score_pct": sum(i["score_pct"] for i in items),
                "items": items,
            }
        )
    return {"objectives": out, "total_pct": pct["total_pct"], "notes": list(o.notes)}


def format_score(result: dict[str, Any]) -> str:
    """The score as text: one line per item, each objective's sum and the total."""
    lines = []
    for obj in result["objectives"]:
        lines.append(f"{obj['objective']}: {obj['score_pct']:g} / {obj['weight_pct']:g} %")
        for it in obj["items"]:
            note = f"  ({it['note']})" if it["note"] else ""
            lines.append(f"  {it['item']}: {it['score_pct']:g} / {it['weight_pct']:g} %{note}")
    lines += [f"note: {n}" for n in result["notes"]]
    lines.append(f"total: {result['total_pct']:g} %")
    return "\n".join(lines)


_MOVED = frozenset(
    {
        "MAX_RESULT_FILE_BYTES",
        "MAX_JSON_DEPTH",
        "BOOM_MOVE_TOLERANCE_M",
        "MISSION_KIND",
        "MISSION_OUTCOME_KEY",
        "outcome_from_results",
        "D3_ATTITUDE_KIND",
        "D3_ATTITUDE_KEYS",
        "d3_results_from_attitude",
        "outcome_from_dirs",
    }
)
"""Reading results files and directories lives in :mod:`deorbit.analysis.score_inputs`; its public names
are reached from here as before."""


def __getattr__(name: str):
    if name in _MOVED:
        from deorbit.analysis import score_inputs

        return getattr(score_inputs, name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
