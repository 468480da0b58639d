"""The step's safety assessment (sumo_apf.sim.safety_check): the contact between two steps."""
import numpy as np
import pytest

from sumo_apf.jit import jit_enabled
from sumo_apf.sim.safety_check import _within_reach, contact_since
from tests.compiled import assert_compiled_matches_python

CAR = (4.5, 1.8)  # length, width


def _rects(*rows):
    """Array fields of (x, y, yaw) rows of cars."""
    return tuple(np.array(col, dtype=float) for col in zip(*(r + CAR for r in rows)))


def test_within_reach_kernel_matches_plain_python():
    rng = np.random.default_rng(2)
    n = 30
    x0, y0 = rng.uniform(-40, 40, n), rng.uniform(-8, 8, n)
    order = rng.permutation(n)  # this step's arrays in another order
    x1, y1 = (x0 + rng.uniform(-2, 2, n))[order], (y0 + rng.uniform(-0.5, 0.5, n))[order]
    size = (rng.uniform(4, 12, n), rng.uniform(1.6, 2.5, n))
    ego = (1.0, 0.1, 0.05, 4.5, 1.8)
    i0, i1 = order, np.arange(n)
    assert assert_compiled_matches_python(_within_reach, 0.0, 0.0, *ego, i0, i1, x0, y0, x1, y1,
                                          *size)
    far = (x0 + 200.0, y0, x1 + 200.0, y1)
    assert not assert_compiled_matches_python(_within_reach, 0.0, 0.0, *ego, i0, i1, *far, *size)


def test_contact_since_a_car_passed_through_between_the_steps():
    # the ego goes from 10 m behind a standing car to 10 m past it within one step: neither step
    # touches it; the car in the next lane is passed, not touched; matched by id, in any order
    start, end = (-10.0, 0.0, 0.0) + CAR, (10.0, 0.0, 0.0) + CAR
    own, next_lane = (0.0, 0.0, 0.0), (0.0, 3.75, 0.0)
    before = (start, {"own": 0, "next": 1}, _rects(own, next_lane))
    assert contact_since(before, end, {"next": 0, "own": 1}, _rects(next_lane, own), 0.05)
    assert not contact_since(before, end, {"next": 0}, _rects(next_lane), 0.05)
    assert not contact_since(before, end, {"new": 0}, _rects(own), 0.05)  # not seen before
    # stopping 0.1 m short of the car: no contact
    short = (-4.6, 0.0, 0.0) + CAR
    assert not contact_since(before, short, {"own": 0}, _rects(own), 0.05)


@pytest.mark.skipif(not jit_enabled(), reason="NUMBA_DISABLE_JIT: nothing is compiled")
def test_the_loop_calls_each_kernel_with_its_declared_types_only():
    # a kernel called with other types (a strided array, an int) would be compiled again, on
    # the first step, and not by jit.compile_once
    from numba.core.sigutils import normalize_signature

    from sumo_apf import jit
    from sumo_apf.batch.bench import bench_scenario
    from sumo_apf.sim.episode import simulate

    simulate(bench_scenario(2.0), 0)
    called = [(d, sig) for d, sig in jit._KERNELS if d.signatures]
    assert len(called) >= 5
    for dispatcher, signature in called:
        assert dispatcher.signatures == [normalize_signature(signature)[0]], dispatcher.py_func
