"""`dt = "auto"` for the vehicle-only (rigid track) run: the step comes from the solver's
stability estimate (docs/formats.md, docs/theory/vehicle.md section 4)."""

import re

import pytest

from railrubber import sim

CASE = """
speed_kmh = 70.0
dt = {dt}
duration = 0.2
output_rate = 500.0
{track}
[[line]]
kind = "tangent"
length = 50.0
"""


def test_auto_step_is_a_whole_fraction_of_the_output_interval_below_the_estimate():
    r = sim.run_case(CASE.format(dt='"auto"', track=""))
    dt, est = r.meta["dt"], r.meta["stable_dt"]
    # 0.85 x the estimate at most; the next larger divisor of 2 ms would exceed it
    n = round(2e-3 / dt)
    assert abs(n * dt - 2e-3) < 1e-15 and dt <= 0.85 * est < 2e-3 / (n - 1)
    assert r.meta["output_every"] == n
    assert any(re.match(r"dt = auto: ", note) for note in r.meta["notes"])
    assert r.stop is None and abs(r["t"][-1] - 0.2) < 1e-12


def test_auto_step_is_refused_with_the_flexible_track_and_bad_words_name_the_key():
    with pytest.raises(ValueError, match="dt.*rigid track"):
        sim.run_case(CASE.format(dt='"auto"', track='[track]\nmodel = "flexible"'))
    with pytest.raises(ValueError, match="dt.*fast"):
        sim.run_case(CASE.format(dt='"fast"', track=""))
