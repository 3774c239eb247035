"""Reading a mission's results for its success score (:mod:`deorbit.analysis.score`): P2 run summaries,
``d3_results.json`` records, ``d3_attitude`` and mission run directories. Every value read is checked
(type, finite, range) and named in the message; every file is bounded in size and nesting before use."""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

from deorbit.analysis.score import (
    D3_KEYS,
    D3_RESULTS_FILE,
    OUTCOME_FLAGS,
    OUTCOME_NUMBERS,
    P2_SUMMARY_FILE,
    RPM_LIMIT,
    TRACKING_HIGH_KM,
    TRACKING_LOW_KM,
    MissionOutcome,
)

MAX_RESULT_FILE_BYTES = 16 * 1024 * 1024
"""A results file larger than this is not a run's summary (read no further)."""
MAX_JSON_DEPTH = 64
"""Deeper nesting than this is not a run's summary."""
BOOM_MOVE_TOLERANCE_M = 1e-6
MISSION_KIND = "mission"
MISSION_OUTCOME_KEY = "score_outcome"
"""Where a mission run's summary keeps the outcome it was scored on (the fields of MissionOutcome)."""


def _reject_constant(name: str) -> float:
    raise ValueError(f"{name} is not a number a results file may hold")


def _depth(x: Any) -> int:
    """Nesting depth of parsed JSON, iteratively (a hostile file must not exhaust the stack)."""
    deepest, stack = 0, [(x, 1)]
    while stack:
        node, d = stack.pop()
        deepest = max(deepest, d)
        if isinstance(node, dict):
            stack.extend((v, d + 1) for v in node.values())
        elif isinstance(node, list):
            stack.extend((v, d + 1) for v in node)
    return deepest


def _read_json(path: Path) -> dict[str, Any]:
    from deorbit.errors import InputError

    try:
        with path.open("rb") as f:
            raw = f.read(MAX_RESULT_FILE_BYTES + 1)
    except OSError as exc:
        raise InputError(f"cannot read {path}: {exc.strerror or exc}") from None
    if len(raw) > MAX_RESULT_FILE_BYTES:
        raise InputError(
            f"{path}: larger than {MAX_RESULT_FILE_BYTES // (1024 * 1024)} MiB: not a run's results file"
        )
    try:
        data = json.loads(raw.decode("utf-8"), parse_constant=_reject_constant)
    except RecursionError:
        raise InputError(
            f"{path}: nested deeper than {MAX_JSON_DEPTH} levels: not a run's results file"
        ) from None
    except (UnicodeDecodeError, ValueError) as exc:
        raise InputError(f"cannot read {path}: {exc}") from None
    if not isinstance(data, dict):
        raise InputError(f"{path}: expected a JSON object")
    if _depth(data) > MAX_JSON_DEPTH:
        raise InputError(f"{path}: nested deeper than {MAX_JSON_DEPTH} levels: not a run's results file")
    return data


def _number(data: dict[str, Any], key: str, source: Path | str) -> float | None:
    """``data[key]`` as a finite number >= 0 (every quantity the score reads is one), None if absent."""
    from deorbit.errors import InputError

    value = data.get(key)
    if value is None:
        return None
    if (
        isinstance(value, bool)
        or not isinstance(value, (int, float))
        or not math.isfinite(value)
        or value < 0
    ):
        raise InputError(f"{source}: invalid {key}: must be a finite number >= 0, got {value!r}")
    return float(value)


def _flag_value(data: dict[str, Any], key: str, source: Path | str) -> bool | None:
    """``data[key]`` as true/false (never a number or a string), None if absent."""
    from deorbit.errors import InputError

    value = data.get(key)
    if value is not None and not isinstance(value, bool):
        raise InputError(f"{source}: invalid {key}: must be true or false, got {value!r}")
    return value


def _interval(d3: dict[str, Any], source: Path | str) -> list[float] | None:
    from deorbit.errors import InputError

    window = d3.get("deorbit_interval_days")
    if window is None:
        return None
    ok = (
        isinstance(window, list)
        and len(window) == 2
        and all(
            isinstance(x, (int, float)) and not isinstance(x, bool) and math.isfinite(x) and x >= 0
            for x in window
        )
        and window[0] <= window[1]
    )
    if not ok:
        raise InputError(
            f"{source}: invalid deorbit_interval_days: must be [first_day, last_day], finite days >= 0 with "
            f"first_day <= last_day, got {window!r}"
        )
    return [float(window[0]), float(window[1])]


def outcome_from_results(
    p2_summary: dict[str, Any] | None,
    d3_results: dict[str, Any] | None,
    sources: tuple[str, str] = ("", ""),
) -> MissionOutcome:
    """The outcome of a mission from a P2 run's summary and/or a D3 results record (see ``D3_KEYS``)."""
    from deorbit.errors import InputError

    p2, d3 = p2_summary or {}, d3_results or {}
    src_p2, src_d3 = (Path(s) for s in sources)
    notes: list[str] = []
    if p2_summary is None:
        notes.append("no p2 run summary: the targeting items are scored 0")
    if d3_results is None:
        notes.append(f"no {D3_RESULTS_FILE}: the attitude and measured-C_b items are scored 0")
    unknown = sorted(set(d3) - set(D3_KEYS))
    if unknown:
        raise InputError(f"{src_d3}: unknown key(s) {', '.join(unknown)}; allowed: {', '.join(D3_KEYS)}")
    cb_expected = _number(d3, "cb_expected_m2_kg", src_d3)
    if cb_expected is None:
        cb_expected = _number(p2, "cb_max_m2_kg", src_p2)
    window = _interval(d3, src_d3)
    days = _number(p2, "reentry_days", src_p2)
    deorbited = _flag_value(p2, "deorbited", src_p2)
    in_interval: bool | None = None
    if deorbited is not None:
        in_interval = deorbited
        if window is not None:
            in_interval = deorbited and days is not None and window[0] <= days <= window[1]
        else:
            notes.append("de-orbit interval: taken as the P2 run's horizon (no deorbit_interval_days)")
    detumbled = _flag_value(d3, "detumbled", src_d3)
    rate = _number(d3, "final_rate_rpm", src_d3)
    if detumbled is None and rate is not None:
        detumbled = rate < RPM_LIMIT
    tracking = _number(p2, "max_position_error_km_to_120km", src_p2)
    if tracking is None:
        tracking = _number(p2, "max_position_error_km", src_p2)
    if tracking is None and _number(p2, "tracking_error_km_at_120km", src_p2) is not None:
        tracking = _number(p2, "tracking_error_km_at_120km", src_p2)
        notes.append("tracking error: max_position_error_km absent, the 120 km value used")
    held120: bool | None = None
    held90: bool | None = None
    if p2_summary is not None:
        held120 = _number(p2, "tracking_error_km_at_120km", src_p2) is not None
        held90 = _number(p2, "tracking_error_km_at_90km", src_p2) is not None
    lost = _number(d3, "tracking_lost_altitude_km", src_d3)
    if lost is not None:
        held120, held90 = lost <= TRACKING_HIGH_KM, lost <= TRACKING_LOW_KM
    return MissionOutcome(
        cb_max_m2_kg=_number(d3, "cb_max_achieved_m2_kg", src_d3),
        cb_expected_m2_kg=cb_expected,
        deorbited_in_interval=in_interval,
        detumbled_below_1rpm=detumbled,
        velocity_alignment_error_deg=_number(d3, "velocity_alignment_error_deg", src_d3),
        nadir_error_deg=_number(d3, "nadir_error_deg", src_d3),
        tracking_error_km=tracking,
        target_error_km_at_90km=_number(p2, "miss_target_km_at_90km", src_p2),
        tracking_held_to_120km=held120,
        tracking_held_to_90km=held90,
        notes=tuple(notes),
    )


D3_ATTITUDE_KIND = "d3_attitude"
D3_ATTITUDE_KEYS = ("velocity_alignment_error_deg", "nadir_error_deg")
"""What a d3_attitude run summary gives the score; ``detumbled`` and ``final_rate_rpm`` too, but only from a
run that started tumbling (at or above 1 RPM): a passive run starting slow says nothing about the detumble;
the C_b items only from a run that extended its booms (``initial_/max_mean_boom_length_m``)."""


def _attitude_cb(summary: dict[str, Any], source: Path | str) -> dict[str, float]:
    """The largest C_b a d3_attitude run reached and its full-deployment value, when the run extended its
    booms (a run that starts deployed says nothing about deploying them). C_b is the D3 device's
    (docs/models.md, "D3 drag device": linear in the mean boom length), at the run's boom length."""
    from deorbit import _native

    top = _number(summary, "max_mean_boom_length_m", source)
    start = _number(summary, "initial_mean_boom_length_m", source)
    full = _number(summary, "boom_length_max_m", source)
    if top is None or start is None or full is None or full <= 0 or top <= start + BOOM_MOVE_TOLERANCE_M:
        return {}
    device = {"boom_length_max_m": full}
    return {
        "cb_max_achieved_m2_kg": _native.cb_from_boom_lengths_m2_kg([min(top, full)] * 4, device),
        "cb_expected_m2_kg": _native.cb_from_boom_lengths_m2_kg([full] * 4, device),
    }


def d3_results_from_attitude(summary: dict[str, Any], source: Path | str = "") -> dict[str, Any]:
    """The D3 results keys a ``d3_attitude`` run summary supplies (its non-null values only)."""
    keys = list(D3_ATTITUDE_KEYS)
    initial = _number(summary, "initial_rate_rpm", source)
    if initial is not None and initial >= RPM_LIMIT:
        keys += ["detumbled", "final_rate_rpm"]
    out = {k: summary[k] for k in keys if summary.get(k) is not None}
    out.update(_attitude_cb(summary, source))
    return out


def _mission_outcome(data: dict[str, Any], path: Path) -> MissionOutcome:
    """The outcome a ``deorbit run`` of a mission scenario was scored on (its summary's ``score_outcome``)."""
    from deorbit.errors import InputError

    raw = data.get(MISSION_OUTCOME_KEY)
    if not isinstance(raw, dict):
        raise InputError(
            f"{path}: a mission summary without {MISSION_OUTCOME_KEY} (written by an older version): run the "
            "mission again"
        )
    unknown = sorted(set(raw) - set(OUTCOME_FLAGS) - set(OUTCOME_NUMBERS))
    if unknown:
        raise InputError(f"{path}: unknown {MISSION_OUTCOME_KEY} key(s) {', '.join(unknown)}")
    fields: dict[str, Any] = {k: _number(raw, k, path) for k in OUTCOME_NUMBERS}
    fields.update({k: _flag_value(raw, k, path) for k in OUTCOME_FLAGS})
    return MissionOutcome(**fields, notes=(f"mission run: {path}",))


def _merge(base: MissionOutcome, extra: MissionOutcome, base_src: Path, extra_src: str) -> MissionOutcome:
    """A mission outcome completed by the items other runs give (each item from one place only)."""
    from dataclasses import fields, replace

    from deorbit.errors import InputError

    update = {}
    for f in fields(MissionOutcome):
        if f.name == "notes":
            continue
        value = getattr(extra, f.name)
        if value is None:
            continue
        if getattr(base, f.name) is not None:
            raise InputError(f"{f.name} given twice ({base_src}, {extra_src}): score one mission at a time")
        update[f.name] = value
    return replace(base, **update)


def outcome_from_dirs(dirs: list[str | Path]) -> MissionOutcome:
    """One mission described by result directories: at most one P2 ``summary.json`` (of a p2 run) or one
    mission run directory; the D3 results from a ``d3_results.json`` and/or ``d3_attitude`` run directories
    (detumble, passive), each key from one place only."""
    from deorbit.errors import InputError

    p2: tuple[Path, dict[str, Any]] | None = None
    mission: tuple[Path, MissionOutcome] | None = None
    d3: dict[str, Any] = {}
    d3_from: dict[str, Path] = {}
    d3_sources: list[str] = []
    for d in map(Path, dirs):
        if not d.is_dir():
            raise InputError(f"invalid RESULTS_DIR {d}: not a directory")
        hits = [d / name for name in (P2_SUMMARY_FILE, D3_RESULTS_FILE) if (d / name).is_file()]
        if not hits:
            raise InputError(
                f"invalid RESULTS_DIR {d}: neither {P2_SUMMARY_FILE} nor {D3_RESULTS_FILE} in it"
            )
        for path in hits:
            data = _read_json(path)
            kind = data.get("kind") if path.name == P2_SUMMARY_FILE else None
            if kind == D3_ATTITUDE_KIND:
                part = d3_results_from_attitude(data, path)
            elif kind in ("p2", MISSION_KIND):
                if p2 is not None or mission is not None:
                    first = p2[0] if p2 is not None else mission[0]  # type: ignore[index]
                    raise InputError(f"two p2 or mission runs ({first}, {path}): score one mission at a time")
                if kind == "p2":
                    p2 = (path, data)
                else:
                    mission = (path, _mission_outcome(data, path))
                continue
            elif path.name == P2_SUMMARY_FILE:
                raise InputError(
                    f"{path}: not a p2, {MISSION_KIND} or {D3_ATTITUDE_KIND} run summary (kind {kind!r})"
                )
            else:
                part = data
            for key, value in part.items():
                if key in d3:
                    raise InputError(
                        f"{key} given twice ({d3_from[key]}, {path}): score one mission at a time"
                    )
                d3[key], d3_from[key] = value, path
            d3_sources.append(str(path))
    if mission is not None:
        if not d3_sources:
            return mission[1]
        extra = outcome_from_results(None, d3, sources=("", ", ".join(d3_sources)))
        return _merge(mission[1], extra, mission[0], ", ".join(d3_sources))
    return outcome_from_results(
        None if p2 is None else p2[1],
        d3 if d3_sources else None,
        sources=(str(p2[0]) if p2 else "", ", ".join(d3_sources)),
    )
