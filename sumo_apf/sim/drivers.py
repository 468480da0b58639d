"""Who drives the ego: our stack (a planner -> lateral MPC + fuzzy-PID -> bicycle model, the pose
pushed into SUMO), the reference driver (``careful_driver``: UN R157's careful human driver on
the same bicycle model, the lateral MPC keeping its lane centre) or SUMO itself (the ``sumo``
baseline, Krauss + SL2015) or a plug-in, behind one contract (:class:`sumo_apf.planner_api.Driver`):
``observe(ego, sensed, t) -> EgoState`` (the ego's state this step), ``decide(snap) -> Decision``,
``move(ego, decision) -> next EgoState`` (None: SUMO moves the ego itself). No driver steps SUMO:
the episode loop does. The planner of a scenario's ``planner.kind`` comes from
:mod:`sumo_apf.planner_registry`: a plug-in Planner is tracked by the same stack as ours, a
plug-in Driver drives alone.

The snapshot is in the road frame (:mod:`sumo_apf.road_frame`); ``observe`` and ``move`` work in
network coordinates. The lateral MPC tracks the plan in the ego's local frame
(``RoadFrame.for_tracking``: the road's curvature as feed-forward); the Decision's reference point
and path are in network coordinates."""
from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import replace
from typing import Any

import numpy as np

from sumo_apf.angles import wrap_angle
from sumo_apf.control.fuzzy_pid import FuzzyPid
from sumo_apf.control.lateral_mpc import LateralMpc
from sumo_apf.footprint import half_extents
from sumo_apf.params import G_MPS2, Params
from sumo_apf.planner.careful_driver import BRAKE, CarefulDriver
from sumo_apf.planner.plan import LC, LK, Plan
from sumo_apf.planner_api import Decision, Driver, Planner
from sumo_apf.planner_registry import load_kind
from sumo_apf.road_frame import RoadFrame
from sumo_apf.sim.bridge import SumoError
from sumo_apf.sim.frames import front_bumper
from sumo_apf.sim.sensing import Sensed
from sumo_apf.sim.stopwatch import Stopwatch
from sumo_apf.snapshot import Road, Snapshot
from sumo_apf.vehicle.dynamics import BicycleModel
from sumo_apf.vehicle.state import EgoState

#: A driver whose speed reference is this far below the desired speed is recorded as following (a
#: smooth following law, e.g. IDM's free-road term, dips a few mm/s below it on a free road).
_FOLLOWING_MARGIN_MPS = 0.1


def below_desired(speed_mps: float, desired_mps: float) -> bool:
    """A speed (reference or actual) held below the desired speed: the driver is following."""
    return speed_mps < desired_mps - _FOLLOWING_MARGIN_MPS


class StackDriver:
    """The paper's stack: a planner (the improved APF, the classic APF or a plug-in), lateral MPC,
    fuzzy-PID, 3-DOF model."""

    senses_leader = False

    def __init__(self, params: Params, planner: Planner, frame: RoadFrame, dt_s: float,
                 watch: Stopwatch) -> None:
        self.frame = frame
        self.planner = planner
        self.mpc = LateralMpc(params, dt_s)
        self.pid = FuzzyPid(params, dt_s)
        self.model = BicycleModel(params.vehicle)
        self.brake_max_mps2 = params.vehicle.brake_max_mps2
        self.dt_s = dt_s
        self._watch = watch

    def observe(self, ego: EgoState, sensed: Sensed, time_s: float) -> EgoState:
        """Our own dynamics hold the ego's state: ``ego`` as it is."""
        return ego

    def decide(self, snap: Snapshot) -> Decision:
        """Plan, then both trackers."""
        plan = self.planner.plan(snap)
        self._watch.lap("planner")
        steer, mpc_debug = self.mpc.update(*self.frame.for_tracking(snap.ego, plan))
        self._watch.lap("mpc")
        accel, _ = self.pid.update(snap.ego.vx_mps, plan.target_speed_mps)
        self._watch.lap("fuzzy_pid")
        ax, ay = self.model.accelerations(snap.ego, steer)
        focus = plan.debug.focus
        focus_id = snap.obstacles[focus].id if focus is not None else ""
        path_x, path_y = self.frame.to_network_xy(plan.x_m, plan.y_m)
        return Decision(steer_rad=steer, ax_mps2=ax, ay_mps2=ay, ref_x_m=float(path_x[1]),
                        ref_y_m=float(path_y[1]), target_speed_mps=plan.target_speed_mps,
                        mode=plan.mode, accel_demand_mps2=accel, mpc_status=mpc_debug.status,
                        mpc_solve_ms=mpc_debug.solve_ms,
                        force_y_n=plan.debug.f_y_n,
                        path_x_m=path_x, path_y_m=path_y, focus_id=focus_id,
                        focus_range_m=plan.debug.focus_range_m,
                        following=bool(focus_id) and plan.mode == LK
                        and (plan.debug.following  # eq (44)'s latch
                             or below_desired(plan.target_speed_mps, snap.desired_speed_mps)),
                        emergency=accel <= -self.brake_max_mps2)

    def move(self, ego: EgoState, decision: Decision) -> EgoState:
        """Our dynamics move the ego over one step (the loop pushes the pose to SUMO)."""
        nxt = self.model.step(ego, decision.steer_rad, decision.accel_demand_mps2, self.dt_s)
        self._watch.lap("dynamics")
        return nxt


class CarefulStackDriver(StackDriver):
    """The reference driver (planner/careful_driver.py) decides the acceleration; the lateral MPC
    tracks the home lane's centre; the bicycle model moves the ego. Its brakes reach the
    regulation's 0.774 g (the vehicle's ``brake_max_mps2`` is raised to it where lower) with the
    drive lag ``careful.drive_lag_s``."""

    def __init__(self, params: Params, frame: RoadFrame, dt_s: float, watch: Stopwatch) -> None:
        self.frame = frame
        care = params.careful
        vehicle = replace(params.vehicle, drive_lag_s=care.drive_lag_s,
                          brake_max_mps2=max(params.vehicle.brake_max_mps2,
                                             care.max_decel_g * G_MPS2))
        self.driver = CarefulDriver(care, vehicle, dt_s)
        self.mpc = LateralMpc(params, dt_s)
        self.model = BicycleModel(vehicle)
        self.dt_s = dt_s
        self._n_p = params.mpc.n_p
        self._watch = watch

    def decide(self, snap: Snapshot) -> Decision:
        """The careful driver's demand, the MPC's steering towards the home lane's centre."""
        ego = snap.ego
        long = self.driver.decide(snap)
        self._watch.lap("planner")
        k = np.arange(self._n_p + 1)
        y_ref = snap.road.lane_centre_m(snap.home_lane)
        plan = Plan(x_m=ego.x_m + ego.vx_mps * self.dt_s * k, y_m=np.full(k.size, y_ref),
                    yaw_rad=np.zeros(k.size), target_speed_mps=long.target_speed_mps, mode=LK,
                    target_lane=snap.home_lane)
        steer, mpc_debug = self.mpc.update(*self.frame.for_tracking(ego, plan))
        self._watch.lap("mpc")
        ax, ay = self.model.accelerations(ego, steer)
        path_x, path_y = self.frame.to_network_xy(plan.x_m, plan.y_m)
        return Decision(steer_rad=steer, ax_mps2=ax, ay_mps2=ay, ref_x_m=float(path_x[1]),
                        ref_y_m=float(path_y[1]), target_speed_mps=long.target_speed_mps, mode=LK,
                        accel_demand_mps2=long.accel_mps2, mpc_status=mpc_debug.status,
                        mpc_solve_ms=mpc_debug.solve_ms, path_x_m=path_x, path_y_m=path_y,
                        focus_id=long.hazard_id,
                        following=below_desired(long.target_speed_mps, snap.desired_speed_mps),
                        emergency=long.phase == BRAKE)


class SumoDriver:
    """SUMO's own driver models drive the ego (the ``sumo`` baseline), recorded like ours."""

    senses_leader = True  # observe() needs SUMO's leader of the ego (Sensed.ego_leader)

    def __init__(self, params: Params, road: Road, watch: Stopwatch) -> None:
        self.road = road
        self.wheelbase_m = params.vehicle.wheelbase_m
        self.cg_to_front_m = params.vehicle.cg_to_front_m
        self.length_m, self.width_m = params.vehicle.length_m, params.vehicle.width_m
        self.brake_max_mps2 = params.vehicle.brake_max_mps2
        self._watch = watch
        self._prev: tuple[float, float, float] | None = None  # time, yaw, speed
        self._leader = ""  # SUMO's leader of the ego, as last observed

    def observe(self, ego: EgoState, sensed: Sensed, time_s: float) -> EgoState:
        """The ego as SUMO moved it: centre of gravity ``cg_to_front_m`` behind the front bumper,
        math yaw, speed along the heading (vy = 0), yaw rate and acceleration by finite
        differences from the previous observation (0 at the first); and SUMO's leader of it."""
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
        self._leader = sensed.ego_leader
        return EgoState(x, y, yaw, v, 0.0, yaw_rate, ax)

    def decide(self, snap: Snapshot) -> Decision:
        """Kinematic steering from the observed yaw rate, a_y = v r; the focus vehicle is SUMO's
        leader of the ego (following while in lane keeping and below the desired speed)."""
        ego = snap.ego
        ay = ego.vx_mps * ego.yaw_rate_rps
        steer = math.atan(self.wheelbase_m * ego.yaw_rate_rps / max(ego.vx_mps, 1.0))
        lane = self.road.lane_of(ego.y_m)
        _, half_w = half_extents(ego.yaw_rad, self.length_m, self.width_m)
        mode = LK if self.road.inside_lane(lane, ego.y_m, float(half_w)) else LC
        following = (bool(self._leader) and mode == LK
                     and below_desired(ego.vx_mps, snap.desired_speed_mps))
        return Decision(steer_rad=steer, ax_mps2=ego.ax_mps2, ay_mps2=ay, ref_x_m=math.nan,
                        ref_y_m=math.nan, target_speed_mps=snap.desired_speed_mps, mode=mode,
                        focus_id=self._leader, following=following,
                        emergency=ego.ax_mps2 <= -self.brake_max_mps2)

    def move(self, ego: EgoState, decision: Decision) -> None:
        """SUMO moves the ego itself in its step."""
        return None


def make_driver(params: Params, planner_kind: str, options: Mapping[str, Any], frame: RoadFrame,
                dt_s: float, watch: Stopwatch) -> Driver:
    """The driver for a scenario's ``planner.kind`` and ``planner.options`` on the road of
    ``frame``."""
    if planner_kind == "sumo":
        return SumoDriver(params, frame.road, watch)
    if planner_kind == "careful_driver":
        return CarefulStackDriver(params, frame, dt_s, watch)
    kind = load_kind(planner_kind)
    built = kind.build(params, dt_s, options)
    return built if kind.drives else StackDriver(params, built, frame, dt_s, watch)

