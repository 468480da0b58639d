"""Who drives the ego: our stack (planner -> lateral MPC + fuzzy-PID -> bicycle model, the pose
pushed into SUMO) or SUMO itself (the ``sumo`` baseline, Krauss + SL2015), behind one contract:
``observe(ego, sensed, t) -> EgoState`` (the ego's state this step), ``decide(snap) -> Decision``,
``move(ego, decision) -> next EgoState`` (None: SUMO moves the ego itself). No driver steps SUMO:
the episode loop does."""
from __future__ import annotations

import math
from dataclasses import dataclass

from sumo_apf.angles import wrap_angle
from sumo_apf.control.fuzzy_pid import FuzzyPid
from sumo_apf.control.lateral_mpc import LateralMpc
from sumo_apf.params import Params
from sumo_apf.planner.classic_apf import ClassicApfPlanner
from sumo_apf.planner.improved_apf import ImprovedApfPlanner
from sumo_apf.planner.plan import LC, LK
from sumo_apf.sim.bridge import SumoError
from sumo_apf.sim.frames import front_bumper
from sumo_apf.sim.sensing import Sensed
from sumo_apf.sim.stopwatch import Stopwatch
from sumo_apf.snapshot import Road, Snapshot
from sumo_apf.vehicle.dynamics import BicycleModel
from sumo_apf.vehicle.state import EgoState

#: A SUMO-driven ego further than this from its lane's centre is recorded as changing lane.
_LC_OFFSET_M = 0.25


@dataclass(frozen=True)
class Decision:
    """What the driver did this step, for the trajectory record."""
    steer_rad: float
    ax_mps2: float
    ay_mps2: float
    ref_x_m: float
    ref_y_m: float
    target_speed_mps: float
    mode: str
    accel_demand_mps2: float = 0.0
    mpc_status: str = ""
    mpc_solve_ms: float = math.nan
    force_y_n: float = math.nan


class StackDriver:
    """The paper's stack: improved (or classic) APF planner, lateral MPC, fuzzy-PID, 3-DOF model."""

    def __init__(self, params: Params, planner_kind: str, dt_s: float, watch: Stopwatch) -> None:
        planner_cls = ImprovedApfPlanner if planner_kind == "improved_apf" else ClassicApfPlanner
        self.planner = planner_cls(params, dt_s)
        self.mpc = LateralMpc(params, dt_s)
        self.pid = FuzzyPid(params, dt_s)
        self.model = BicycleModel(params.vehicle)
        self.dt_s = dt_s
        self._watch = watch

    def observe(self, ego: EgoState, sensed: Sensed, time_s: float) -> EgoState:
        """Our own dynamics hold the ego's state: ``ego`` as it is."""
        return ego

    def decide(self, snap: Snapshot) -> Decision:
        """Plan, then both trackers."""
        plan = self.planner.plan(snap)
        self._watch.lap("planner")
        steer, mpc_debug = self.mpc.update(snap.ego, plan)
        self._watch.lap("mpc")
        accel, _ = self.pid.update(snap.ego.vx_mps, plan.target_speed_mps)
        self._watch.lap("fuzzy_pid")
        ax, ay = self.model.accelerations(snap.ego, steer)
        return Decision(steer_rad=steer, ax_mps2=ax, ay_mps2=ay, ref_x_m=float(plan.x_m[1]),
                        ref_y_m=float(plan.y_m[1]), target_speed_mps=plan.target_speed_mps,
                        mode=plan.mode, accel_demand_mps2=accel, mpc_status=mpc_debug.status,
                        mpc_solve_ms=mpc_debug.solve_ms,
                        force_y_n=float(plan.debug.get("F_y", math.nan)))

    def move(self, ego: EgoState, decision: Decision) -> EgoState:
        """Our dynamics move the ego over one step (the loop pushes the pose to SUMO)."""
        nxt = self.model.step(ego, decision.steer_rad, decision.accel_demand_mps2, self.dt_s)
        self._watch.lap("dynamics")
        return nxt


class SumoDriver:
    """SUMO's own driver models drive the ego (the ``sumo`` baseline), recorded like ours."""

    def __init__(self, params: Params, road: Road, watch: Stopwatch) -> None:
        self.road = road
        self.wheelbase_m = params.vehicle.wheelbase_m
        self.cg_to_front_m = params.vehicle.cg_to_front_m
        self._watch = watch
        self._prev: tuple[float, float, float] | None = None  # time, yaw, speed

    def observe(self, ego: EgoState, sensed: Sensed, time_s: float) -> EgoState:
        """The ego as SUMO moved it: centre of gravity ``cg_to_front_m`` behind the front bumper,
        math yaw, speed along the heading (vy = 0), yaw rate and acceleration by finite
        differences from the previous observation (0 at the first)."""
        pose = sensed.ego
        if pose is None:
            raise SumoError("the ego is not in the simulation")
        yaw, v = pose.yaw_rad, pose.speed_mps
        x, y = front_bumper(pose.x_front_m, pose.y_front_m, yaw, -self.cg_to_front_m)
        yaw_rate = ax = 0.0
        if self._prev is not None and time_s > self._prev[0]:
            dt = time_s - self._prev[0]
            yaw_rate = float(wrap_angle(yaw - self._prev[1])) / dt
            ax = (v - self._prev[2]) / dt
        self._prev = (time_s, yaw, v)
        return EgoState(x, y, yaw, v, 0.0, yaw_rate, ax)

    def decide(self, snap: Snapshot) -> Decision:
        """Kinematic steering from the observed yaw rate, a_y = v r."""
        ego = snap.ego
        ay = ego.vx_mps * ego.yaw_rate_rps
        steer = math.atan(self.wheelbase_m * ego.yaw_rate_rps / max(ego.vx_mps, 1.0))
        lane = self.road.lane_of(ego.y_m)
        mode = LC if abs(ego.y_m - self.road.lane_centre_m(lane)) > _LC_OFFSET_M else LK
        return Decision(steer_rad=steer, ax_mps2=ego.ax_mps2, ay_mps2=ay, ref_x_m=math.nan,
                        ref_y_m=math.nan, target_speed_mps=snap.desired_speed_mps, mode=mode)

    def move(self, ego: EgoState, decision: Decision) -> None:
        """SUMO moves the ego itself in its step."""
        return None


def make_driver(params: Params, planner_kind: str, road: Road, dt_s: float,
                watch: Stopwatch) -> StackDriver | SumoDriver:
    """The driver for a scenario's ``planner.kind``."""
    if planner_kind == "sumo":
        return SumoDriver(params, road, watch)
    return StackDriver(params, planner_kind, dt_s, watch)

