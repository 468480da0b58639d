"""The longitudinal layers: IDM following (hand values), the emergency test, ISO 15622's limits."""
import math

import pytest

from sumo_apf.params import Params, build_params
from sumo_apf.planner.speed_reference import Lead, SpeedReference, braking_needs_m, comfort_brake_mps2, idm_accel_mps2

P = Params()
SP = P.speed
DT = 0.05


def test_idm_hand_values():
    # free road at half the desired speed: 1.5 (1 - 1/16)
    assert idm_accel_mps2(10.0, 20.0, SP) == pytest.approx(1.5 * (1 - 1 / 16))
    # S2's start: v = 20, lead 10 m/s, 45.5 m: s* = 3 + 36 + 200 / (2 sqrt(3)) = 96.735 m
    s_star = 3.0 + 36.0 + 200.0 / (2.0 * math.sqrt(3.0))
    assert idm_accel_mps2(20.0, 20.0, SP, 45.5, 10.0) == pytest.approx(1.5 * (0.0 - (s_star / 45.5) ** 2))
    # steady following at 10 m/s and the equilibrium gap s_0 + v T = 21 m: only the free term acts
    assert idm_accel_mps2(10.0, 20.0, SP, 21.0, 10.0) == pytest.approx(1.5 * (1 - 1 / 16 - 1.0))


def test_comfort_brake_and_braking_needs():
    assert comfort_brake_mps2(23.0, 20.0, 10.0, 3.0) == pytest.approx(-100.0 / 40.0)
    assert comfort_brake_mps2(23.0, 10.0, 12.0, 3.0) == 0.0
    assert braking_needs_m(20.0, 0.0, 5.47, 0.4, 1.0) == pytest.approx(8.0 + 400.0 / 10.94 + 1.0)
    assert braking_needs_m(10.0, 12.0, 5.47, 0.4, 1.0) == 0.0


def test_reference_respects_the_jerk_and_deceleration_limits():
    ref = SpeedReference(P, DT)
    v, accels = 20.0, []
    for _ in range(80):
        target, dbg = ref.update(v, 20.0, Lead(40.0, 10.0), [], [])
        accels.append(dbg.a_ref_mps2)
        v = target
    jerks = [abs(b - a) / DT for a, b in zip(accels, accels[1:])]
    assert max(jerks) <= SP.jerk_max_mps3 + 1e-9 and min(accels) >= -SP.decel_max_mps2 - 1e-9
    assert min(accels) == pytest.approx(-SP.decel_max_mps2)


def test_emergency_brakes_fully_and_can_be_switched_off():
    lead = Lead(20.0, 0.0)  # 20 m to a stationary car at 20 m/s: braking needs 45.6 m
    target, dbg = SpeedReference(P, DT).update(20.0, 20.0, None, [], [lead])
    assert target == 0.0 and dbg.emergency and dbg.a_ref_mps2 == -P.vehicle.brake_max_mps2
    off = build_params({"speed.aeb_enabled": 0})
    target, dbg = SpeedReference(off, DT).update(20.0, 20.0, None, [], [lead])
    assert not dbg.emergency and target > 19.0
