"""Campaign file validation: everything wrong is refused before any run, with a message naming it."""

from __future__ import annotations

from pathlib import Path

import pytest
from deorbit.campaign import CampaignError, ParameterPath, load_campaign, run_campaign
from test_campaign_support import DISPERSIONS, write_campaign

pytestmark = pytest.mark.usefixtures("dummy_kind")  # campaigns of kind "test_dummy"

REPO = Path(__file__).resolve().parents[2]


def test_valid_campaign_loads(tmp_path):
    spec = load_campaign(write_campaign(tmp_path))
    assert spec.kind == "test_dummy" and spec.runs == 24 and spec.seed == 7
    assert [str(p.path) for p in spec.plan] == [
        "spacecraft.mass_kg",
        "orbit.altitude_km",
        "orbit.inclination_deg",
        "attitude.quaternion",
        "attitude.rate_rad_s",
    ]
    assert [p.length for p in spec.plan] == [None, None, None, 4, 3]


def test_parameter_path_parse_get_set():
    path = ParameterPath.parse("spacecraft.inertia_kg_m2.xx")
    data = {"spacecraft": {"inertia_kg_m2": {"xx": 1.0}}, "list": [{"a": 1}]}
    assert path.get(data) == 1.0
    path.set(data, 2.0)
    assert data["spacecraft"]["inertia_kg_m2"]["xx"] == 2.0
    assert ParameterPath.parse("list.0.a").get(data) == 1
    for bad in ("", "a..b", "a b", "a.[0]"):
        with pytest.raises(ValueError):
            ParameterPath.parse(bad)
    # find: the same walk, a default instead of the error where it does not resolve
    assert ParameterPath.parse("list.0.a").find(data) == 1
    assert ParameterPath.parse("spacecraft.inertia_kg_m2.xx").find(data) == 2.0
    for missing in ("spacecraft.mass_kg", "list.1.a", "list.x", "spacecraft.inertia_kg_m2.xx.y", "nothing"):
        assert ParameterPath.parse(missing).find(data, "absent") == "absent"


@pytest.mark.parametrize(
    ("path", "expected"),
    [
        ("spacecraft.mas_kg", "did you mean 'mass_kg'"),
        ("orbit.inclination_deg.x", "it has no field 'x'"),
        ("attitude.rate_rad_s.5", "not an index"),
        ("nothing.here", "has no field 'nothing'"),
    ],
)
def test_unknown_path_names_the_dispersion(tmp_path, path, expected):
    text = (
        DISPERSIONS
        + f'\n[[dispersion]]\npath = "{path}"\ndistribution = "uniform"\nlow = 0\nhigh = 1\napply = "additive"\n'
    )
    campaign = write_campaign(tmp_path, text)
    with pytest.raises(CampaignError) as info:
        load_campaign(campaign)
    assert f"dispersion[5] '{path}'" in str(info.value)
    assert expected in str(info.value)
    with pytest.raises(CampaignError):
        run_campaign(campaign, tmp_path / "out", backend="serial", progress=False)
    assert not (tmp_path / "out").exists()


@pytest.mark.parametrize(
    ("dispersion", "expected"),
    [
        ('distribution = "uniform"\nlow = 1\nhigh = 0\napply = "additive"', "low < high"),
        ('distribution = "uniform"\nlow = 0\napply = "additive"', "high: Field required"),
        ('distribution = "normal"\nmean = 0\nstd = -1\napply = "additive"', "std > 0"),
        ('distribution = "gamma"\napply = "additive"', "does not match any of the expected tags"),
        ('distribution = "uniform"\nlow = 0\nhigh = 1', "apply is required"),
        ('distribution = "uniform"\nlow = 0\nhigh = 1\napply = "additive"\nstd = 3', "std: Extra inputs"),
        (
            'distribution = "choice"\nvalues = [1, 2]\nweights = [1]\napply = "replace"',
            "2 values but 1 weights",
        ),
        ('distribution = "choice"\nvalues = ["a", "b"]\napply = "additive"', "needs apply = 'replace'"),
        ('distribution = "random_quaternion"\napply = "additive"', "only supports apply = 'replace'"),
        ('distribution = "uniform"\nlow = 0\nhigh = 1\nscale = 0\napply = "additive"', "scale must be"),
    ],
)
def test_bad_distribution_parameters(tmp_path, dispersion, expected):
    campaign = write_campaign(tmp_path, f'[[dispersion]]\npath = "spacecraft.mass_kg"\n{dispersion}\n')
    with pytest.raises(CampaignError) as info:
        load_campaign(campaign)
    message = str(info.value)
    assert "dispersion[0] (path 'spacecraft.mass_kg')" in message
    assert expected in message


@pytest.mark.parametrize(
    ("dispersion", "expected"),
    [
        ('path = "attitude.rate_rad_s"\ndistribution = "random_quaternion"', "needs a 4-number list"),
        (
            (
                'path = "spacecraft.mass_kg"\ndistribution = "uniform"\nlow = 0\nhigh = 1\nper_axis = true\n'
                'apply = "replace"'
            ),
            "per_axis = true needs a list",
        ),
        (
            'path = "spacecraft.inertia_kg_m2"\ndistribution = "uniform"\nlow = 0\nhigh = 1\napply = "replace"',
            "is a table",
        ),
        ('path = "kind"\ndistribution = "choice"\nvalues = ["p1"]\napply = "replace"', "cannot be dispersed"),
    ],
)
def test_dispersion_does_not_fit_its_field(tmp_path, dispersion, expected):
    with pytest.raises(CampaignError, match="dispersion\\[0\\]") as info:
        load_campaign(write_campaign(tmp_path, f"[[dispersion]]\n{dispersion}\n"))
    assert expected in str(info.value)


def test_field_dispersed_twice_is_refused(tmp_path):
    one = '[[dispersion]]\npath = "spacecraft.mass_kg"\ndistribution = "uniform"\nlow = 0\nhigh = 1\napply = "additive"\n'
    with pytest.raises(CampaignError, match="overlaps dispersion\\[0\\]"):
        load_campaign(write_campaign(tmp_path, one + one))


def test_malformed_toml_and_file_errors(tmp_path):
    campaign = write_campaign(tmp_path)
    campaign.write_text('base = "base.toml"\nruns = = 3\n', encoding="utf-8")
    with pytest.raises(CampaignError, match="is not valid TOML"):
        load_campaign(campaign)
    with pytest.raises(CampaignError, match="is not valid TOML"):
        run_campaign(campaign, tmp_path / "out", backend="serial", progress=False)
    assert not (tmp_path / "out").exists()
    (tmp_path / "base.toml").write_text("kind = [", encoding="utf-8")
    campaign.write_text('base = "base.toml"\nruns = 3\nseed = 1\n', encoding="utf-8")
    with pytest.raises(CampaignError, match="base scenario 'base.toml' is not valid TOML"):
        load_campaign(campaign)
    with pytest.raises(CampaignError, match="cannot read campaign file"):
        load_campaign(tmp_path / "missing.toml")
    campaign.write_text('base = "nope.toml"\nruns = 3\nseed = 1\n', encoding="utf-8")
    with pytest.raises(CampaignError, match="cannot read base scenario"):
        load_campaign(campaign)


@pytest.mark.parametrize(
    ("header", "expected"),
    [
        ('base = "base.toml"\nruns = 0\nseed = 1', "runs: Input should be greater than or equal to 1"),
        ('base = "base.toml"\nruns = 3\nseed = -1', "seed: Input should be greater than or equal to 0"),
        ('base = "base.toml"\nruns = 3', "seed: Field required"),
        ('base = "base.toml"\nruns = 3\nseed = 1\nrunz = 4', "runz: Extra inputs are not permitted"),
    ],
)
def test_bad_campaign_header(tmp_path, header, expected):
    campaign = write_campaign(tmp_path)
    campaign.write_text(header + "\n", encoding="utf-8")
    with pytest.raises(CampaignError) as info:
        load_campaign(campaign)
    assert expected in str(info.value)


def test_base_without_kind_and_unknown_kind(tmp_path):
    campaign = write_campaign(tmp_path, kind="no_such_kind")
    with pytest.raises(CampaignError, match="no runner registered for scenario kind 'no_such_kind'"):
        run_campaign(campaign, tmp_path / "out", backend="serial", progress=False)
    assert not (tmp_path / "out").exists()
    (tmp_path / "base.toml").write_text("[spacecraft]\nmass_kg = 1.0\n", encoding="utf-8")
    with pytest.raises(CampaignError, match="top-level string field 'kind'"):
        load_campaign(campaign)


def test_shipped_p1_campaign_expresses_table_2(tmp_path):
    shipped = REPO / "scenarios" / "p1" / "montecarlo.toml"
    campaign = tmp_path / "montecarlo.toml"
    campaign.write_text(shipped.read_text(encoding="utf-8"), encoding="utf-8")
    write_campaign(tmp_path / "scratch", kind="p1")
    (tmp_path / "electrospray.toml").write_text(
        (tmp_path / "scratch" / "base.toml").read_text(encoding="utf-8"), encoding="utf-8"
    )
    spec = load_campaign(campaign)
    assert spec.runs == 1000 and spec.kind == "p1"
    table = {
        str(p.path): (
            p.spec.distribution,
            p.spec.apply,
            getattr(p.spec, "low", None),
            getattr(p.spec, "high", None),
            p.spec.scale,
            p.spec.per_axis,
        )
        for p in spec.plan
    }
    assert table == {
        "spacecraft.mass_kg": ("uniform", "multiplicative", -0.1, 0.1, 1.0, False),
        "spacecraft.inertia_kg_m2.xx": ("uniform", "additive", 0.0, 0.03, 1.0, False),
        "spacecraft.inertia_kg_m2.yy": ("uniform", "multiplicative", -0.1, 0.1, 1.0, False),
        "spacecraft.inertia_kg_m2.zz": ("uniform", "multiplicative", -0.1, 0.1, 1.0, False),
        "spacecraft.inertia_kg_m2.xy": ("uniform", "replace", -0.001, 0.0, 1.0, False),
        "spacecraft.inertia_kg_m2.xz": ("uniform", "replace", -0.001, 0.0, 1.0, False),
        "spacecraft.inertia_kg_m2.yz": ("uniform", "replace", -0.001, 0.0, 1.0, False),
        "orbit.altitude_km": ("uniform", "additive", -0.1, 0.1, 100.0, False),
        "orbit.eccentricity": ("uniform", "multiplicative", -0.1, 0.1, 1.0, False),
        "orbit.inclination_deg": ("uniform", "multiplicative", -0.1, 0.1, 1.0, False),
        "orbit.argp_deg": ("uniform", "multiplicative", -0.1, 0.1, 1.0, False),
        "orbit.raan_deg": ("uniform", "multiplicative", -0.1, 0.1, 1.0, False),
        "orbit.mean_anomaly_deg": ("uniform", "multiplicative", -0.1, 0.1, 1.0, False),
        "attitude.quaternion": ("random_quaternion", "replace", None, None, 1.0, False),
        "attitude.rate_rad_s": ("uniform", "replace", -0.017, 0.017, 1.0, True),
    }
