"""CCSDS Orbit Ephemeris Message (502.0-B), KVN, of a predicted trajectory (GCRF states, km and km/s)."""

from __future__ import annotations

import datetime as _dt
from pathlib import Path

import numpy as np

from deorbit.errors import InputError
from deorbit.exchange._ndm import ndm

KM = 1000.0


def _epoch_text(t: _dt.datetime) -> str:
    return t.astimezone(_dt.UTC).strftime("%Y-%m-%dT%H:%M:%S.%f")[:-3]


def oem_text(epoch_utc: _dt.datetime, t_s: np.ndarray, r_gcrf_m: np.ndarray, v_gcrf_m_s: np.ndarray, *,
             object_name: str, object_id: str, comment: str = "") -> str:
    n = ndm()
    t_s = np.asarray(t_s, dtype=float)
    r, v = np.asarray(r_gcrf_m, dtype=float), np.asarray(v_gcrf_m_s, dtype=float)
    if t_s.size < 2 or r.shape != (t_s.size, 3) or v.shape != (t_s.size, 3):
        raise InputError("an OEM needs at least two states with positions and velocities (N x 3)")
    epochs = [_epoch_text(epoch_utc + _dt.timedelta(seconds=float(s))) for s in t_s]
    states = [
        n.StateVectorAcc(e, *(r[k] / KM), *(v[k] / KM)) for k, e in enumerate(epochs)
    ]
    meta = n.OemMetadata(
        object_name=object_name, object_id=object_id, start_time=epochs[0], stop_time=epochs[-1],
        center_name="EARTH", ref_frame="GCRF", time_system="UTC", interpolation="HERMITE", interpolation_degree=7,
        comment=[comment] if comment else None,
    )
    header = n.OdmHeader(creation_date=_dt.datetime.now(_dt.UTC).strftime("%Y-%m-%dT%H:%M:%S"),
                         originator="DEORBIT")
    msg = n.Oem(header, [n.OemSegment(meta, n.OemData(states))])
    return msg.to_str("kvn")


def write_oem(path: str | Path, *args, **kwargs) -> Path:
    from deorbit._io import atomic_path

    text = oem_text(*args, **kwargs)
    with atomic_path(path) as tmp:
        tmp.write_text(text, encoding="utf-8")
    return Path(path)
