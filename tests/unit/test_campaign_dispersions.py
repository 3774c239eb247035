"""Distributions, their application to fields, and run seeds."""

from __future__ import annotations

import math

import numpy as np
import pytest
from deorbit.campaign import load_campaign, run_seed
from deorbit.campaign.dispersions import apply, disperse, random_quaternion, sample, truncated_normal
from deorbit.campaign.spec import Choice, Normal, TruncatedNormal, Uniform
from hypothesis import given, settings
from hypothesis import strategies as st
from test_campaign_support import write_campaign

pytestmark = pytest.mark.usefixtures("dummy_kind")  # campaigns of kind "test_dummy"

finite = st.floats(min_value=-1e6, max_value=1e6, allow_nan=False, allow_infinity=False)
seeds = st.integers(min_value=0, max_value=2**63 - 1)


def _rng(seed: int) -> np.random.Generator:
    return np.random.default_rng(seed)


@settings(max_examples=60, deadline=None)
@given(low=finite, width=st.floats(min_value=1e-6, max_value=1e6), seed=seeds)
def test_uniform_draws_stay_in_range(low, width, seed):
    spec = Uniform(path="a", distribution="uniform", low=low, high=low + width, apply="replace")
    for value in sample(spec, _rng(seed), 50):
        assert spec.low <= value <= spec.high


@settings(max_examples=80, deadline=None)
@given(
    mean=finite,
    std=st.floats(min_value=1e-3, max_value=1e3),
    a=st.floats(-12, 12),
    width=st.floats(1e-3, 20),
    seed=seeds,
)
def test_truncated_normal_draws_stay_in_range(mean, std, a, width, seed):
    low = mean + a * std
    high = low + width * std
    spec = TruncatedNormal(
        path="a", distribution="truncated_normal", mean=mean, std=std, low=low, high=high, apply="replace"
    )
    for value in sample(spec, _rng(seed), 50):
        assert low <= value <= high and math.isfinite(value)


@settings(max_examples=40, deadline=None)
@given(values=st.lists(finite, min_size=1, max_size=6), seed=seeds)
def test_choice_draws_are_among_values(values, seed):
    spec = Choice(path="a", distribution="choice", values=values, apply="replace")
    assert all(v in values for v in sample(spec, _rng(seed), 30))


def test_choice_weights_and_zero_weight():
    spec = Choice(path="a", distribution="choice", values=[1, 2, 3], weights=[0, 1, 3], apply="replace")
    draws = sample(spec, _rng(1), 4000)
    assert 1 not in draws
    assert abs(draws.count(3) / 4000 - 0.75) < 0.03


def test_truncated_normal_matches_its_moments():
    draws = np.array(
        sample(
            TruncatedNormal(
                path="a", distribution="truncated_normal", mean=0, std=1, low=0, high=10, apply="replace"
            ),
            _rng(3),
            20000,
        )
    )
    assert abs(draws.mean() - math.sqrt(2 / math.pi)) < 0.02  # half-normal mean
    far = [truncated_normal(0.0, 1.0, 30.0, 31.0, u) for u in (0.0, 0.5, 0.999)]
    assert all(30.0 <= v <= 31.0 for v in far)


def test_normal_moments():
    draws = np.array(
        sample(Normal(path="a", distribution="normal", mean=2, std=0.5, apply="replace"), _rng(4), 20000)
    )
    assert abs(draws.mean() - 2) < 0.02 and abs(draws.std() - 0.5) < 0.02


def test_application_rules():
    spec = Uniform(path="a", distribution="uniform", low=-1, high=1, apply="additive", scale=100.0)
    assert apply(spec, 900, 0.1) == pytest.approx(910.0)
    spec = Uniform(path="a", distribution="uniform", low=-1, high=1, apply="multiplicative")
    assert apply(spec, 65.0, 0.1) == pytest.approx(71.5)
    spec = Uniform(path="a", distribution="uniform", low=-1, high=1, apply="replace")
    assert apply(spec, 0.01, -0.001) == -0.001


@settings(max_examples=50, deadline=None)
@given(seed=seeds)
def test_random_quaternion_is_unit(seed):
    q = random_quaternion(_rng(seed))
    assert len(q) == 4 and abs(math.fsum(v * v for v in q) - 1.0) < 1e-12


def test_random_quaternion_is_uniform_on_so3():
    rng = _rng(5)
    qs = np.array([random_quaternion(rng) for _ in range(20000)])
    # uniform on S^3: each component has mean 0 and E[q_i^2] = 1/4; the rotation angle θ = 2 acos|w| has
    # density (1 - cos θ)/π, whose mean is π/2 + 2/π
    assert np.all(np.abs(qs.mean(axis=0)) < 0.02)
    assert np.all(np.abs((qs**2).mean(axis=0) - 0.25) < 0.01)
    angle = 2 * np.arccos(np.abs(qs[:, 3]))
    assert abs(angle.mean() - (math.pi / 2 + 2 / math.pi)) < 0.02


def test_run_seed_is_stable_and_distinct():
    assert run_seed(7, 0) == run_seed(7, 0)
    seeds_ = {run_seed(7, i) for i in range(2000)}
    assert len(seeds_) == 2000 and all(0 <= s < 2**63 for s in seeds_)
    assert run_seed(7, 3) != run_seed(8, 3)
    # a contract: seeds stored with results must not change between versions of deorbit. The literals were
    # recorded from the derivation in use (numpy SeedSequence, two 32-bit words, top bit cleared).
    assert run_seed(20190501, 0) == 821393978674666754
    assert run_seed(20190501, 999) == 5068158159922756040
    assert run_seed(7, 3) == 5663826687842732348
    with pytest.raises(ValueError):
        run_seed(-1, 0)


def test_draws_of_a_run_depend_only_on_its_seed(tmp_path):
    spec = load_campaign(write_campaign(tmp_path))
    first = [disperse(spec.base, spec.plan, run_seed(spec.seed, i))[1] for i in range(10)]
    backwards = [disperse(spec.base, spec.plan, run_seed(spec.seed, i))[1] for i in reversed(range(10))]
    assert first == backwards[::-1]
    assert first[0] != first[1]
    # the base scenario is never modified
    assert spec.base["spacecraft"]["mass_kg"] == 3.5 and spec.base["attitude"]["quaternion"] == [0, 0, 0, 1]


def test_p1_table_2_ranges(tmp_path):
    from pathlib import Path

    shipped = Path(__file__).resolve().parents[2] / "scenarios" / "p1" / "montecarlo.toml"
    (tmp_path / "montecarlo.toml").write_text(shipped.read_text(encoding="utf-8"), encoding="utf-8")
    write_campaign(tmp_path / "scratch", kind="p1")
    (tmp_path / "electrospray.toml").write_text(
        (tmp_path / "scratch" / "base.toml").read_text(encoding="utf-8"), encoding="utf-8"
    )
    spec = load_campaign(tmp_path / "montecarlo.toml")
    cols: dict[str, list[float]] = {}
    for i in range(300):
        scenario, inputs = disperse(spec.base, spec.plan, run_seed(spec.seed, i))
        for key, value in inputs.items():
            cols.setdefault(key, []).append(value)
        q = scenario["attitude"]["quaternion"]
        assert abs(sum(v * v for v in q) - 1) < 1e-12
    bounds = {
        "input.spacecraft.mass_kg": (3.15, 3.85),
        "input.spacecraft.inertia_kg_m2.xx": (0.01, 0.04),
        "input.spacecraft.inertia_kg_m2.yy": (0.04554, 0.05566),
        "input.spacecraft.inertia_kg_m2.xy": (-0.001, 0.0),
        "input.orbit.altitude_km": (890.0, 910.0),
        "input.orbit.eccentricity": (0.9e-3, 1.1e-3),
        "input.orbit.inclination_deg": (58.5, 71.5),
        "input.orbit.raan_deg": (40.5, 49.5),
        "input.attitude.rate_rad_s[0]": (-0.017, 0.017),
        "input.attitude.rate_rad_s[2]": (-0.017, 0.017),
    }
    for key, (low, high) in bounds.items():
        values = np.array(cols[key])
        assert values.min() >= low - 1e-12 and values.max() <= high + 1e-12, key
        assert values.max() - values.min() > 0.8 * (high - low), key  # the whole range is used
    rates = np.array([cols[f"input.attitude.rate_rad_s[{k}]"] for k in range(3)])
    assert abs(np.corrcoef(rates)[0, 1]) < 0.2  # per-axis draws are independent
