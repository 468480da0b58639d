"""Background traffic against real SUMO: Krauss's safe speed, the pre-fill's density, the inflow's
rate, reproducibility from the seed."""
from __future__ import annotations

import libsumo
import numpy as np
import pytest

from sumo_apf.params import build_params
from sumo_apf.sim.bridge import BridgeConfig, SumoBridge
from sumo_apf.sim.sensing import sense
from sumo_apf.sim.traffic import BackgroundTraffic, add_background_traffic, krauss_safe_speed_mps


def _config() -> BridgeConfig:
    return BridgeConfig.from_params(build_params(), 0.05, seed=7)


def test_krauss_safe_speed_is_the_leaders_speed_at_the_steady_gap() -> None:
    # v_safe(g = v tau, v_l = v) = -b tau + sqrt((b tau)^2 + v^2 + 2 b v tau) = v
    assert krauss_safe_speed_mps(30.0, 30.0, 4.5, 1.0) == pytest.approx(30.0)
    assert krauss_safe_speed_mps(0.0, 0.0, 4.5, 1.0) == 0.0


def _background(flow: float, seed: int, duration_s: float = 0.0, steps: int = 0):
    with SumoBridge(_config()) as b:
        b.add_ego("ego", 0, 1000.0, 30.0, driven_by_sumo=True)
        spec = BackgroundTraffic(flow, 33.3, 3.0, duration_s, ego_x_m=1000.0, keep_clear_m=100.0,
                                 occupied_m=((1995.0, 2005.0),))
        n = add_background_traffic(b, spec, np.random.default_rng(seed))
        rows = sorted(sense(b).vehicles)
        placed = sorted((i, libsumo.vehicle.getPosition(i)[0]) for i in libsumo.vehicle.getIDList())
        for _ in range(steps):
            b.step()
        ids = libsumo.vehicle.getIDList()
        return n, b.vehicle_count() - 1, rows, placed, sum(i.startswith("bg") for i in ids)


def test_background_prefill_density_is_flow_over_speed() -> None:
    counts = {}
    for flow in (400.0, 1600.0):
        _, counts[flow], _, placed, _ = _background(flow, seed=3)
        for vid, x_front in placed:  # nothing within 100 m of the ego or the occupied interval
            if vid != "ego":
                assert not (900.0 < x_front and x_front - 4.5 < 1100.0)
                assert not (1895.0 < x_front and x_front - 4.5 < 2105.0)
        # road minus the two clear zones, each one car length wider (no body may overlap them)
        free_km_per_lane = 3.0 - (0.2 + 0.0045) - (0.21 + 0.0045)
        expected = flow / (33.3 * 3.6) * 2 * free_km_per_lane  # density k = q / v, two lanes
        assert counts[flow] == pytest.approx(expected, rel=0.3)
    assert counts[1600.0] > 3.0 * counts[400.0]


def test_background_is_reproducible_from_the_seed() -> None:
    a, b, c = _background(1200.0, 5), _background(1200.0, 5), _background(1200.0, 6)
    assert a[3] == b[3] and a[2] == b[2]
    assert a[3] != c[3]


def test_background_inflow_enters_at_the_flow_rate() -> None:
    n, _, _, placed, entered = _background(1200.0, 4, duration_s=30.0, steps=600)
    inflow = n - (len(placed) - 1)
    assert inflow == pytest.approx(2 * 1200.0 * 30.0 / 3600.0, rel=0.4)  # 20 requested
    assert entered == pytest.approx(inflow, abs=2)  # SUMO found room for (nearly) all
