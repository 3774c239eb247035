"""CZML documents (Cesium) with ``czml3``: a lifetime/compliance prediction (the predicted trajectory and the
re-entry window's ground track, its median point marked) and a P2 run (the guidance's predicted track,
the flown track and the target)."""

from __future__ import annotations

import datetime as _dt
from pathlib import Path
from typing import Any

import numpy as np

RED = [220, 30, 30, 255]
ORANGE = [255, 140, 0, 255]
BLUE = [40, 110, 230, 255]
GREEN = [20, 160, 60, 255]


def _czml():
    import czml3

    return czml3


def _material(rgba: list[int]):
    c = _czml()
    return c.PolylineMaterial(solidColor=c.SolidColorMaterial(color=c.Color(rgba=rgba)))


def _document_packet(name: str, start: _dt.datetime, end: _dt.datetime):
    c = _czml()
    from czml3.types import IntervalValue

    return c.Packet(
        id="document", name=name, version="1.0",
        clock=IntervalValue(start=start, end=end, value=c.Clock(currentTime=start, multiplier=60)),
    )


def _interleave(t_s: np.ndarray, cols: list[np.ndarray]) -> list[float]:
    return np.column_stack([np.asarray(t_s, dtype=float), *cols]).ravel().tolist()


def _ground_line(pid: str, name: str, lon_deg: np.ndarray, lat_deg: np.ndarray, rgba: list[int], width: float):
    c = _czml()
    flat = np.column_stack([lon_deg, lat_deg, np.zeros_like(lat_deg)]).ravel().tolist()
    return c.Packet(
        id=pid, name=name,
        polyline=c.Polyline(positions=c.PositionList(cartographicDegrees=flat), clampToGround=True,
                            width=width, material=_material(rgba)),
    )


def _marker(pid: str, name: str, lat_deg: float, lon_deg: float, rgba: list[int], text: str):
    c = _czml()
    return c.Packet(
        id=pid, name=name, position=c.Position(cartographicDegrees=[float(lon_deg), float(lat_deg), 0.0]),
        point=c.Point(pixelSize=10, color=c.Color(rgba=rgba)), label=c.Label(text=text),
    )


def prediction_czml(name: str, epoch: _dt.datetime, t_s: np.ndarray, r_gcrf_m: np.ndarray, track: Any,
                    median_utc: str | None = None) -> str:
    """The predicted trajectory (inertial positions, time-tagged seconds from ``epoch``) and, with a
    :class:`~deorbit.exchange.groundtrack.WindowTrack`, the re-entry window's ground track (5-95 %) with
    the median point marked."""
    c = _czml()
    from czml3.types import TimeInterval

    t_s = np.asarray(t_s, dtype=float)
    r = np.asarray(r_gcrf_m, dtype=float)
    end = epoch + _dt.timedelta(seconds=float(t_s[-1]))
    if track is not None:
        end = max(end, epoch + _dt.timedelta(days=float(track.end_days)))
    packets = [_document_packet(name, epoch, end)]
    packets.append(c.Packet(
        id="trajectory", name=f"{name}: predicted trajectory (GCRF)",
        availability=TimeInterval(start=epoch, end=epoch + _dt.timedelta(seconds=float(t_s[-1]))),
        position=c.Position(epoch=epoch, referenceFrame="INERTIAL",
                            cartesian=_interleave(t_s, [r[:, 0], r[:, 1], r[:, 2]])),
        path=c.Path(show=True, width=1, leadTime=0, trailTime=6000, material=_material(BLUE)),
        point=c.Point(pixelSize=6, color=c.Color(rgba=BLUE)),
    ))
    if track is not None:
        packets.append(_ground_line("reentry_window", f"{name}: ground track over the 5-95 % re-entry window",
                                    track.lon_deg, track.lat_deg, ORANGE, 2.0))
        k = track.median_index
        packets.append(_marker("reentry_median", f"{name}: median re-entry" + (f" {median_utc}" if median_utc else ""),
                               track.lat_deg[k], track.lon_deg[k], RED, "median re-entry"))
    return c.Document(packets=packets).dumps()


def p2_czml(result_dir: str | Path) -> str:
    """The CZML of a P2 result directory: the flown track (time-tagged, with altitude), the guidance's
    predicted track and the target."""
    from deorbit._input import read_json_object
    from deorbit.errors import InputError

    d = Path(result_dir)
    summary = read_json_object(d / "summary.json", "summary")
    if summary.get("kind") != "p2":
        raise InputError(f"invalid DIR {str(d)!r}: a P2 result directory (kind 'p2'), got {summary.get('kind')!r}")
    try:
        series = _read_series(d)
    except Exception as exc:  # noqa: BLE001 (pyarrow's errors of a damaged table: ArrowInvalid, OSError)
        raise InputError(f"invalid DIR {str(d)!r}: cannot read its timeseries ({type(exc).__name__}: {exc})") from None
    try:
        epoch = _dt.datetime.fromisoformat(str(summary["epoch"]))
    except (KeyError, ValueError):
        raise InputError(
            f"invalid DIR {str(d)!r}: summary.json has no ISO 8601 epoch (got {summary.get('epoch')!r})"
        ) from None
    if epoch.tzinfo is None:
        epoch = epoch.replace(tzinfo=_dt.UTC)
    c = _czml()
    from czml3.types import TimeInterval

    packets = []
    name = str(summary.get("name", "p2"))
    if series is not None:
        t = series["t_s"]
        packets.append(_document_packet(name, epoch, epoch + _dt.timedelta(seconds=float(t[-1]))))
        packets.append(c.Packet(
            id="flown", name=f"{name}: flown track",
            availability=TimeInterval(start=epoch, end=epoch + _dt.timedelta(seconds=float(t[-1]))),
            position=c.Position(epoch=epoch, cartographicDegrees=_interleave(
                t, [series["lon_deg"], series["lat_deg"], 1000.0 * series["altitude_km"]])),
            path=c.Path(show=True, width=2, leadTime=0, trailTime=1e7, material=_material(BLUE)),
            point=c.Point(pixelSize=6, color=c.Color(rgba=BLUE)),
        ))
        if "guidance_lat_deg" in series:
            ok = np.isfinite(series["guidance_lat_deg"]) & np.isfinite(series["guidance_lon_deg"])
            packets.append(_ground_line("guidance", f"{name}: guidance (predicted track)",
                                        series["guidance_lon_deg"][ok], series["guidance_lat_deg"][ok], GREEN, 2.0))
            if "guidance_altitude_km" in series:  # the guidance's object itself, time-tagged as the flown one
                ok &= np.isfinite(series["guidance_altitude_km"])
                tg = t[ok]
                if tg.size >= 2:
                    packets.append(c.Packet(
                        id="guidance_object", name=f"{name}: guidance (predicted position)",
                        availability=TimeInterval(start=epoch + _dt.timedelta(seconds=float(tg[0])),
                                                  end=epoch + _dt.timedelta(seconds=float(tg[-1]))),
                        position=c.Position(epoch=epoch, cartographicDegrees=_interleave(
                            tg, [series["guidance_lon_deg"][ok], series["guidance_lat_deg"][ok],
                                 1000.0 * series["guidance_altitude_km"][ok]])),
                        path=c.Path(show=True, width=1, leadTime=0, trailTime=1e7, material=_material(GREEN)),
                        point=c.Point(pixelSize=5, color=c.Color(rgba=GREEN)),
                    ))
    else:
        packets.append(_document_packet(name, epoch, epoch + _dt.timedelta(hours=1)))
    if summary.get("target_lat_deg") is not None:
        packets.append(_marker("target", f"{name}: target", summary["target_lat_deg"], summary["target_lon_deg"],
                               RED, "target"))
    return c.Document(packets=packets).dumps()


def _read_series(d: Path) -> dict[str, np.ndarray] | None:
    for fname in ("timeseries.parquet", "timeseries.csv"):
        p = d / fname
        if p.is_file():
            if p.suffix == ".parquet":
                import pyarrow.parquet as pq

                table = pq.read_table(p)
            else:
                import pyarrow.csv as pc

                table = pc.read_csv(p)
            cols = {k: np.asarray(table.column(k).to_numpy(), dtype=float) for k in table.column_names
                    if k in ("t_s", "lat_deg", "lon_deg", "altitude_km", "guidance_lat_deg", "guidance_lon_deg",
                             "guidance_altitude_km")}
            return cols if {"t_s", "lat_deg", "lon_deg", "altitude_km"} <= set(cols) else None
    return None


def write_czml(path: str | Path, text: str) -> Path:
    from deorbit._io import atomic_path

    with atomic_path(path) as tmp:
        tmp.write_text(text, encoding="utf-8")
    return Path(path)
