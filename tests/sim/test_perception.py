"""Imperfect perception: latency delays the obstacle states by whole steps, noise is Gaussian with
the asked standard deviation, and the default is the truth itself."""
import numpy as np

from sumo_apf.params import PerceptionParams
from sumo_apf.sim.perception import Perception
from sumo_apf.snapshot import Obstacle


def truth_at(k: int) -> tuple[Obstacle, ...]:
    return (Obstacle("OB", 50.0 + k, -1.875, 10.0, 0.0, 4.5, 1.8, 1270.0),)


def test_default_is_the_truth():
    p = Perception(PerceptionParams(), 0.05, np.random.default_rng(0))
    truth = truth_at(0)
    assert p.ideal and p.perceive(truth) is truth


def test_latency_delays_by_whole_steps():
    p = Perception(PerceptionParams(latency_s=0.2), 0.05, np.random.default_rng(0))  # 4 steps
    seen = [p.perceive(truth_at(k))[0].x_m for k in range(10)]
    assert seen[:5] == [50.0] * 5  # the oldest state until the history is full
    assert seen[5:] == [51.0, 52.0, 53.0, 54.0, 55.0]


def test_noise_has_the_asked_spread_and_no_bias():
    p = Perception(PerceptionParams(noise_std_m=0.5), 0.05, np.random.default_rng(1))
    xy = np.array([(o.x_m - 50.0, o.y_m + 1.875) for o in (p.perceive(truth_at(0))[0]
                                                          for _ in range(4000))])
    assert np.all(np.abs(xy.mean(axis=0)) < 0.03)
    assert np.allclose(xy.std(axis=0), 0.5, rtol=0.05)
