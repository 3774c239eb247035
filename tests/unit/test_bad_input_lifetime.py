"""The hostile-input sweep of the lifetime, hindcast, compliance, report and czml commands (issue 24, the
reliability promise extended to them), as a table: each input exits 2 with one message naming the flag, the
file and line, or the field, and what is allowed; or is computed (exit 0). Every case runs in-process and
fast (constant space weather, one run, a 0.1-year horizon; no fit of a long history)."""

from __future__ import annotations

import os
import stat

import pytest
from conftest import ROOT
from test_bad_input_cli import run

PQ = ROOT / "data" / "tle" / "delfi-pq_51074.tle"
CONST = ["--space-weather", "constant", "--f107", "150", "--f107a", "150", "--ap", "15"]
BODY = ["--mass-kg", "1", "--area-m2", "0.01", "--cd", "2.2"]
QUICK = ["--runs", "1", "--max-years", "0.1"]
EPOCH = ["--epoch", "2024-01-01T00:00:00Z"]
EL = [*EPOCH, "--elements", "6778", "0", "51.6", "0", "0", "0"]


def _fix(line: str) -> str:
    from deorbit.lifetime.tle import tle_checksum

    line = line[:68].ljust(68)
    return line + str(tle_checksum(line))


@pytest.fixture(scope="module")
def files(tmp_path_factory):
    """Hostile tracking, space-weather and result files (the sweep's fixtures)."""
    d = tmp_path_factory.mktemp("hostile")
    last = PQ.read_text().splitlines()[-60:]
    l1, l2 = last[-2], last[-1]
    (d / "one.tle").write_text(f"{l1}\n{l2}\n")
    (d / "empty.tle").write_text("")
    (d / "binary.tle").write_bytes(bytes(range(256)) * 8)
    with open(d / "huge.tle", "wb") as f:
        f.truncate(65 * 1024 * 1024)  # sparse
    (d / "dir.tle").mkdir()
    (d / "loop1").symlink_to(d / "loop2")
    (d / "loop2").symlink_to(d / "loop1")
    (d / "badsum.tle").write_text(l1[:68] + str((int(l1[68]) + 1) % 10) + "\n" + l2 + "\n")
    (d / "nan_bstar.tle").write_text(_fix(l1[:53] + " nan-0" + l1[59:]) + "\n" + l2 + "\n")
    (d / "nan_mm.tle").write_text(l1 + "\n" + _fix(l2[:52] + "nan        " + l2[63:]) + "\n")
    (d / "neg_incl.tle").write_text(l1 + "\n" + _fix(l2[:8] + "-97.4031" + l2[16:]) + "\n")
    (d / "day999.tle").write_text(_fix(l1[:18] + "24999.49812863" + l1[32:]) + "\n" + l2 + "\n")
    (d / "day0.tle").write_text(_fix(l1[:18] + "24000.00000000" + l1[32:]) + "\n" + l2 + "\n")
    other = [_fix(x.replace("51074", "51075", 1)) for x in last[-2:]]
    (d / "mixed.tle").write_text("\n".join(last[-8:] + other) + "\n")
    sets = []
    for i in range(0, len(last), 2):
        if not sets or sets[-1] != last[i : i + 2]:
            sets.append(last[i : i + 2])
    swapped = [sets[0], sets[2], sets[1], *sets[3:]]  # (a file entirely newest-first is read backwards)
    (d / "out_of_order.tle").write_text("\n".join(line for s in swapped for line in s) + "\n")
    omm = (
        "CCSDS_OMM_VERS = 2.0\nOBJECT_NAME = X\nREF_FRAME = TEME\nTIME_SYSTEM = UTC\nMEAN_ELEMENT_THEORY = SGP4\n"
        "EPOCH = 2024-01-06T11:57:18.313\nMEAN_MOTION = {mm}\nECCENTRICITY = 0.0011803\nINCLINATION = 97.4\n"
        "RA_OF_ASC_NODE = 91.8\nARG_OF_PERICENTER = 282.1\nMEAN_ANOMALY = 77.8\nNORAD_CAT_ID = {norad}\n"
        "BSTAR = 0.00045\n"
    )
    (d / "nan.omm").write_text(omm.format(mm="nan", norad="51074"))
    (d / "norad.omm").write_text(omm.format(mm="16.4", norad="1e300"))
    (d / "incl.omm").write_text(omm.format(mm="16.4", norad="51074").replace("INCLINATION = 97.4", "INCLINATION = 1e300"))
    (d / "sw_bin.txt").write_bytes(bytes(range(128, 256)) * 4)
    (d / "sw_garbage.txt").write_text("hello\nworld\n")
    for name, text in {
        "rep_deep": "[" * 100_000 + "]" * 100_000,
        "rep_list": "[1, 2]",
        "rep_bad": "{nope",
        "rep_ok": '{"kind": "lifetime", "name": "x", "lifetime_days": 3.5}',
        "rep_rules": '{"kind": "compliance", "rules": [{"name": "x", "compliant": "no"}]}',
    }.items():
        (d / name).mkdir()
        (d / name / "summary.json").write_text(text)
    for name, text in {"man_bad": "{nope", "man_list": "[]"}.items():
        (d / name).mkdir()
        (d / name / "manifest.json").write_text(text)
    (d / "not_a_result").mkdir()
    (d / "not_a_result" / "keep.txt").write_text("precious")
    os.mkfifo(d / "fifo")
    return d


# (argv with {F} for the fixture folder and {out} for a fresh output path, words of the one error line)
REFUSED = [
    # tracking files: bounded, binary, empty, a directory, a link loop, bad lines and fields
    (["lifetime", "--tle", "/dev/zero", *QUICK, *CONST], "--tle '/dev/zero' is not a file"),
    (["lifetime", "--tle", "{F}/huge.tle", *QUICK, *CONST], "at most 67,108,864 are read"),
    (["lifetime", "--tle", "{F}/binary.tle", *QUICK, *CONST], "not ASCII/UTF-8 text"),
    (["lifetime", "--tle", "{F}/empty.tle", *QUICK, *CONST], "no element set in the file"),
    (["lifetime", "--tle", "{F}/dir.tle", *QUICK, *CONST], "is not a file"),
    (["lifetime", "--tle", "{F}/loop1", *QUICK, *CONST], "Too many levels of symbolic links"),
    (["lifetime", "--tle", "{F}/badsum.tle", *QUICK, *CONST], "line 1: checksum error"),
    (["lifetime", "--tle", "{F}/nan_bstar.tle", *QUICK, *CONST], "line 1: B* (columns 54-61) is not a number"),
    (["lifetime", "--tle", "{F}/nan_mm.tle", *QUICK, *CONST], "line 2: the mean motion (columns 53-63)"),
    (["lifetime", "--tle", "{F}/neg_incl.tle", *QUICK, *CONST], "line 2: the inclination (columns 9-16)"),
    (["lifetime", "--tle", "{F}/day999.tle", *QUICK, *CONST], "line 1: the epoch's day of the year"),
    (["lifetime", "--tle", "{F}/day0.tle", *QUICK, *CONST], "must be from 1 to 366.99999999"),
    (["lifetime", "--tle", "{F}/mixed.tle", *QUICK, *CONST], "line 9: element set of object 51075"),
    (["lifetime", "--tle", "{F}/out_of_order.tle", *QUICK, *CONST], "sets must be in time order"),
    (["lifetime", "--tle", "{F}/nan.omm", *QUICK, *CONST], "line 7: MEAN_MOTION must be finite"),
    (["lifetime", "--tle", "{F}/norad.omm", *QUICK, *CONST], "line 13: NORAD_CAT_ID must be a whole number"),
    (["lifetime", "--tle", "{F}/incl.omm", *QUICK, *CONST], "line 9: INCLINATION must be from 0 to 180 degrees"),
    (["hindcast", "--tle", "{F}/norad.omm", "--reentry-utc", "2024-01-07", *QUICK, *CONST], "NORAD_CAT_ID"),
    # epochs: garbage, far past or future, before the first set
    (["lifetime", "--tle", "{F}/one.tle", "--at", "garbage", *QUICK, *CONST], "--at must be an ISO 8601 UTC"),
    (["lifetime", "--tle", "{F}/one.tle", "--at", "9999-12-31", *QUICK, *CONST], "--at must be in the years"),
    (["lifetime", "--tle", "{F}/one.tle", "--at", "2023-01-01", *QUICK, *CONST], "no element set at or before"),
    (["lifetime", "--epoch", "1e9", "--elements", "6778", "0", "0", "0", "0", "0", *BODY, *QUICK, *CONST],
     "--epoch must be an ISO 8601 UTC time"),
    (["lifetime", "--epoch", "0001-01-01", "--elements", "6778", "0", "0", "0", "0", "0", *BODY, *QUICK, *CONST],
     "--epoch must be in the years 1957 to 2200"),
    (["hindcast", "--tle", "{F}/one.tle", "--reentry-utc", "x", *QUICK, *CONST], "invalid --reentry-utc"),
    (["hindcast", "--tle", "{F}/one.tle", "--reentry-utc", "9999-01-01", *QUICK, *CONST], "invalid --reentry-utc"),
    (["hindcast", "--tle", "{F}/one.tle", "--reentry-utc", "2020-01-01", *QUICK, *CONST],
     "--reentry-utc 2020-01-01T00:00:00.000Z is not after the first element set"),
    (["compliance", *EL, *BODY, *QUICK, *CONST, "--end-of-mission", "zz"], "--end-of-mission must be an ISO 8601"),
    (["compliance", *EL, *BODY, *QUICK, *CONST, "--end-of-mission", "9999-12-31"], "--end-of-mission must be in"),
    (["compliance", *EL, *BODY, *QUICK, *CONST, "--end-of-mission", "2124-01-01"], "(--end-of-mission"),
    (["compliance", *EL, *BODY, *QUICK, *CONST, "--disposal", "drag-device", "--disposal-epoch", "2124-01-01"],
     "(--disposal-epoch"),
    # counts derived from the user's numbers: bounded before any work
    (["lifetime", *EL, *BODY, "--max-years", "0.1", "--runs", "0", *CONST], "--runs must be >= 1"),
    (["lifetime", *EL, *BODY, "--max-years", "0.1", "--runs", "-1", *CONST], "--runs must be >= 1"),
    (["lifetime", *EL, *BODY, "--max-years", "0.1", "--runs", "1e9", *CONST], "argument --runs: invalid int"),
    (["lifetime", *EL, *BODY, "--max-years", "0.1", "--runs", "1000000000", *CONST], "--runs must be <= 100000"),
    (["lifetime", *EL, *BODY, "--max-years", "0.1", "--runs", "x", *CONST], "argument --runs"),
    (["hindcast", "--tle", "{F}/one.tle", "--reentry-utc", "2024-01-07", "--runs", "0", *CONST], "--runs"),
    (["compliance", *EL, *BODY, "--max-years", "0.1", "--runs", "100001", *CONST], "--runs must be <= 100000"),
    (["lifetime", *EL, *BODY, "--runs", "1", "--max-years", "1e9", *CONST], "--max-years must be <= 200"),
    (["lifetime", *EL, *BODY, "--runs", "1", "--max-years", "0", *CONST], "--max-years must be >="),
    (["lifetime", "--tle", "{F}/one.tle", *QUICK, *CONST, "--fit-span-days", "0.1"],
     "--fit-span-days must be >= 0.5"),
    (["lifetime", "--tle", "{F}/one.tle", *QUICK, *CONST, "--mass-kg", "1", "--area-m2", "1e-300", "--cd", "2.2"],
     "invalid --area-m2: C_d A / m = cd × area_m2 / mass_kg = 2.2e-300 m²/kg is below"),
    *[
        (["hindcast", "--tle", "{F}/one.tle", "--reentry-utc", "2024-01-07", *QUICK, *CONST, "--horizons-days",
          value], words)
        for value, words in [
            ("", "expected numbers of days separated by commas"),
            ("0", "each horizon must be from 0.01 to 36525 days"),
            ("-3", "each horizon must be from 0.01 to 36525 days"),
            ("1e9", "each horizon must be from 0.01 to 36525 days"),
            ("nan", "each horizon must be from 0.01 to 36525 days"),
            ("a,b", "expected numbers of days separated by commas"),
            ("1,", "expected numbers of days separated by commas"),
            ("1,1", "the horizon 1 days is given twice"),
            (",".join(["1"] * 5000), "5000 horizons given; at most 100 are allowed"),
        ]
    ],
    # the orbit (the body's flags: REFUSED below)
    (["lifetime", *EPOCH, "--elements", "6778", "1", "51.6", "0", "0", "0", *BODY, *QUICK, *CONST],
     "--elements E must be < 0.95"),
    (["lifetime", *EPOCH, "--elements", "6000", "0", "51.6", "0", "0", "0", *BODY, *QUICK, *CONST],
     "--elements A_KM must be >="),
    (["lifetime", *EPOCH, "--elements", "6478", "0", "51.6", "0", "0", "0", *BODY, *QUICK, *CONST],
     "invalid --elements A_KM: perigee altitude 99.9 km is not above the re-entry altitude 120 km"),
    (["compliance", *EPOCH, "--elements", "6478", "0", "51.6", "0", "0", "0", *BODY, *QUICK, *CONST],
     "invalid --elements A_KM: perigee altitude"),
    # space weather
    (["lifetime", *EL, *BODY, *QUICK, "--space-weather", "file:{F}/missing.txt"], "No such file or directory"),
    (["lifetime", *EL, *BODY, *QUICK, "--space-weather", "file:/dev/zero"], "larger than the 64 MiB allowed"),
    (["lifetime", *EL, *BODY, *QUICK, "--space-weather", "file:{F}/sw_bin.txt"], "not UTF-8 text"),
    (["lifetime", *EL, *BODY, *QUICK, "--space-weather", "file:{F}/sw_garbage.txt"], "no OBSERVED or PREDICTED"),
    (["lifetime", *EL, *BODY, *QUICK, "--space-weather", "file:{F}"], "it is a directory"),
    (["lifetime", *EL, *BODY, *QUICK, "--space-weather", "constant"], "needs f107, f107a and ap"),
    (["lifetime", *EL, *BODY, *QUICK, "--space-weather", "bogus"], "allowed: 'as-of', 'observed'"),
    # compliance: disposal and solve combinations that cannot be met
    (["compliance", *EL, *BODY, *QUICK, *CONST, "--disposal", "thrust"], "invalid --thrust-days: a thrust"),
    (["compliance", *EL, *BODY, *QUICK, *CONST, "--disposal", "thrust", "--thrust-days", "3650"],
     "the thrust alone brings the perigee down"),
    (["compliance", *EL, *BODY, *QUICK, *CONST, "--disposal", "thrust", "--thruster", "custom",
      "--thrust-days", "1"], "--thruster allowed: electrospray"),
    (["compliance", *EL, *BODY, *QUICK, *CONST, "--thruster", "bogus"], "--thruster allowed"),
    (["compliance", *EL, *BODY, *QUICK, *CONST, "--solve-for", "area"], "invalid --solve-for"),
    (["compliance", *EL, *BODY, *QUICK, *CONST, "--disposal", "thrust", "--solve-for", "area"],
     "invalid --solve-for"),
    (["compliance", *EL, *BODY, *QUICK, *CONST, "--thrust-days", "1"], "invalid --thrust-days: only with"),
    (["compliance", *EL, *BODY, *QUICK, *CONST, "--disposal-epoch", "2024-01-02"],
     "invalid --disposal-epoch: only with a disposal"),
    (["compliance", *EL, *BODY, *QUICK, *CONST, "--disposal", "drag-device", "--device-area-m2", "100"],
     "invalid --device-area-m2 100 (device_area_m2): with it C_d A / m is"),
    (["compliance", *EL, *BODY, *QUICK, *CONST, "--disposal", "drag-device", "--disposal-epoch", "2023-01-01"],
     "before the prediction epoch"),
    (["compliance", *EL, *BODY, "--runs", "1", "--max-years", "0.01", *CONST, "--disposal", "drag-device",
      "--disposal-epoch", "2024-01-05"], "invalid disposal epoch (--disposal-epoch"),
    (["compliance", *EL, *BODY, *QUICK, *CONST, "--oem-days", "0"], "--oem-days must be > 0"),
    # report and czml: what is not a result, damaged files, outputs that must not be replaced
    (["report", "{F}/not_a_result", "-o", "{out}.html"], "no summary.json (a run's result) or manifest.json"),
    (["report", "{F}/dir.tle", "-o", "{out}.html"], "no summary.json"),
    (["report", "{F}/one.tle", "-o", "{out}.html"], "not a directory"),
    (["report", "{F}/loop1", "-o", "{out}.html"], "not a directory"),
    (["report", "{F}/rep_deep", "-o", "{out}.html"], "nested too deeply"),
    (["report", "{F}/rep_list", "-o", "{out}.html"], "expected a JSON object, got a list"),
    (["report", "{F}/rep_bad", "-o", "{out}.html"], "not valid JSON"),
    (["report", "{F}/man_bad", "-o", "{out}.html"], "is damaged: not valid JSON"),
    (["report", "{F}/man_list", "-o", "{out}.html"], "manifest.json"),
    (["report", "{F}/rep_ok", "-o", "{F}/rep_ok/summary.json"], "is the report's own input"),
    (["report", "{F}/rep_ok", "-o", "{F}/not_a_result"], "is a directory; give a file name"),
    (["report", "{F}/rep_ok", "-o", "{F}/fifo"], "is not a regular file (a device, pipe or socket)"),
    (["report", "{F}/rep_ok", "-o", "{F}/loop1"], "is a symbolic link to"),
    (["report", "{F}/rep_ok", "--scenario", "/dev/zero", "-o", "{out}.html"], "larger than the 64 MiB allowed"),
    (["czml", "{F}/rep_bad", "-o", "{out}.czml"], "not valid JSON"),
    (["czml", "{F}/rep_list", "-o", "{out}.czml"], "expected a JSON object"),
    (["czml", "{F}/rep_ok", "-o", "{out}.czml"], "a P2 result directory (kind 'p2')"),
    # -o of the commands
    (["lifetime", *EL, *BODY, *QUICK, *CONST, "-o", "{F}/not_a_result"], "holds no deorbit result (keep.txt)"),
    (["lifetime", *EL, *BODY, *QUICK, *CONST, "-o", "{F}/one.tle"], "is an existing file, not a directory"),
    (["lifetime", *EL, *BODY, *QUICK, *CONST, "-o", "{F}/loop1"], "is a symbolic link to"),
    (["lifetime", *EL, *BODY, *QUICK, *CONST, "-o", ""], "invalid -o/--out: empty"),
    (["compliance", *EL, *BODY, *QUICK, *CONST, "-o", ""], "invalid -o/--out: empty"),
    (["hindcast", "--tle", "{F}/one.tle", "--reentry-utc", "2024-01-07", *QUICK, *CONST, "-o", ""],
     "invalid -o/--out: empty"),
]


def _body(flag: str, value: str) -> list[str]:
    body = {"--mass-kg": "1", "--area-m2": "0.01", "--cd": "2.2", flag: value}
    return [x for k, v in body.items() for x in (k, v)]


REFUSED += [
    (["lifetime", *EL, *_body(flag, value), *QUICK, *CONST], words)
    for flag, value, words in [
        ("--mass-kg", "0", "--mass-kg must be > 0"),
        ("--mass-kg", "-1", "--mass-kg must be > 0"),
        ("--mass-kg", "nan", "argument --mass-kg: must be finite"),
        ("--area-m2", "inf", "argument --area-m2: must be finite"),
        ("--area-m2", "0", "--area-m2 must be > 0"),
        ("--cd", "-1", "--cd must be > 0"),
        ("--cd", "1e300", "--cd must be <= 10"),
    ]
]


def _argv(argv: list[str], files, out) -> list[str]:
    return [a.replace("{F}", str(files)).replace("{out}", str(out)) for a in argv]


@pytest.mark.parametrize("argv,words", REFUSED, ids=lambda x: " ".join(x)[:90] if isinstance(x, list) else None)
def test_refused_with_one_message_naming_what_is_wrong(argv, words, files, tmp_path):
    before = sorted(os.listdir(files))
    rc, out, err = run(_argv(argv, files, tmp_path / "out"))
    lines = [line for line in err.splitlines() if "error" in line]
    assert rc == 2 and out == "" and "Traceback" not in err, (rc, err)
    assert len(lines) == 1 and words in lines[0], err
    assert not (tmp_path / "out").exists() and not list(tmp_path.glob("out.*"))  # nothing half-written
    assert sorted(os.listdir(files)) == before  # no input replaced, no staging left
    assert stat.S_ISFIFO(os.stat(files / "fifo").st_mode)
    assert (files / "rep_ok" / "summary.json").read_text().startswith("{")


COMPUTED = [
    # constant space weather with a tracking history: its table reaches back over the fit window
    (["lifetime", "--tle", "{F}/one.tle", *QUICK, *CONST, "--json"], '"fit_sets_used"'),
    (["hindcast", "--tle", "{F}/one.tle", "--reentry-utc", "2024-01-07", *QUICK, *CONST, "--horizons-days",
      "0.25"], "1 predictions"),
    (["lifetime", *EL, *BODY, *QUICK, *CONST, "--json"], '"lifetime": "beyond 0.1 years'),
    (["lifetime", *EPOCH, "--elements", "42164", "0", "0", "0", "0", "0", *BODY, *QUICK, *CONST, "--json"],
     '"reentered": false'),
    (["compliance", *EL, *BODY, *QUICK, *CONST, "--end-of-mission", "2023-06-01", "--json"], '"rules"'),
    (["report", "{F}/rep_rules", "-o", "{out}.html"], ".html"),
]


@pytest.mark.parametrize("argv,words", COMPUTED, ids=lambda x: " ".join(x)[:90] if isinstance(x, list) else None)
def test_computed(argv, words, files, tmp_path):
    rc, out, err = run(_argv(argv, files, tmp_path / "out"))
    assert rc == 0 and "Traceback" not in err, err
    assert words in out, out[-500:]
    assert "NaN" not in out and "Infinity" not in out


def test_a_rule_verdict_that_is_not_a_boolean_is_not_shown_as_compliant(files, tmp_path):
    rc, _, err = run(["report", str(files / "rep_rules"), "-o", str(tmp_path / "r.html")])
    assert rc == 0, err
    page = (tmp_path / "r.html").read_text()
    assert ">no<" in page and "COMPLIANT" not in page


def test_the_hindcast_api_bounds_its_horizons_and_names_them():
    from deorbit.errors import InputError
    from deorbit.lifetime.hindcast import MAX_HORIZONS, hindcast, parse_horizons

    assert parse_horizons("720, 3,0.5") == [720.0, 3.0, 0.5]
    for bad in ([float("nan")], [1.0, 1.0], list(range(1, MAX_HORIZONS + 2)), "1,2", [True]):
        with pytest.raises(InputError, match="horizons_days"):
            hindcast(str(PQ), "2024-01-07T00:00:00Z", bad)  # (refused before the file is read)


@pytest.mark.parametrize(
    "lines,words",
    [
        (['at = "garbage"'], "at: must be an ISO 8601 UTC time"),
        (['tle = "missing.tle"'], "tle '"),
        (['space_weather = "file:/dev/zero"'], "larger than the 64 MiB allowed"),
        (["max_years = 250.0"], "max_years"),
    ],
)
def test_a_lifetime_scenario_file_names_its_field(lines, words, files, tmp_path):
    fields = {"tle": '"one.tle"', "runs": "1", "max_years": "0.1", "space_weather": '"constant"', "f107": "150.0",
              "f107a": "150.0", "ap": "15.0"}
    for line in lines:
        key, value = (x.strip() for x in line.split("=", 1))
        fields[key] = value
    if fields["space_weather"] != '"constant"':
        for k in ("f107", "f107a", "ap"):
            del fields[k]
    (tmp_path / "one.tle").write_text((files / "one.tle").read_text())
    scenario = tmp_path / "s.toml"
    scenario.write_text('kind = "lifetime"\n' + "".join(f"{k} = {v}\n" for k, v in fields.items()))
    rc, out, err = run(["run", str(scenario), "-o", str(tmp_path / "out"), "--no-plots", "--quiet"])
    assert rc == 2 and out == "" and "Traceback" not in err, err
    assert words in err and len([x for x in err.splitlines() if "error" in x]) == 1, err
    assert not (tmp_path / "out").exists()
