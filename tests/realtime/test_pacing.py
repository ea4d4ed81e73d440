"""The pacer's bookkeeping on a fake clock (no real time involved): absolute deadlines, lateness, compute, overruns
and the two overrun policies."""

from __future__ import annotations

import pytest

from mobilecosim.errors import InputError
from mobilecosim.realtime import pacing

READS_NS = 10  # bound of the clock readings of one frame on FakeClock [ns] (measured 2-4)


class FakeClock:
    """time.monotonic_ns / time.sleep of the pacing module: sleeping advances the clock by exactly the request;
    ``work(ns)`` advances it by a frame's computation."""

    def __init__(self):
        self.ns = 1_000_000_000

    def monotonic_ns(self):
        self.ns += 1  # every reading costs a nanosecond: the spin loop ends
        return self.ns

    def sleep(self, s):
        self.ns += int(s * 1e9)

    def work(self, ms):
        self.ns += int(ms * 1e6)


@pytest.fixture
def clock(monkeypatch):
    c = FakeClock()
    monkeypatch.setattr(pacing.time, "monotonic_ns", c.monotonic_ns)
    monkeypatch.setattr(pacing.time, "sleep", c.sleep)
    return c


def run(clock, policy, work_ms, rt_factor=1.0):
    p = pacing.Pacer(0.01, rt_factor, policy)
    for w in work_ms:
        p.wait()
        clock.work(w)
    p.wait()
    return p


def test_catch_up_keeps_the_schedule(clock):
    # frame 2 (released at 20 ms) takes 25 ms: frame 3 (deadline 30) is released at 45, ends at 46 after deadline 40;
    # frame 4 is released at 46 (6 ms late), ends at 47 before 50: frame 5 is on time
    p = run(clock, "catch_up", [1, 1, 25, 1, 1, 1, 1])
    late = list(p.lateness_ns)
    assert p.n_overruns == 2 and p.skipped == 0  # frame 2 ended after deadline 3; frame 3 after deadline 4
    # exact but for the fake clock's 1 ns per reading (a frame reads it a few times): READS_NS
    assert abs(late[3] - 15_000_000) <= READS_NS and abs(late[4] - 6_000_000) <= READS_NS
    assert all(0 <= x <= READS_NS for x in late[5:])
    assert list(p.overrun_flags) == [0, 0, 1, 1, 0, 0, 0]
    assert [round(x * 1e-6) for x in p.compute_ns] == [1, 1, 25, 1, 1, 1, 1]


def test_skip_moves_the_schedule_by_whole_periods(clock):
    p = run(clock, "skip", [1, 1, 25, 1, 1])
    assert p.n_overruns == 1 and p.skipped == 2  # deadlines 3 and 4 given up: frame 3 waits for deadline 5
    assert all(0 <= x <= READS_NS for x in p.lateness_ns)


def test_rt_factor_scales_the_period(clock):
    p = pacing.Pacer(0.01, 2.0)
    assert p.period_ns == 5_000_000
    s = run(clock, "catch_up", [1, 1]).summary()
    assert s["frames"] == 3 and s["overruns"] == 0 and s["wall_period_ms"] == 10.0


def test_bad_settings_are_refused():
    with pytest.raises(InputError, match="rt_factor"):
        pacing.Pacer(0.01, float("nan"))
    with pytest.raises(InputError, match="overrun"):
        pacing.Pacer(0.01, 1.0, "drop")
    with pytest.raises(InputError, match="frame_ms"):
        pacing.Pacer(-0.01)
