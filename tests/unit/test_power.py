"""The D3 power analysis: the Table 1 budget, eq 20 per panel against Table 2, the eclipse models, the
battery with load shedding, the `deorbit power` command and its refusals."""

from __future__ import annotations

import json
import math
import tomllib

import numpy as np
import pytest
from conftest import ROOT, run_cli
from deorbit import _native
from deorbit.analysis import power as pw
from deorbit.errors import InputError, ScenarioError

WORST = ROOT / "scenarios" / "d3" / "power_worst.toml"
BEST = ROOT / "scenarios" / "d3" / "power_best.toml"
P_MAX_2U_W = 4.24
P_MAX_1U_W = 2.12
ONE_ORBIT_H = 1.6  # a little more than the 5554 s period: enough for the per-orbit figures


def _scenario(path=WORST, **tables) -> pw.PowerScenario:
    """A shipped scenario with some fields replaced: ``sun={"eclipse": "conical"}`` etc."""
    scn = pw.load_power(path)
    data = scn.model_dump(mode="python")
    data["run"]["duration_h"] = ONE_ORBIT_H
    for table, fields in tables.items():
        data[table].update(fields)
    return pw.PowerScenario.model_validate(data)


@pytest.fixture(scope="module")
def worst():
    """The paper's worst case with the Sun held at beta = 0 (cylindrical shadow)."""
    return pw.analyse(_scenario(sun={"eclipse": "cylindrical", "frozen_at_epoch": True}))["summary"]


# ----------------------------------------------------------------------------------------- Table 1 budget


def test_table1_totals_re_add_from_the_data_file():
    """R29/R31: the components of the budget file add up to the printed totals row."""
    b = pw.load_budget()
    sums = b.sums()
    assert sums == {"mass_g": 2612, "avg_power_mW": 1932, "cost_USD": 67153}
    assert sums == b.totals.model_dump()
    assert len(b.component) == 12


def test_each_load_profile_reproduces_its_table1_average():
    """base + duty x burst gives the printed average (the radio's 333 mW is 250 + 4000 x 30/1440)."""
    for c in pw.load_budget().component:
        assert c.base_mW + c.burst_duty * c.burst_mW == pytest.approx(c.avg_power_mW, abs=0.5), c.name
    t = np.arange(0.0, 86_400.0 * 10, 5.0)  # ten days: the partial last deployer period weighs < 1.3 mW
    total, _ = pw.load_profile_W(pw.load_budget(), t)
    assert total.mean() == pytest.approx(1.932, abs=2e-3)


def test_compiled_budget_is_the_repository_file():
    assert _native.d3_budget_toml() == (ROOT / "data" / "d3" / "budget.toml").read_text()


def test_panel_layout_is_table2s():
    panels = {p.face: p.max_power_W for p in pw.load_budget().panel}
    assert panels == {"+x": 4.24, "+y": 4.24, "+z": 2.12, "-x": 4.24, "-y": 4.24, "-z": 0.0}


# ------------------------------------------------------------------------------- eq 20 against Table 2


def test_x7_zenith_panel_at_beta_zero(worst):
    """X7: the +y (zenith) 2U panel sees the Sun for half an orbit, never in eclipse: 4.24/pi W."""
    assert abs(worst["beta_deg"]) < 1e-6
    assert worst["per_panel"]["+y"]["orbit_average_power_W"] == pytest.approx(P_MAX_2U_W / math.pi, abs=1e-3)
    assert worst["per_panel"]["+y"]["energy_per_orbit_J"] == pytest.approx(7495.0, abs=5.0)


def test_x8_ram_panel_with_cylindrical_shadow(worst):
    """X8: the +z (ram) 1U panel, lit from eclipse exit to the sub-solar point: P_max (1 + cos a)/(2 pi),
    a = asin(R/r) the shadow's half angle: 0.452 W, 2508 J."""
    half_angle = math.asin(pw.R_EARTH_EQ_KM / (pw.R_EARTH_EQ_KM + 400.0))
    expected = P_MAX_1U_W * (1.0 + math.cos(half_angle)) / (2.0 * math.pi)
    assert expected == pytest.approx(0.452, abs=1e-3)
    ram = worst["per_panel"]["+z"]
    assert ram["orbit_average_power_W"] == pytest.approx(expected, abs=1e-3)
    assert ram["energy_per_orbit_J"] == pytest.approx(2508.0, abs=6.0)


def test_eclipse_fraction_and_period(worst):
    """A cylinder of the Earth's radius behind a 400 km orbit at beta = 0: 2 asin(R/r)/(2 pi) = 0.390;
    the period 5553.6 s (X9)."""
    assert worst["eclipse_fraction"] == pytest.approx(0.390, abs=2e-3)
    assert worst["period_s"] == pytest.approx(5553.6, abs=0.1)


# Table 2 (per orbit) and the tolerance we hold each value to. Where the paper's STK run and eq 20 differ
# by more than the rounding, the tolerance is the difference explained in docs/VALIDATION.md ("D3 power").
TABLE2 = {  # face: (paper W, paper J, tolerance W)
    "+x": (0.09, 476.0, 0.10),  # STK's Sun geometry; ours is 0 at beta = 0
    "+y": (1.35, 7484.0, 0.005),
    "+z": (0.46, 2532.0, 0.01),
    "-x": (0.13, 745.0, 0.14),
    "-y": (0.00, 0.0, 0.09),  # nadir panel lit beyond the terminator, above the shadow: ours 0.08 W
    "-z": (0.00, 0.0, 1e-12),  # no cells (D3 deployer face)
}


@pytest.mark.parametrize("face", list(TABLE2))
def test_r32_table2_per_panel(worst, face):
    paper_W, paper_J, tol_W = TABLE2[face]
    ours = worst["per_panel"][face]
    assert ours["orbit_average_power_W"] == pytest.approx(paper_W, abs=tol_W)
    assert ours["energy_per_orbit_J"] == pytest.approx(paper_J, abs=tol_W * 5554.0 + 1.0)


def test_r32_total(worst):
    """2.02 W, 11,237 J: ours 1.88 W (no +-x input at beta = 0, a lit nadir panel)."""
    assert worst["orbit_average_power_W"] == pytest.approx(2.02, abs=0.15)
    assert worst["energy_per_orbit_J"] == pytest.approx(11_237.0, abs=0.15 * 5554.0)
    faces = sum(p["orbit_average_power_W"] for p in worst["per_panel"].values())
    assert worst["orbit_average_power_W"] == pytest.approx(faces, rel=1e-12)


def test_r33_best_case_raan_shifted_90_deg():
    """RAAN + 90 deg: beta = the inclination at the equinox: 3.58 W; 3.83 W (the paper) needs beta near
    60 deg, which the RAAN shift reaches when the Sun's declination is about 9 deg. The paper's date is not
    stated; over the year the best case spans 3.58 (equinox) to 4.36 W (solstice)."""
    best = pw.analyse(_scenario(BEST, sun={"eclipse": "cylindrical"}))["summary"]
    assert best["beta_deg"] == pytest.approx(51.9, abs=0.1)
    assert best["orbit_average_power_W"] == pytest.approx(3.83, abs=0.3)
    solstice = pw.analyse(_scenario(BEST, orbit={"epoch": "2018-06-21T10:07:00Z"}))["summary"]
    assert solstice["beta_deg"] == pytest.approx(67.6, abs=0.3)
    assert best["orbit_average_power_W"] < 3.83 < solstice["orbit_average_power_W"]
    beta60 = pw.analyse(_scenario(BEST, orbit={"epoch": "2018-04-13T00:00:00Z"}))["summary"]
    assert beta60["orbit_average_power_W"] == pytest.approx(3.83, abs=0.05)


def test_conical_and_cylindrical_differ_only_at_the_shadow_edges(worst):
    conical = pw.analyse(_scenario(sun={"eclipse": "conical", "frozen_at_epoch": True}))["summary"]
    d_power = conical["orbit_average_power_W"] - worst["orbit_average_power_W"]
    d_eclipse = conical["eclipse_fraction"] - worst["eclipse_fraction"]
    # two penumbra passages of about 9 s each, half lit: a few thousandths of the orbit, a few mW
    assert 0.0 < abs(d_power) < 0.005
    assert 0.0 < abs(d_eclipse) < 0.003
    assert conical["umbra_fraction"] < conical["eclipse_fraction"] < conical["umbra_fraction"] + 0.004


def test_j2_orbit_agrees_with_the_circular_one(worst):
    j2 = pw.analyse(
        _scenario(orbit={"propagation": "j2"}, sun={"eclipse": "cylindrical", "frozen_at_epoch": True})
    )["summary"]
    assert j2["period_s"] == pytest.approx(worst["period_s"], abs=15.0)
    assert j2["orbit_average_power_W"] == pytest.approx(worst["orbit_average_power_W"], abs=0.03)


def test_gravity_gradient_phase_puts_the_1u_panel_at_zenith():
    gg = pw.analyse(_scenario(attitude={"phase": "gravity_gradient"}, sun={"frozen_at_epoch": True}))
    s = gg["summary"]
    assert s["per_panel"]["+z"]["orbit_average_power_W"] == pytest.approx(P_MAX_1U_W / math.pi, abs=2e-3)
    assert s["per_panel"]["+y"]["orbit_average_power_W"] == pytest.approx(0.452 * 2.0, abs=5e-3)


def test_earth_fixed_velocity_yaws_the_side_panels_into_the_sun(worst):
    ecf = pw.analyse(
        _scenario(
            attitude={"velocity": "earth_fixed"}, sun={"eclipse": "cylindrical", "frozen_at_epoch": True}
        )
    )["summary"]
    for face in ("+x", "-x"):
        assert worst["per_panel"][face]["orbit_average_power_W"] < 1e-6
        assert 0.005 < ecf["per_panel"][face]["orbit_average_power_W"] < 0.05


# ------------------------------------------------------------------------------------------------ battery


def test_battery_charges_drains_and_clips():
    cfg = pw.PowerBatteryCfg(initial_soc=0.9, charge_efficiency=0.8, discharge_efficiency=0.5)
    t = np.arange(0.0, 11.0)
    gen = np.where(t < 5, 10.0, 0.0)
    load = np.full(t.shape, 2.0)
    out = pw.simulate_battery(t, gen, load, np.zeros(t.shape), 100.0, cfg)
    assert out["soc"][0] == 0.9
    assert out["soc"][1] == pytest.approx(0.9 + 8.0 * 0.8 / 100.0)  # surplus 8 W x 0.8
    assert out["soc"][:6].max() == 1.0  # held at full
    assert out["soc"][7] - out["soc"][6] == pytest.approx(-2.0 / 0.5 / 100.0)  # 2 W over 0.5


def test_load_shedding_triggers_below_half_charge():
    """A 2 Wh battery at 60 % with 2 W more load falls below 50 %; from there the sheddable loads (GPS,
    its antenna, downlink and deployer bursts) are off until the charge is back above 60 %."""
    res = pw.analyse(
        _scenario(
            battery={"capacity_Wh": 2.0, "initial_soc": 0.6}, loads={"extra_W": 2.0}, run={"duration_h": 4}
        )
    )
    s, series = res["summary"], res["series"]
    soc, shed = series["soc"], series["shedding"].astype(bool)
    assert s["shed_events"] >= 1 and s["min_soc"] < 0.5
    first = int(np.argmax(shed))
    assert soc[first] < 0.5 and np.all(soc[:first] >= 0.5)
    assert np.all(soc[shed] <= 0.6 + 1e-3)
    assert np.all(shed[soc < 0.5])  # never below 50 % without shedding
    budget = pw.load_budget()
    full, sheddable = pw.load_profile_W(budget, series["t_s"], 1.0, 2.0)
    assert np.allclose(series["load_W"][shed], (full - sheddable)[shed])
    assert np.allclose(series["load_W"][~shed], full[~shed])
    assert sheddable.min() == pytest.approx(0.239)  # GPS 139 mW + patch antenna 100 mW


def test_no_shedding_with_the_paper_budget_over_a_day():
    """R34: the Table 1 load (1.93 W) against the worst case's 1.88 W, with 95 % charge and discharge
    efficiencies, takes about a fifth of the 20 Wh battery in a day (no shedding yet); the longest time
    without generation is the eclipse (36 min), under the paper's hour."""
    s = pw.analyse(_scenario(run={"duration_h": 24.0}))["summary"]
    assert s["margin_W"] < 0.0
    assert s["shed_events"] == 0 and 0.7 < s["final_soc"] < 0.9
    assert 30.0 * 60.0 < s["longest_generation_gap_s"] < 3600.0
    assert s["table1_average_load_W"] == pytest.approx(1.932)


# ------------------------------------------------------------------------------------- the command, input


def test_cli_json_keys_and_files(tmp_path):
    out = tmp_path / "worst"
    p = run_cli("power", str(WORST), "-o", str(out), "--json")
    assert p.returncode == 0, p.stderr
    s = json.loads(p.stdout)
    for key in ("orbit_average_power_W", "energy_per_orbit_J", "eclipse_fraction", "period_s", "per_panel"):
        assert key in s
    assert set(s["per_panel"]) == {"+x", "+y", "+z", "-x", "-y", "-z"}
    for panel in s["per_panel"].values():
        assert {"orbit_average_power_W", "energy_per_orbit_J"} <= set(panel)
    assert json.loads((out / "summary.json").read_text())["period_s"] == s["period_s"]
    csv = (out / "power_timeseries.csv").read_text().splitlines()
    assert csv[0].startswith("t_s,P_+x_W") and len(csv) == 1 + 24 * 120 + 1  # every 30 s over a day
    assert (out / "fig18_power.png").stat().st_size > 10_000


def test_cli_text_output(tmp_path):
    p = run_cli("power", str(BEST), "-o", str(tmp_path / "best"))
    assert p.returncode == 0, p.stderr
    assert "orbit average" in p.stdout and "+z" in p.stdout


@pytest.mark.parametrize(
    ("table", "field", "value"),
    [
        ("panels", "efficiency", -0.2),
        ("battery", "capacity_Wh", 0.0),
        ("battery", "charge_efficiency", 1.5),
        ("sun", "eclipse", "umbra_only"),
        ("attitude", "phase", "tumbling"),
        ("orbit", "altitude_km", -5.0),
        ("run", "step_s", 0.0),
    ],
)
def test_bad_input_names_the_field(tmp_path, table, field, value):
    present = field in tomllib.loads(WORST.read_text()).get(table, {})
    lines, current = [], None
    for line in WORST.read_text().splitlines():
        key = line.split("=")[0].strip()
        if line.startswith("["):
            current = line.strip("[] ")
        if current == table and key == field:
            line = f"{field} = {json.dumps(value)}"
        lines.append(line)
        if line == f"[{table}]" and not present:
            lines.append(f"{field} = {json.dumps(value)}")
    bad = tmp_path / "bad.toml"
    bad.write_text("\n".join(lines) + "\n")
    with pytest.raises(ScenarioError, match=rf"{table}\.{field}"):
        pw.load_power(bad)
    p = run_cli("power", str(bad), "-o", str(tmp_path / "out"))
    assert p.returncode != 0 and f"{table}.{field}" in p.stderr
    assert not (tmp_path / "out").exists()


def test_resume_threshold_below_shedding_threshold_is_refused(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text(WORST.read_text().replace("resume_above_soc = 0.6", "resume_above_soc = 0.4"))
    with pytest.raises(ScenarioError, match=r"battery\.resume_above_soc: must be >= shed_below_soc"):
        pw.load_power(bad)


def test_budget_file_with_a_negative_mass_is_refused(tmp_path):
    text = (ROOT / "data" / "d3" / "budget.toml").read_text().replace("mass_g = 86", "mass_g = -86")
    (tmp_path / "b.toml").write_text(text)
    with pytest.raises(ScenarioError, match="mass_g"):
        pw.load_budget(tmp_path / "b.toml")


def test_native_shadow_refuses_an_unknown_model():
    r = np.array([[7.0e6, 0.0, 0.0]])
    with pytest.raises(InputError, match="model"):
        _native.illuminated_fraction(r, r * 1e5, "umbra_only")
    with pytest.raises(InputError, match="r_gcrf_m"):
        _native.illuminated_fraction(np.array([[1.0e6, 0.0, 0.0]]), r * 1e5, "conical")
