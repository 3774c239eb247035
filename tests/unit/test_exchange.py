"""RDM, OEM and CZML: written by deorbit.exchange, read back by independent readers (the GPL-3.0 ccsds-ndm
package, test-only; json for CZML) and compared with the source figures and arrays."""

from __future__ import annotations

import datetime as dt
import json

import numpy as np
import pytest
from deorbit.exchange import p2_czml, prediction_czml, rdm_text, write_oem, write_rdm
from deorbit.exchange.groundtrack import window_track
from deorbit.orbit import propagate

EPOCH = dt.datetime(2023, 6, 1, tzinfo=dt.UTC)
SUMMARY = {
    "kind": "lifetime", "name": "delfi-pq", "object_id": "51074", "object_name": "DELFI-PQ",
    "at_utc": "2023-06-01T00:00:00.000Z", "reentry_utc": "2024-01-10T06:00:00.000Z",
    "reentry_utc_p05": "2023-12-20T00:00:00.000Z", "reentry_utc_p95": "2024-01-31T12:00:00.000Z",
    "lifetime_days": 223.25, "lifetime_days_p05": 202.0, "lifetime_days_p95": 244.5,
    "ballistic_coefficient_m2_kg": 0.0125, "reentry_altitude_km": 120.0, "runs": 100,
    "space_weather": "as-of 2023-06-01", "space_weather_mode": "as-of", "method": "averaged",
    "fit_sets_used": 40,
}


def _independent_reader():
    io = pytest.importorskip("ccsds_ndm.ndm_io", reason="the test extra's ccsds-ndm (independent NDM reader)")
    return io.NdmIo()


def test_rdm_has_every_mandatory_keyword_read_back_by_the_independent_reader(tmp_path):
    path = write_rdm(tmp_path / "reentry.rdm", SUMMARY, creation_date="2026-12-24T00:00:00")
    text = path.read_text()
    msg = _independent_reader().from_path(str(path))
    assert type(msg).__name__ == "Rdm"
    assert text.startswith("CCSDS_RDM_VERS") and "CCSDS_RDM_VERS       = 1.0" in text
    h = msg.header
    assert h.creation_date == "2026-12-24T00:00:00" and h.originator == "DEORBIT" and h.message_id
    m = msg.body.segment.metadata
    assert m.object_name == "DELFI-PQ" and m.international_designator
    assert m.controlled_reentry.value == "NO" and m.center_name == "EARTH" and m.time_system == "UTC"
    assert m.epoch_tzero == "2023-06-01T00:00:00.000" and m.object_designator == "51074"
    # the models the lifetime propagators use: zonal J2-J4, no SRP, the third bodies only where included
    assert m.gravity_model == "J2-J4 (zonal)" and m.atmospheric_model == "NRLMSISE-00"
    assert m.n_body_perturbations is None and m.solar_rad_pressure == "NO"
    assert "N_BODY_PERTURBATIONS = MOON, SUN" in rdm_text({**SUMMARY, "third_bodies": True})
    # the assumptions' comment: figures rounded, nothing unsampled written as None
    sampled = {**SUMMARY, "ballistic_coefficient_sigma_m2_kg": 0.0032999999999999995, "density_sigma_rel": 0.15}
    line = next(x for x in rdm_text(sampled).splitlines() if x.startswith("COMMENT runs"))
    assert "1 sigma 0.0033;" in line and "density error 1 sigma 15 %" in line and "None" not in line
    assert "None" not in rdm_text({**SUMMARY, "runs": 1})
    a = msg.body.segment.data.atmospheric_reentry_parameters
    assert a.orbit_lifetime.value == pytest.approx(223.25) and a.orbit_lifetime.units.value == "d"
    assert a.reentry_altitude.value == 120.0 and a.reentry_altitude.units.value == "km"
    assert a.nominal_reentry_epoch == "2024-01-10T06:00:00.000"
    assert a.reentry_window_start == "2023-12-20T00:00:00.000" and a.reentry_window_end == "2024-01-31T12:00:00.000"
    assert a.orbit_lifetime_window_start.value == 202.0 and a.orbit_lifetime_window_end.value == 244.5
    assert a.orbit_lifetime_confidence_level.value == 90.0
    sc = msg.body.segment.data.spacecraft_parameters
    assert sc.ballistic_coeff.value == pytest.approx(1.0 / 0.0125)  # kg/m^2 = m / (C_d A)
    # and the writing library reads its own message back
    from ccsds_ndm import ccsds_ndm

    own = ccsds_ndm.Rdm.from_str(text)
    assert own.segment.data.atmospheric_reentry_parameters.orbit_lifetime == pytest.approx(223.25)


def test_rdm_without_window_or_reentry():
    one_run = {**SUMMARY, "lifetime_days_p05": None, "lifetime_days_p95": None, "runs": 1}
    text = rdm_text(one_run)
    assert "REENTRY_WINDOW_START" not in text and "ORBIT_LIFETIME " in text
    assert "REENTRY_UNCERTAINTY_METHOD = NONE" in text
    from deorbit.errors import InputError

    with pytest.raises(InputError, match="ORBIT_LIFETIME is mandatory"):
        rdm_text({**SUMMARY, "lifetime_days": None})


@pytest.fixture(scope="module")
def trajectory():
    r0, v0 = [6778137.0, 0.0, 0.0], [0.0, 4776.0, 5999.0]
    res = propagate("2023-06-01T00:00:00Z", r0, v0, 7200.0, output_step_s=60.0)
    return np.asarray(res["t_s"]), np.asarray(res["r_gcrf_m"]), np.asarray(res["v_gcrf_m_s"])


def test_oem_states_read_back_by_the_independent_reader(tmp_path, trajectory):
    t, r, v = trajectory
    path = write_oem(tmp_path / "p.oem", EPOCH, t, r, v, object_name="SAT", object_id="2023-001A")
    msg = _independent_reader().from_path(str(path))
    seg = msg.body.segment[0]
    assert seg.metadata.ref_frame == "GCRF" and seg.metadata.center_name == "EARTH"
    lines = seg.data.state_vector
    assert len(lines) == t.size
    for k in (0, t.size // 2, t.size - 1):
        sv = lines[k]
        epoch = dt.datetime.fromisoformat(sv.epoch).replace(tzinfo=dt.UTC)
        assert (epoch - EPOCH).total_seconds() == pytest.approx(t[k], abs=1e-3)
        xyz = [sv.x.value, sv.y.value, sv.z.value]
        assert np.allclose(np.array(xyz) * 1e3, r[k], atol=1e-3)  # 1 mm
        assert np.allclose(np.array([sv.x_dot.value, sv.y_dot.value, sv.z_dot.value]) * 1e3, v[k], atol=1e-6)


def test_window_track_geometry(trajectory):
    _t, r, v = trajectory
    days = np.linspace(0.0, 10.0, 101)
    alt = np.full_like(days, 400.0)
    track = window_track(EPOCH, r[0], v[0], days, alt, 2.0, 3.0, 4.0)
    from deorbit import _native

    inc = np.degrees(_native.state_to_elements(list(r[0]), list(v[0]))[2])
    assert track.t_days[0] == pytest.approx(2.0) and track.t_days[-1] == pytest.approx(4.0)
    assert np.max(np.abs(track.lat_deg)) == pytest.approx(min(inc, 180 - inc), abs=0.05)
    assert track.t_days[track.median_index] == pytest.approx(3.0, abs=1e-3)
    assert np.all((track.lon_deg >= -180) & (track.lon_deg < 180))


def test_window_track_reaches_the_95_percent_epoch_past_the_nominal_reentry(trajectory):
    """The longest runs re-enter after the nominal decay curve ends: the track must go on to the 95 % epoch
    (it used to stop at the nominal re-entry, drawing the 95 % point at the median's place)."""
    _t, r, v = trajectory
    days = np.linspace(0.0, 3.5, 36)  # the nominal re-enters at 3.5 days
    alt = np.linspace(400.0, 120.0, 36)
    track = window_track(EPOCH, r[0], v[0], days, alt, 3.0, 3.4, 4.0)
    assert track.end_days == pytest.approx(4.0) and track.t_days[-1] == pytest.approx(4.0)
    late = track.t_days > 3.5
    assert late.sum() > 10
    # the object keeps moving along its orbit there (not parked at the last point of the curve)
    assert np.ptp(track.lat_deg[late]) > 10.0
    full = window_track(EPOCH, r[0], v[0], np.append(days, 4.0), np.append(alt, 120.0), 3.0, 3.4, 4.0)
    assert np.allclose(track.lat_deg, full.lat_deg) and np.allclose(track.lon_deg, full.lon_deg)


def test_prediction_czml_times_and_positions_match_the_source(trajectory):
    t, r, v = trajectory
    days = np.linspace(0.0, 10.0, 101)
    track = window_track(EPOCH, r[0], v[0], days, np.linspace(400.0, 120.0, 101), 6.0, 7.0, 8.0)
    doc = json.loads(prediction_czml("sat", EPOCH, t, r, track, "2023-06-08T00:00:00Z"))
    by_id = {p["id"]: p for p in doc}
    assert by_id["document"]["version"] == "1.0"
    pos = by_id["trajectory"]["position"]
    assert pos["referenceFrame"] == "INERTIAL" and pos["epoch"].startswith("2023-06-01T00:00:00")
    flat = np.array(pos["cartesian"]).reshape(-1, 4)
    assert np.array_equal(flat[:, 0], t) and np.array_equal(flat[:, 1:], r)
    line = np.array(by_id["reentry_window"]["polyline"]["positions"]["cartographicDegrees"]).reshape(-1, 3)
    assert np.array_equal(line[:, 0], track.lon_deg) and np.array_equal(line[:, 1], track.lat_deg)
    mark = by_id["reentry_median"]["position"]["cartographicDegrees"]
    assert mark[:2] == [track.lon_deg[track.median_index], track.lat_deg[track.median_index]]
    start, end = by_id["document"]["clock"]["interval"].split("/")
    assert start.startswith("2023-06-01T00:00:00") and end.startswith("2023-06-09T00:00:00")


def test_p2_czml_of_a_result_directory(tmp_path):
    t = np.arange(0.0, 600.0, 60.0)
    cols = {"t_s": t, "lat_deg": np.linspace(10, 20, t.size), "lon_deg": np.linspace(100, 110, t.size),
            "altitude_km": np.linspace(200, 100, t.size), "guidance_lat_deg": np.linspace(11, 21, t.size),
            "guidance_lon_deg": np.linspace(101, 111, t.size), "guidance_altitude_km": np.linspace(201, 99, t.size)}
    cols["guidance_lat_deg"][0] = np.nan  # no guidance at that sample: left out of its track
    import pyarrow as pa
    import pyarrow.parquet as pq

    pq.write_table(pa.table(cols), tmp_path / "timeseries.parquet")
    (tmp_path / "summary.json").write_text(json.dumps({
        "kind": "p2", "name": "t", "epoch": "2020-01-01T00:00:00Z", "target_lat_deg": 20.5, "target_lon_deg": 110.5,
    }))
    by_id = {p["id"]: p for p in json.loads(p2_czml(tmp_path))}
    flown = np.array(by_id["flown"]["position"]["cartographicDegrees"]).reshape(-1, 4)
    assert np.array_equal(flown[:, 0], t) and np.array_equal(flown[:, 1], cols["lon_deg"])
    assert np.array_equal(flown[:, 2], cols["lat_deg"]) and np.allclose(flown[:, 3], 1e3 * cols["altitude_km"])
    g = np.array(by_id["guidance"]["polyline"]["positions"]["cartographicDegrees"]).reshape(-1, 3)
    assert np.array_equal(g[:, 1], cols["guidance_lat_deg"][1:])
    go = np.array(by_id["guidance_object"]["position"]["cartographicDegrees"]).reshape(-1, 4)
    assert np.array_equal(go[:, 0], t[1:]) and np.array_equal(go[:, 1], cols["guidance_lon_deg"][1:])
    assert np.array_equal(go[:, 2], cols["guidance_lat_deg"][1:])
    assert np.allclose(go[:, 3], 1e3 * cols["guidance_altitude_km"][1:])
    assert by_id["guidance_object"]["position"]["epoch"].startswith("2020-01-01T00:00:00")
    assert by_id["target"]["position"]["cartographicDegrees"][:2] == [110.5, 20.5]


def test_czml_command_writes_the_p2_file_and_refuses_other_kinds(tmp_path):
    from conftest import run_cli

    test_p2_czml_of_a_result_directory(tmp_path)
    p = run_cli("czml", str(tmp_path), "-o", str(tmp_path / "x.czml"))
    assert p.returncode == 0, p.stderr
    assert {d["id"] for d in json.loads((tmp_path / "x.czml").read_text())} >= {"flown", "guidance", "target"}
    (tmp_path / "summary.json").write_text(json.dumps({"kind": "orbit", "epoch": "2020-01-01T00:00:00Z"}))
    p = run_cli("czml", str(tmp_path))
    assert p.returncode == 2 and "a P2 result directory" in p.stderr and not (tmp_path / "p2.czml").exists()
