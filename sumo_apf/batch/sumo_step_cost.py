"""What SUMO's own step costs (``simulationStep`` alone, nothing of ours around it) under the
settings the co-simulation uses, each switched off in turn: the sublane model
(``--lateral-resolution``), the ego's SSM device (vType param ``has.ssm.device``) and the ego's
context subscription; and at each sublane width of :data:`LATERAL_RESOLUTIONS_M`. The load: the
bench scenario with the ego driven by SUMO, so that the variants' traffic is comparable step by
step (same seed, same inserted vehicles).

The variants are made by editing the command line of :func:`sumo_apf.sim.bridge.sumo_command`
(a measurement, not a supported configuration: without the sublane model or the SSM device the
co-simulation's results change, see the README's benchmark section); the sublane widths by
``sim.lateral_resolution_m``.
"""
from __future__ import annotations

import contextlib
import functools
import re
import statistics
import tempfile
import time
from collections.abc import Callable, Iterator, Sequence
from dataclasses import replace
from pathlib import Path

import numpy as np

from sumo_apf.io.scenario import Scenario
from sumo_apf.network import VTYPES_FILE
from sumo_apf.road_frame import RoadFrame
from sumo_apf.sim import bridge as bridge_module
from sumo_apf.sim.bridge import BridgeConfig, SumoBridge
from sumo_apf.sim.episode_setup import EGO_ID, setup_episode

#: variant -> (sublane model, SSM device, context subscription)
VARIANTS: dict[str, tuple[bool, bool, bool]] = {
    "all": (True, True, True),
    "no_sublane": (False, True, True),
    "no_ssm": (True, False, True),
    "no_subscription": (True, True, False),
    "none": (False, False, False),
}

#: the sublane widths measured (``sim.lateral_resolution_m``), m
LATERAL_RESOLUTIONS_M = (0.375, 0.5, 0.8, 1.25)


def lateral_variant(resolution_m: float) -> str:
    """The variant name of a sublane width, in metres as the parameter gives it (``lateral_0.375``)."""
    return f"lateral_{resolution_m:g}"


def _at_resolution(scenario: Scenario, resolution_m: float) -> Scenario:
    """``scenario`` with ``sim.lateral_resolution_m = resolution_m``."""
    params = scenario.params
    return replace(scenario, params=replace(
        params, sim=replace(params.sim, lateral_resolution_m=resolution_m)))


def _option(cmd: list[str], name: str, value: str) -> list[str]:
    """``cmd`` with the value of option ``name`` replaced (SUMO rejects an option given twice)."""
    i = cmd.index(name)
    return cmd[:i + 1] + [value] + cmd[i + 2:]


@contextlib.contextmanager
def _command_edited(edit: Callable[[list[str]], list[str]]) -> Iterator[None]:
    """SumoBridge starts SUMO with ``edit(sumo_command(config))`` while inside."""
    original = bridge_module.sumo_command
    bridge_module.sumo_command = lambda config: edit(original(config))
    try:
        yield
    finally:
        bridge_module.sumo_command = original


def _edit(sublane: bool, ssm: bool, tmp: Path) -> Callable[[list[str]], list[str]]:
    """The command-line edit of one variant (the SSM device off: a copy of the vTypes without
    ``has.ssm.device``)."""
    vtypes = tmp / "vtypes_no_ssm.rou.xml"
    vtypes.write_text(re.sub(r'\s*<param key="has\.ssm\.device"[^>]*/>', "",
                             VTYPES_FILE.read_text()))

    def edit(cmd: list[str]) -> list[str]:
        if not sublane:
            cmd = _option(cmd, "--lateral-resolution", "-1")
        if not ssm:
            routes = cmd[cmd.index("--route-files") + 1]
            cmd = _option(cmd, "--route-files", routes.replace(str(VTYPES_FILE), str(vtypes)))
        return cmd

    return edit


def _step_us(scenario: Scenario, seed: int, subscription: bool) -> float:
    """Mean wall time (us) of one ``simulationStep`` over the scenario's steps."""
    params = scenario.params
    net = scenario.road.network()
    config = BridgeConfig.from_params(params, scenario.step_s, seed, net_file=net.net_file,
                                      route=net.route)
    rng = np.random.default_rng(seed)
    with SumoBridge(config) as bridge:
        setup_episode(bridge, scenario, rng, RoadFrame(net.line, net.road))
        api = bridge.connection
        if not subscription:
            api.vehicle.unsubscribeContext(EGO_ID, bridge_module.tc.CMD_GET_VEHICLE_VARIABLE,
                                           params.sim.context_range_m)
        total = 0.0
        for _ in range(scenario.n_steps):
            t0 = time.perf_counter()
            api.simulationStep()
            total += time.perf_counter() - t0
    return 1e6 * total / scenario.n_steps


def _interleaved_medians_us(runs: dict[str, Callable[[], float]], repeats: int) -> dict[str, float]:
    """Median of each run's step cost (us) over ``repeats`` rounds of all runs in turn (so drift
    of the machine's speed hits them alike)."""
    costs: dict[str, list[float]] = {name: [] for name in runs}
    for _ in range(repeats):
        for name, run in runs.items():
            costs[name].append(run())
    return {name: statistics.median(v) for name, v in costs.items()}


def sumo_step_costs_us(scenario: Scenario, repeats: int, seed: int = 0) -> dict[str, float]:
    """Median step cost (us) of every variant of :data:`VARIANTS`, interleaved over ``repeats``
    rounds; ``scenario`` must have ``planner.kind = "sumo"``."""
    def variant_us(sublane: bool, ssm: bool, subscription: bool) -> float:
        with _command_edited(_edit(sublane, ssm, Path(tmp))):
            return _step_us(scenario, seed, subscription)

    with tempfile.TemporaryDirectory() as tmp:
        return _interleaved_medians_us(
            {name: functools.partial(variant_us, *flags) for name, flags in VARIANTS.items()},
            repeats)


def lateral_step_costs_us(scenario: Scenario, repeats: int, seed: int = 0,
                          resolutions_m: Sequence[float] = LATERAL_RESOLUTIONS_M) -> dict[str, float]:
    """Median step cost (us) at every sublane width (keys of :func:`lateral_variant`), every
    other setting on, interleaved over ``repeats`` rounds; ``scenario`` must have
    ``planner.kind = "sumo"``."""
    return _interleaved_medians_us(
        {lateral_variant(r): functools.partial(_step_us, _at_resolution(scenario, r), seed, True)
         for r in resolutions_m}, repeats)
