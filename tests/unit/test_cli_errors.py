"""Bad input: a clear message naming the field, exit status 2, no traceback, no partial output."""

import json

import pytest
from conftest import ROOT, run_cli

BAD = [
    (
        ["env", "field", "--lat-deg", "91", "--lon-deg", "0", "--alt-km", "400", "--date", "2018-01-01"],
        "lat_deg",
    ),
    (
        ["env", "field", "--lat-deg", "10", "--lon-deg", "0", "--alt-km", "-5", "--date", "2018-01-01"],
        "alt_km",
    ),
    (
        ["env", "field", "--lat-deg", "10", "--lon-deg", "0", "--alt-km", "400", "--date", "2018-02-30"],
        "--date",
    ),
    (
        ["env", "field", "--lat-deg", "10", "--lon-deg", "0", "--alt-km", "400", "--date", "2040-01-01"],
        "epoch",
    ),
    (
        [
            "env",
            "field",
            "--lat-deg",
            "10",
            "--lon-deg",
            "0",
            "--alt-km",
            "400",
            "--date",
            "2018-01-01",
            "--model",
            "igrf99",
        ],
        "model",
    ),
    (
        [
            "env",
            "density",
            "--model",
            "nrlmsise00",
            "--alt-km",
            "-1",
            "--f107",
            "150",
            "--f107a",
            "150",
            "--ap",
            "4",
        ],
        "alt_km",
    ),
    (["env", "density", "--model", "jb2008", "--alt-km", "400"], "model"),
    (["env", "density", "--model", "us76", "--alt-km", "1500"], "alt_km"),
    (
        [
            "propagate",
            "--epoch",
            "yesterday",
            "--elements",
            "6778",
            "0",
            "51.6",
            "0",
            "0",
            "0",
            "--duration-days",
            "1",
        ],
        "epoch",
    ),
    (
        [
            "propagate",
            "--epoch",
            "2018-01-01",
            "--elements",
            "6000",
            "0",
            "51.6",
            "0",
            "0",
            "0",
            "--duration-days",
            "1",
        ],
        "A_KM",
    ),
    (
        [
            "propagate",
            "--epoch",
            "2018-01-01",
            "--elements",
            "6778",
            "0",
            "51.6",
            "0",
            "0",
            "0",
            "--duration-days",
            "1",
            "--atmosphere",
            "nrlmsise00",
            "--mass-kg",
            "0",
            "--area-m2",
            "0.05",
        ],
        "--mass-kg",
    ),
]


@pytest.mark.parametrize("args,field", BAD)
def test_bad_cli_input_names_the_field_and_exits_2(args, field):
    p = run_cli(*args)
    assert p.returncode == 2, (p.stdout, p.stderr)
    assert field in p.stderr, p.stderr
    assert "Traceback" not in p.stderr


def test_scenario_with_mistyped_and_missing_fields(tmp_path):
    bad = (ROOT / "scenarios/orbit/leo_400km_14d.toml").read_text()
    bad = bad.replace("mass_kg = 2.6", "mas_kg = 2.6")
    f = tmp_path / "bad.toml"
    f.write_text(bad)
    out = tmp_path / "out"
    p = run_cli("run", str(f), "-o", str(out))
    assert p.returncode == 2
    assert "spacecraft.mas_kg" in p.stderr and "unknown field" in p.stderr
    assert "spacecraft.mass_kg" in p.stderr and "missing" in p.stderr
    assert "Traceback" not in p.stderr
    assert not out.exists() or not any(out.iterdir())


def test_scenario_value_out_of_range(tmp_path):
    text = (
        (ROOT / "scenarios/orbit/leo_400km_14d.toml")
        .read_text()
        .replace("inclination_deg = 51.6", "inclination_deg = 200")
    )
    f = tmp_path / "bad.toml"
    f.write_text(text)
    p = run_cli("run", str(f), "-o", str(tmp_path / "o"))
    assert p.returncode == 2
    assert "orbit.inclination_deg" in p.stderr and "180" in p.stderr


def test_not_toml(tmp_path):
    f = tmp_path / "x.toml"
    f.write_text("kind = [unclosed\n")
    p = run_cli("run", str(f), "-o", str(tmp_path / "o"))
    assert p.returncode == 2 and "TOML" in p.stderr and "Traceback" not in p.stderr


def test_unknown_scenario_kind(tmp_path):
    f = tmp_path / "x.toml"
    f.write_text('kind = "p7"\n')
    p = run_cli("run", str(f), "-o", str(tmp_path / "o"))
    assert p.returncode == 2 and "kind" in p.stderr and "p1" in p.stderr


def test_env_field_json_keys():
    p = run_cli(
        "env",
        "field",
        "--lat-deg",
        "45",
        "--lon-deg",
        "10",
        "--alt-km",
        "400",
        "--date",
        "2018-01-01",
        "--json",
    )
    assert p.returncode == 0, p.stderr
    d = json.loads(p.stdout)
    assert set(d) >= {"north_nT", "east_nT", "down_nT", "total_nT"}
    assert 20000 < d["total_nT"] < 60000
    assert d["down_nT"] > 0  # northern hemisphere: field points down


ELEMENTS = ["propagate", "--epoch", "2018-01-01", "--elements", "6778", "0", "51.6", "0", "0", "0"]
CARTESIAN = ["propagate", "--epoch", "2018-01-01", "--r-gcrf-m"]
MORE_BAD = [  # (argv, words that must be in the one error line)
    ([*ELEMENTS, "--duration-days", "nan"], "--duration-days: must be finite"),
    ([*ELEMENTS, "--duration-days", "-1"], "--duration-days must be > 0 days, got -1"),
    ([*ELEMENTS, "--duration-days", "1", "--step-s", "1e-6"], "--step-s"),
    ([*ELEMENTS, "--duration-days", "1", "--stop-altitude-km", "500"], "not below the start altitude"),
    ([*ELEMENTS, "--duration-days", "1", "--f107", "100"], "--f107a and --ap"),
    ([*ELEMENTS, "--duration-days", "1", "--cd", "inf"], "--cd: must be finite"),
    ([*ELEMENTS, "--duration-days", "1", "--mass-kg", "1e-9", "--area-m2", "1"], "too light"),
    (
        [*CARTESIAN, "6400000", "0", "0", "--v-gcrf-m-s", "0", "7500", "0", "--duration-days", "1"],
        "--r-gcrf-m",
    ),
    (
        [*CARTESIAN, "7000000", "0", "0", "--v-gcrf-m-s", "0", "20000", "0", "--duration-days", "1"],
        "escape speed",
    ),
    (["run", "scenarios/p1/electrospray.toml", "-o", "/proc/x", "--duration-days", "5000"], "3650 days"),
    (["floquet", "scenarios/p1/electrospray.toml", "--wx-max-deg-s", "1e6"], "--wx-max-deg-s"),
    (["floquet", "scenarios/orbit/leo_400km_14d.toml"], "floquet needs a p1 scenario"),
]


@pytest.mark.parametrize("args,words", MORE_BAD)
def test_more_bad_cli_input_one_line_exit_2(args, words):
    p = run_cli(*args)
    assert p.returncode == 2, (p.stdout, p.stderr)
    lines = [line for line in p.stderr.splitlines() if "error" in line]
    assert len(lines) == 1 and words in lines[0], p.stderr
    assert "Traceback" not in p.stderr and p.stdout == ""


SCENARIO_EDITS = [  # (scenario, old text, new text, field, words)
    ("orbit/leo_400km_14d.toml", "mass_kg = 2.6", "mass_kg = true", "spacecraft.mass_kg", "must be a number"),
    ("orbit/leo_400km_14d.toml", "mass_kg = 2.6", 'mass_kg = "2.6"', "spacecraft.mass_kg", "must be a number"),
    ("orbit/leo_400km_14d.toml", "mass_kg = 2.6", "mass_kg = nan", "spacecraft.mass_kg", "must be finite"),
    ("orbit/leo_400km_14d.toml", "sample_interval_s = 60.0", "sample_interval_s = 1e-6", "output.sample_interval_s",
     "rows"),
    ("p1/electrospray.toml", "duration_days = 20.0", "duration_days = 5000.0", "simulation.duration_days",
     "<= 3650 days"),
    ("p1/electrospray.toml", "[sensors]", "[sensors]\nmagnetometer_bias_nT = [0, 1e9, 0]",
     "sensors.magnetometer_bias_nT", "nT"),
]  # fmt: skip


@pytest.mark.parametrize("name,old,new,field,words", SCENARIO_EDITS)
def test_scenario_values_in_the_files_words(tmp_path, name, old, new, field, words):
    text = (ROOT / "scenarios" / name).read_text()
    if old not in text:  # (a section the shipped file does not have)
        text += f"\n{new}\n"
    else:
        text = text.replace(old, new)
    f = tmp_path / "s.toml"
    f.write_text(text)
    out = tmp_path / "o"
    p = run_cli("run", str(f), "-o", str(out))
    assert p.returncode == 2, p.stderr
    assert field in p.stderr and words in p.stderr, p.stderr
    assert "Traceback" not in p.stderr and not out.exists()


def test_floquet_on_a_cartesian_p1_orbit(tmp_path):
    f = tmp_path / "c.toml"
    f.write_text(
        'kind = "p1"\n[orbit]\nr_gcrf_m = [7000000.0, 0.0, 0.0]\nv_gcrf_m_s = [0.0, 5000.0, 5000.0]\n'
    )
    p = run_cli("floquet", str(f), "--wx-step-deg-s", "5", "--json")
    assert p.returncode == 0, p.stderr
    summary = json.loads(p.stdout)
    assert summary["period_s"] > 0 and len(summary["wx_deg_s"]) == 5
