"""One episode: the closed loop, from a Scenario and a seed to records and metrics.

Each step runs five phases, in this order:

1. **sense**: SUMO's context subscription, converted once (sim/sensing.py); the driver observes
   the ego (ours: our own state; the ``sumo`` baseline: SUMO's);
2. **assess**: the safety of the true states (sim/safety_check.py: collision, contact between
   steps, gaps, road edges, leader);
3. **decide**: the driver's decision on a snapshot through optional imperfect perception
   (planner + trackers, or SUMO for the baseline);
4. **act**: our dynamics move the ego, its pose is pushed to SUMO, the scripted actors move, and
   SUMO steps (skipped on the step that ends the episode);
5. **record**: the step's row (sim/recorder.py).

The episode ends at ``duration_s``, at a collision, when the ego reaches the road's end (status
ok; ``sim_time_s`` says when), or with status error when the ego's centre leaves the road or the
wall-clock budget is spent. SUMO's drivers react to the ego with one step of lag: SUMO updates
every driver from the previous step's positions.

Frames: the ego's dynamics, SUMO and the collision test work in network coordinates; the planner's
snapshot, the leader, the road edges and the metrics in the road frame (:mod:`sumo_apf.road_frame`:
X = s along the route, Y across it), so the paper's method works along any road. The target speed
is capped by the curves ahead (:mod:`sumo_apf.planner.curve_speed`).
"""
from __future__ import annotations

import dataclasses
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from sumo_apf.io import report
from sumo_apf.io.scenario import Scenario
from sumo_apf.jit import compile_once
from sumo_apf.planner.curve_speed import curve_speed_limit_mps
from sumo_apf.planner_api import Decision
from sumo_apf.road_frame import RoadFrame
from sumo_apf.sim.bridge import SUMO_OUTPUT_FILES, BridgeConfig, SumoBridge, SumoError, SumoOutputs
from sumo_apf.sim.drivers import make_driver
from sumo_apf.sim.episode_result import EpisodeResult, episode_result, write_outputs
from sumo_apf.sim.episode_setup import EGO_ID, setup_episode
from sumo_apf.sim.gui_view import GuiView
from sumo_apf.sim.perception import Perception
from sumo_apf.sim.recorder import Recorder
from sumo_apf.sim.safety_check import Assessment, SafetyCheck, reaches_road_end
from sumo_apf.sim.sensing import Sensed, sense
from sumo_apf.sim.stopwatch import Stopwatch
from sumo_apf.snapshot import Snapshot
from sumo_apf.vehicle.state import EgoState


class EgoLeftRoad(RuntimeError):
    """The ego's centre left the road: the episode ends with status ``error``."""


class EpisodeTimeout(RuntimeError):
    """The episode used up its wall-clock budget: it ends with status ``error``."""


@dataclass(frozen=True)
class EpisodeOptions:
    """How to run one episode. ``out_dir``: write its tables there (with ``plots`` the figures,
    and SUMO's own XML outputs ``sumo_outputs``; without it those go to ``sumo_dir``);
    ``keep_tables``: keep the trajectory and actors tables in the result (:func:`simulate`;
    :func:`run_episode` keeps them exactly when it writes them); ``timeout_s``: the wall-clock
    budget; ``gui`` with ``view``: sumo-gui and what it shows; ``profile_s``: where the bench
    collects each component's time."""
    out_dir: Path | None = None
    plots: bool = False
    sumo_outputs: tuple[str, ...] = ()
    sumo_dir: Path | None = None
    keep_tables: bool = True
    timeout_s: float | None = None
    gui: bool = False
    view: GuiView | None = None
    profile_s: dict[str, float] | None = None


#: the tables an episode with an output folder writes (:func:`write_outputs`)
EPISODE_TABLES = ("trajectory.csv", "actors.csv", "events.csv", "metrics.csv", "run_info.csv")


def output_names(plots: bool, sumo_outputs: tuple[str, ...] = ()) -> tuple[str, ...]:
    """Every file an episode with an output folder writes there."""
    from sumo_apf.analysis.plots import EPISODE_FIGURES

    return (EPISODE_TABLES + (EPISODE_FIGURES if plots else ())
            + tuple(SUMO_OUTPUT_FILES[k] for k in sumo_outputs))


def run_episode(scenario: Scenario, seed: int, options: EpisodeOptions = EpisodeOptions()
                ) -> dict[str, Any]:
    """Runs one episode; returns its metrics row (METRICS_COLUMNS). With ``options.out_dir`` the
    trajectory, actors and metrics CSVs (and the figures, run_info.csv and SUMO's own outputs) are
    written there, as one set. Failures inside the loop give status ``error``."""
    out_dir, outputs = options.out_dir, None
    if options.sumo_outputs:
        where = report.begin_outputs(out_dir) if out_dir is not None else options.sumo_dir
        if where is None:
            raise ValueError("run_episode: SUMO outputs need out_dir or sumo_dir")
        outputs = SumoOutputs(options.sumo_outputs, Path(where).resolve())
    result = simulate(scenario, seed, dataclasses.replace(options, keep_tables=out_dir is not None),
                      outputs)
    if out_dir is not None:
        write_outputs(out_dir, result, options.plots, scenario,
                      keep=tuple(SUMO_OUTPUT_FILES[k] for k in options.sumo_outputs),
                      run_info={"scenario_file": scenario.path.resolve(), "seed": seed,
                                "net_file": scenario.road.network().net_file,
                                "route": " ".join(scenario.road.network().route),
                                "sumo_outputs": ",".join(options.sumo_outputs)})
    return result.row


def simulate(scenario: Scenario, seed: int, options: EpisodeOptions = EpisodeOptions(),
             sumo_outputs: SumoOutputs | None = None) -> EpisodeResult:
    """The closed loop in its five phases (the module docstring); ``sumo_outputs``: SUMO writes
    its own XML outputs."""
    compile_once()  # the compiled core's first run after install (one line on stderr)
    wall0 = time.perf_counter()
    loop = _Loop(scenario, seed, options)
    error, ssm_ttc = None, None
    if sumo_outputs is not None:
        sumo_outputs.dir_path.mkdir(parents=True, exist_ok=True)
    try:
        with SumoBridge(loop.config(sumo_outputs)) as bridge:
            ego = loop.start(bridge)
            for k in range(scenario.n_steps):
                t = k * scenario.step_s
                sensed, ego, ego_road = loop.sense(bridge, ego)
                safe = loop.safety.assess(ego, ego_road, sensed, bridge.vehicle_count())
                loop.watch.lap("safety")
                decision = loop.decide(k, ego, ego_road, sensed)
                end = loop.ending(safe, ego, ego_road, time.perf_counter() - wall0)
                nxt = None if end else loop.act(bridge, ego, decision, t)
                loop.record(t, ego, ego_road, decision, sensed, safe)
                if end:
                    loop.stop(end, t, ego_road)
                    break
                if nxt is not None:  # else SUMO moved the ego: observed at the next step
                    ego = nxt
            ssm_ttc = bridge.ssm_min_ttc_s()
            if loop.view:
                loop.view.finish()
    except (SumoError, EgoLeftRoad, EpisodeTimeout) as err:
        error = str(err)
    return episode_result(scenario, seed, loop.rec, error, ssm_ttc, time.perf_counter() - wall0,
                          options.keep_tables)


class _Loop:
    """The state of one episode's loop and its phases (:func:`simulate`)."""

    def __init__(self, scenario: Scenario, seed: int, options: EpisodeOptions) -> None:
        self.scenario, self.seed, self.options = scenario, seed, options
        self.params = params = scenario.params
        self.rng = np.random.default_rng(seed)
        self.net = net = scenario.road.network()
        self.frame = RoadFrame(net.line, net.road)
        self.watch = Stopwatch(options.profile_s)
        self.rec = Recorder(scenario.n_steps, options.keep_tables, params.metrics.actors_radius_m,
                            self.frame)
        self.safety = SafetyCheck(params, net.road)
        self.view = options.view if options.gui else None
        self.driver = make_driver(params, scenario.planner_kind, scenario.planner_options,
                                  self.frame, scenario.step_s, self.watch)
        self.perception = Perception(params.perception, scenario.step_s, self.rng)
        self.script: Any = None

    def config(self, sumo_outputs: SumoOutputs | None) -> BridgeConfig:
        """How SUMO starts for this episode."""
        view = self.view
        return BridgeConfig.from_params(self.params, self.scenario.step_s, self.seed,
                                        gui=self.options.gui, outputs=sumo_outputs,
                                        gui_args=view.sumo_gui_args() if view else (),
                                        net_file=self.net.net_file, route=self.net.route)

    def start(self, bridge: SumoBridge) -> EgoState:
        """Everyone placed at t = 0; the ego's state then."""
        ego, self.script = setup_episode(bridge, self.scenario, self.rng, self.frame)
        if self.view:
            self.view.attach(bridge, EGO_ID, self.net.road, self.scenario.step_s)
        return ego

    def sense(self, bridge: SumoBridge, ego: EgoState) -> tuple[Sensed, EgoState, EgoState]:
        """Phase 1: the read-out, the ego as the driver observes it, and in the road frame."""
        self.watch.start()
        sensed = sense(bridge, ego_leader=self.driver.senses_leader)
        ego = self.driver.observe(ego, sensed, bridge.time_s)
        ego_road = self.frame.ego(ego)
        self.watch.lap("sense")
        return sensed, ego, ego_road

    def decide(self, k: int, ego: EgoState, ego_road: EgoState, sensed: Sensed) -> Decision:
        """Phase 3: the driver's decision on what it perceives (the desired speed capped by the
        curves ahead)."""
        believed = self.perception.perceive(sensed.obstacles)
        cruise = self.scenario.ego.speed_mps
        desired = min(cruise, curve_speed_limit_mps(self.net.line, ego_road.x_m, cruise,
                                                    self.params.curve))
        snap = Snapshot(time_s=k * self.scenario.step_s, ego=ego_road, obstacles=believed,
                        road=self.net.road, desired_speed_mps=desired,
                        home_lane=self.scenario.ego.lane,
                        obstacle_arrays=sensed.arrays if believed is sensed.obstacles else None)
        decision = self.driver.decide(snap)
        if self.view:
            self.view.update(k, ego, decision)
        return decision

    def ending(self, safe: Assessment, ego: EgoState, ego_road: EgoState, wall_s: float) -> str:
        """Why the episode ends at this step ("" where it goes on)."""
        road, timeout_s = self.net.road, self.options.timeout_s
        if safe.collided:
            return "collision"
        if not road.y_right_m <= ego_road.y_m <= road.y_left_m:
            return "off_road"
        if reaches_road_end(safe.road_box, ego.speed_mps, self.scenario.step_s, self.net.length_m):
            return "road_end"
        return "timeout" if timeout_s is not None and wall_s > timeout_s else ""

    def act(self, bridge: SumoBridge, ego: EgoState, decision: Decision, t: float
            ) -> EgoState | None:
        """Phase 4: the ego moved (None: SUMO moves it), pushed, the actors' scripts, SUMO's step."""
        nxt = self.driver.move(ego, decision)
        if nxt is not None:
            bridge.push_ego(nxt)
        if self.script:
            self.script.before_step(bridge, t)
        bridge.step()
        self.watch.lap("sumo_step")
        return nxt

    def record(self, t: float, ego: EgoState, ego_road: EgoState, decision: Decision,
               sensed: Sensed, safe: Assessment) -> None:
        """Phase 5: the step's rows."""
        self.rec.add_vehicles(sensed.vehicles)
        self.rec.add(t, ego, decision, self.net.road.lane_of(ego_road.y_m), ego_road, safe)
        self.watch.lap("record")

    def stop(self, reason: str, t: float, ego_road: EgoState) -> None:
        """The end of the loop: a collision or the road's end is a result (status from the
        record); leaving the road or the timeout is an error."""
        if reason == "off_road":
            raise EgoLeftRoad(f"ego left the road at t = {t:.2f} s (d = "
                              f"{ego_road.y_m - self.frame.y0_m:.2f} m from lane 0's centre)")
        if reason == "timeout":
            raise EpisodeTimeout(f"wall-clock timeout: over {self.options.timeout_s:g} s at "
                                 f"simulated t = {t:.2f} s")
