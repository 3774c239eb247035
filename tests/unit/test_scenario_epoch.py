"""A malformed epoch in any scenario file is refused at its place in the file (section.field), before any work."""

from __future__ import annotations

import re
from pathlib import Path

import pytest
from deorbit.analysis.link import load_link
from deorbit.analysis.power import load_power
from deorbit.errors import InputError
from deorbit.scenario import load_scenario

ROOT = Path(__file__).resolve().parents[2]


@pytest.mark.parametrize(
    ("scenario", "loader", "where"),
    [
        ("scenarios/p2/targeting.toml", load_scenario, "orbit.epoch"),
        ("scenarios/p1/electrospray.toml", load_scenario, "epoch"),
        ("scenarios/d3/power_worst.toml", load_power, "orbit.epoch"),
        ("scenarios/d3/link.toml", load_link, "passes.epoch"),
    ],
)
@pytest.mark.parametrize(("bad", "says"), [("2018-13-45T00:00:00Z", "month"), ("garbage", "ISO")])
def test_bad_epoch_is_named_at_its_place(tmp_path: Path, scenario: str, loader, where: str, bad: str, says: str):
    text = (ROOT / scenario).read_text()
    changed, n = re.subn(r'(?m)^epoch = "[^"]*"', f'epoch = "{bad}"', text, count=1)
    assert n == 1, f"{scenario} has no epoch line"
    path = tmp_path / Path(scenario).name
    path.write_text(changed)
    with pytest.raises(InputError) as err:
        loader(path)
    message = str(err.value)
    assert re.search(rf"(^|[\s:]){re.escape(where)}:", message), message
    assert says in message and bad in message
