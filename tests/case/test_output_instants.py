"""Output intervals share instants: D = m T (dumps on thermo rows), R = k D (restarts on dumps)."""

from __future__ import annotations

import pytest

from tribodem.case import load_case, resolve_case
from tribodem.case.resolve import INT32_MAX


@pytest.mark.parametrize(
    "over",
    [
        [],  # thermo a tenth of the dump interval
        ["run.thermo_interval=0.0013", "run.dump_interval=0.005"],  # 0.005/0.0013 is not whole
        ["run.thermo_interval=0.02", "run.dump_interval=0.005"],  # thermo longer than dumps
        ["run.restart_interval=0.0123", "run.dump_interval=0.005"],
    ],
)
def test_dump_is_a_multiple_of_thermo_and_restart_of_dump(write_case, over):
    res = resolve_case(load_case(write_case(), overrides=over))
    run = res.case.run
    t, d, r = res.thermo_steps, res.dump_steps, res.restart_steps
    assert d % t == 0 and r % d == 0 and 0 < t <= d <= r <= INT32_MAX
    # rounded to the nearest multiple: off by at most half a thermo (or dump) period
    assert abs(d - res.steps(run.dump_interval)) <= t / 2 or d == t
    assert abs(r - res.steps(run.restart_interval)) <= d / 2 or r == d * -(-res.rotate_steps // d)
    # settling checks stay on thermo rows
    assert res.settle_check_steps % t == 0


def test_thermo_interval_rounds_the_dump_interval(write_case):
    over = ["run.timestep=1e-6", "run.force_timestep=true", "run.thermo_interval=3e-4"]
    over += ["run.dump_interval=1e-3", "run.duration=0.01"]
    res = resolve_case(load_case(write_case(), overrides=over))
    assert (res.thermo_steps, res.dump_steps) == (300, 900)  # 1000 steps → 3 × 300
