"""The SUMO side of the co-simulation, and the only module that imports libsumo/traci.

Headless runs use libsumo (SUMO in this process: one simulation per process at a time, started and
closed as often as needed, never shared across threads); ``gui=True`` runs sumo-gui through TraCI.
Every conversion goes through :mod:`sumo_apf.sim.frames`: SUMO positions a vehicle by its front-bumper
centre and heads it by the navigational angle (deg, 0 = north, clockwise); we use centres (the
ego: its centre of gravity) and the mathematical yaw.

Per step the bridge reads ONE context subscription on the ego (all vehicles within
``context_range_m``, the ego included) and converts it once; the ego is pushed with
``moveToXY(keepRoute=2)`` + ``setPreviousSpeed``. SUMO's drivers see the pushed pose in the next
step's decisions: they react to the ego with one step of lag, as to any other vehicle.

References: TraCI vehicle API https://sumo.dlr.de/docs/TraCI/Change_Vehicle_State.html,
sublane model https://sumo.dlr.de/docs/Simulation/SublaneModel.html,
SSM device https://sumo.dlr.de/docs/Simulation/Output/SSM_Device.html,
Krauss model: S. Krauss, Microscopic modeling of traffic flow: investigation of collision free
vehicle dynamics, DLR-Forschungsbericht 98-08, 1998;
https://sumo.dlr.de/docs/Car-Following-Models/Krauss.html
"""
from __future__ import annotations

import math
import os
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path
from typing import Any, ClassVar, NamedTuple, Sequence

import libsumo
import numpy as np
import traci
from libsumo import constants as tc

from sumo_apf.sim.frames import centre_from_front, front_bumper, nav_angle_deg, yaw_rad
from sumo_apf.params import Params
from sumo_apf.sim.network import NET_FILE, VTYPES_FILE
from sumo_apf.sim.sumo_paths import binary
from sumo_apf.snapshot import Obstacle
from sumo_apf.vehicle.state import EgoState

_SUMO_ERRORS = (libsumo.TraCIException, libsumo.FatalTraCIError,
                traci.TraCIException, traci.FatalTraCIError)
_CONTEXT_VARS = (tc.VAR_POSITION, tc.VAR_ANGLE, tc.VAR_SPEED, tc.VAR_LANE_INDEX,
                 tc.VAR_LENGTH, tc.VAR_WIDTH, tc.VAR_TYPE)
_SPEED_CLIP_STD = 2.0  # background speeds: a normal truncated at +-2 standard deviations


class SumoError(RuntimeError):
    """SUMO failed to start, rejected a vehicle, or lost the ego; the message is one line."""


@dataclass(frozen=True)
class BridgeConfig:
    """How to start SUMO. Build it with :meth:`from_params` so the values stay those of Params."""
    step_s: float
    seed: int
    lateral_resolution_m: float
    context_range_m: float
    ego_length_m: float
    ego_width_m: float
    ego_cg_to_front_m: float
    ego_lateral_margin_m: float = 0.0
    gui: bool = False
    net_file: Path = NET_FILE
    route_files: tuple[Path, ...] = ()  # extra route files, loaded after routes/vtypes.rou.xml
    begin_s: float = 0.0
    edge_id: str = "road"

    @classmethod
    def from_params(cls, params: Params, step_s: float, seed: int, **kwargs: Any) -> BridgeConfig:
        """The config of ``params.sim`` and the ego's geometry (CG ``a + front overhang`` behind
        the front bumper, ``params.vehicle``)."""
        v = params.vehicle
        return cls(step_s=step_s, seed=seed,
                   lateral_resolution_m=params.sim.lateral_resolution_m,
                   context_range_m=params.sim.context_range_m,
                   ego_length_m=v.length_m, ego_width_m=v.width_m,
                   ego_cg_to_front_m=v.cg_to_front_m,
                   ego_lateral_margin_m=params.sim.ego_lateral_margin_m, **kwargs)


class _TypeInfo(NamedTuple):
    """What the bridge needs of a vType."""
    length_m: float
    min_gap_m: float
    decel_mps2: float
    tau_s: float
    mass_kg: float


class VehicleRow(NamedTuple):
    """One SUMO vehicle as actors.csv wants it: centre, math yaw, lane index, size."""
    id: str
    x_m: float
    y_m: float
    yaw_rad: float
    speed_mps: float
    lane_index: int
    length_m: float
    width_m: float


def sumo_command(config: BridgeConfig) -> list[str]:
    """The SUMO command line of ``config``."""
    routes = ",".join(str(p) for p in (VTYPES_FILE, *config.route_files))
    cmd = [str(binary("sumo-gui" if config.gui else "sumo")),
           "--net-file", str(config.net_file), "--route-files", routes,
           "--begin", repr(config.begin_s), "--step-length", repr(config.step_s),
           # drivers decide every step, so they see the pushed ego with exactly one step of lag
           "--default.action-step-length", repr(config.step_s),
           "--seed", str(config.seed),
           "--lateral-resolution", repr(config.lateral_resolution_m),
           # teleporting misses remote-controlled vehicles; count physical contact only
           "--collision.action", "warn", "--collision.mingap-factor", "0",
           "--time-to-teleport", "-1",
           # SSM device of the ego (vType param has.ssm.device); its live device.ssm.minTTC holds
           # TTCs above the (default 3 s) output threshold too
           "--device.ssm.measures", "TTC DRAC",
           "--device.ssm.range", repr(config.context_range_m),
           "--device.ssm.file", os.devnull,
           "--no-warnings", "--no-step-log", "--duration-log.disable"]
    if config.gui:  # play at about real time
        cmd += ["--start", "--quit-on-end", "--delay", repr(1000.0 * config.step_s)]
    return cmd


def krauss_safe_speed_mps(gap_m: float, leader_speed_mps: float, decel_mps2: float,
                          tau_s: float) -> float:
    """Krauss's safe speed behind a leader at net gap ``gap_m``, both braking at ``decel_mps2``
    after a reaction time ``tau_s`` (SUMO's MSCFModel::maximumSafeFollowSpeed, Euler update):
    v tau + v^2 / 2b = g + v_l^2 / 2b, i.e. v_safe = -b tau + sqrt((b tau)^2 + v_l^2 + 2 b g)."""
    bt = decel_mps2 * tau_s
    gap_m = max(gap_m, 0.0)
    return max(0.0, -bt + math.sqrt(bt * bt + leader_speed_mps ** 2 + 2.0 * decel_mps2 * gap_m))


class SumoBridge:
    """One SUMO simulation: actors, background traffic, the ego, and per-step read-outs.

    A context manager: ``with SumoBridge(cfg) as sumo: ...`` closes SUMO also on errors."""

    _libsumo_open: ClassVar[bool] = False

    def __init__(self, config: BridgeConfig) -> None:
        self.config = config
        self._api: Any = None
        self._ego_id: str | None = None
        self._stale = True  # the per-step read-out must be refreshed
        self._placed = False  # vehicles were placed since the last step (re-subscribe)
        self._rows: list[VehicleRow] = []
        self._types: dict[str, str] = {}
        self._ego_raw: dict[int, Any] | None = None
        self._obstacles: tuple[Obstacle, ...] | None = None
        self._ego_state: EgoState | None = None
        self._ego_prev: tuple[float, float, float] | None = None  # time, yaw, speed
        self._pushed: tuple[float, float] | None = None  # speed, acceleration of the pushed ego
        self._type_info: dict[str, _TypeInfo] = {}
        self._mass_kg: dict[str, float] = {}  # per-vehicle overrides
        self._decel_mps2: dict[str, float] = {}
        self._route_id = "r_" + config.edge_id
        self.n_lanes = 0
        self.road_length_m = 0.0
        self._lane_speed_mps: list[float] = []

    # ---- life cycle -------------------------------------------------------------------------
    def __enter__(self) -> SumoBridge:
        self.start()
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def start(self) -> None:
        """Starts SUMO (libsumo, or sumo-gui via TraCI) and reads the road."""
        if self._api is not None:
            raise SumoError("SUMO bridge already started")
        _check_net(Path(self.config.net_file), self.config.edge_id)
        cmd = sumo_command(self.config)
        if self.config.gui:
            label = f"sumo_apf_{id(self)}"
            try:
                traci.start(cmd, label=label)
            except (*_SUMO_ERRORS, OSError) as e:
                raise SumoError(f"sumo-gui failed to start: {_one_line(e)}") from e
            self._api = traci.getConnection(label)
        else:
            if SumoBridge._libsumo_open:
                raise SumoError("a libsumo simulation is already open in this process")
            try:
                libsumo.start(cmd)
            except _SUMO_ERRORS as e:
                raise SumoError(f"SUMO failed to start with {self.config.net_file}: "
                                f"{_one_line(e)} (see SUMO's message on stderr)") from e
            SumoBridge._libsumo_open = True
            self._api = libsumo
        try:
            edge = self.config.edge_id
            self.n_lanes = self._api.edge.getLaneNumber(edge)
            self.road_length_m = self._api.lane.getLength(f"{edge}_0")
            self._lane_speed_mps = [self._api.lane.getMaxSpeed(f"{edge}_{i}")
                                    for i in range(self.n_lanes)]
            self._api.route.add(self._route_id, [edge])
        except _SUMO_ERRORS as e:
            self.close()
            raise SumoError(f"network {self.config.net_file} has no edge "
                            f"{self.config.edge_id!r}: {_one_line(e)}") from e

    def close(self) -> None:
        """Ends the simulation; safe to call twice and after errors."""
        api, self._api = self._api, None
        if api is None:
            return
        try:
            api.close()
        except _SUMO_ERRORS:
            pass
        finally:
            if api is libsumo:
                SumoBridge._libsumo_open = False

    # ---- vehicles ---------------------------------------------------------------------------
    def add_vehicle(self, veh_id: str, lane: int, x_centre_m: float, speed_mps: float, vtype: str,
                    constant: bool, length_m: float | None = None, width_m: float | None = None,
                    decel_mps2: float | None = None, mass_kg: float | None = None) -> None:
        """A vehicle on ``lane`` with its centre at ``x_centre_m``, now, without insertion
        checks (``moveTo`` right after ``add`` forces it in). ``constant``: holds speed and lane
        exactly (speedMode 0, laneChangeMode 0); else an ordinary SUMO driver (Krauss, SL2015)
        whose desired speed is ``speed_mps``."""
        api = self._require()
        try:
            length = length_m if length_m is not None else self._info(vtype).length_m
        except SumoError as e:
            raise SumoError(f"vehicle {veh_id!r}: {e}") from e
        self._insert(veh_id, vtype, lane, x_centre_m + 0.5 * length, speed_mps, length_m, width_m)
        try:
            if decel_mps2 is not None:
                api.vehicle.setDecel(veh_id, decel_mps2)
                self._decel_mps2[veh_id] = decel_mps2
            if constant:
                api.vehicle.setSpeedMode(veh_id, 0)
                api.vehicle.setLaneChangeMode(veh_id, 0)
                api.vehicle.setSpeed(veh_id, speed_mps)
            else:
                api.vehicle.setSpeedFactor(veh_id, speed_mps / self._lane_speed_mps[lane])
        except _SUMO_ERRORS as e:
            raise SumoError(f"vehicle {veh_id!r} rejected: {_one_line(e)}") from e
        if mass_kg is not None:
            self._mass_kg[veh_id] = mass_kg

    def add_ego(self, veh_id: str, lane: int, x_centre_m: float, speed_mps: float,
                driven_by_sumo: bool) -> None:
        """The ego, its centre of gravity (``EgoState.x_m``) at ``x_centre_m`` on ``lane``, with
        the SSM device. ``driven_by_sumo=False``: SUMO does not drive it (speedMode 0,
        laneChangeMode 0; call :meth:`push_ego` every step) and sees it ``ego_lateral_margin_m``
        wider on each side: SL2015's drivers keep no lateral gap from a vehicle with which they
        share no sublane, and SUMO places our ego anywhere across its lane (their own cars
        keep to their lane's centre), so without the margin they pass it within centimetres.
        True (the ``sumo`` baseline): Krauss/SL2015 drive it, at its true width, with
        ``speed_mps`` as its maximum (desired) speed."""
        api = self._require()
        cfg = self.config
        width = cfg.ego_width_m + (0.0 if driven_by_sumo else 2.0 * cfg.ego_lateral_margin_m)
        self._insert(veh_id, "ego", lane, x_centre_m + cfg.ego_cg_to_front_m, speed_mps,
                     cfg.ego_length_m, width)
        try:
            if driven_by_sumo:
                api.vehicle.setMaxSpeed(veh_id, speed_mps)
            else:
                api.vehicle.setSpeedMode(veh_id, 0)
                api.vehicle.setLaneChangeMode(veh_id, 0)
            api.vehicle.subscribeContext(veh_id, tc.CMD_GET_VEHICLE_VARIABLE, cfg.context_range_m,
                                         _CONTEXT_VARS)
            if cfg.gui:
                api.gui.trackVehicle("View #0", veh_id)
        except _SUMO_ERRORS as e:
            raise SumoError(f"ego {veh_id!r} rejected: {_one_line(e)}") from e
        self._ego_id = veh_id
        self._stale = self._placed = True  # fresh results only after a step

    def add_background_traffic(self, flow_vph_per_lane: float, speed_mean_mps: float,
                               speed_std_mps: float, rng: np.random.Generator, duration_s: float,
                               ego_x_m: float, keep_clear_m: float,
                               occupied_m: Sequence[tuple[float, float]] = (),
                               vtype: str = "car") -> int:
        """Random traffic on every lane at ``flow_vph_per_lane``; returns the number of vehicles
        scheduled. Reproducible from ``rng`` (and SUMO's seed for the drivers' dawdling).

        Each vehicle's desired speed is drawn from N(mean, std) truncated at +-2 std. Time
        headways h are a shifted exponential with mean 3600/q and a minimum of Krauss's
        steady-state headway tau + (length + minGap)/v.
        Pre-fill (t = now): along each lane at spacings v*h, i.e. at density q / v (flow = density x
        speed), so the ego meets traffic from the start; nobody within ``keep_clear_m`` of the ego
        (``ego_x_m``) or of an ``occupied_m`` interval [x_lo, x_hi] (the scenario actors), on any
        lane; speeds lowered to Krauss's safe speed behind the vehicle ahead.
        Inflow (t in (now, now + duration_s]): at x = 0 with SUMO's ordinary insertion checks at
        the desired speed. Both cap the density: the pre-fill at the Krauss steady-state capacity
        (mean headway below the minimum), the inflow where SUMO finds no safe gap at the entry and
        delays the insertion; report the realised density (metrics.density_veh_per_km), not q.
        """
        api = self._require()
        if flow_vph_per_lane <= 0.0:
            return 0
        length, min_gap, decel, tau, _ = self._info(vtype)
        mean_h = 3600.0 / flow_vph_per_lane
        lo = max(speed_mean_mps - _SPEED_CLIP_STD * speed_std_mps, 0.0)
        hi = speed_mean_mps + _SPEED_CLIP_STD * speed_std_mps

        def speed() -> float:
            return float(min(max(rng.normal(speed_mean_mps, speed_std_mps), lo), hi))

        def headway(v: float) -> float:
            h_min = tau + (length + min_gap) / max(v, 1e-3)
            return h_min + (float(rng.exponential(mean_h - h_min)) if mean_h > h_min else 0.0)

        clear = [(ego_x_m - keep_clear_m, ego_x_m + keep_clear_m)]
        clear += [(a - keep_clear_m, b + keep_clear_m) for a, b in occupied_m]
        n = 0
        for lane in range(self.n_lanes):
            limit = self._lane_speed_mps[lane]
            front = self.road_length_m - float(rng.uniform(0.0, speed_mean_mps * mean_h))
            leader: tuple[float, float] | None = None  # rear x, speed of the last placed vehicle
            k = 0
            while True:
                v_des = speed()
                if k > 0:
                    front -= max(v_des * headway(v_des), length + min_gap)
                if front - length < 0.0:
                    break
                v = v_des
                if leader is not None:
                    gap = leader[0] - front - min_gap
                    v = min(v, krauss_safe_speed_mps(gap, leader[1], decel, tau))
                if not any(a < front and front - length < b for a, b in clear):
                    vid = f"pf{lane}.{k}"
                    self._insert(vid, vtype, lane, front, v, None, None)
                    self._set(api.vehicle.setSpeedFactor, vid, v_des / limit)
                    leader = (front - length, v)
                    n += 1
                k += 1
        now = self.time_s
        for lane in range(self.n_lanes):
            limit = self._lane_speed_mps[lane]
            t, k = 0.0, 0
            while True:
                v_des = speed()
                t += headway(v_des)
                if t > duration_s:
                    break
                vid = f"bg{lane}.{k}"
                try:
                    api.vehicle.add(vid, self._route_id, vtype, depart=repr(now + t),
                                    departLane=str(lane), departPos="base", departSpeed="desired")
                except _SUMO_ERRORS as e:
                    raise SumoError(f"background vehicle {vid!r} rejected: {_one_line(e)}") from e
                self._set(api.vehicle.setSpeedFactor, vid, v_des / limit)
                n += 1
                k += 1
        return n

    def _insert(self, veh_id: str, vtype: str, lane: int, front_m: float, speed_mps: float,
                length_m: float | None, width_m: float | None) -> None:
        """add + moveTo: in the network now, front bumper at ``front_m``, at ``speed_mps``."""
        api = self._require()
        if not (isinstance(lane, int) and 0 <= lane < self.n_lanes):
            raise SumoError(f"vehicle {veh_id!r}: lane {lane!r} not on the road "
                            f"(lanes 0..{self.n_lanes - 1})")
        length = length_m if length_m is not None else self._info(vtype).length_m
        if not (length <= front_m <= self.road_length_m) or not speed_mps >= 0.0:
            raise SumoError(f"vehicle {veh_id!r}: front bumper at {front_m:.2f} m, length "
                            f"{length:.2f} m, speed {speed_mps} m/s is not on the "
                            f"{self.road_length_m:.0f} m road")
        try:
            api.vehicle.add(veh_id, self._route_id, vtype, depart="now", departLane=str(lane),
                            departPos=repr(front_m), departSpeed="0")
            if length_m is not None:
                api.vehicle.setLength(veh_id, length_m)
            if width_m is not None:
                api.vehicle.setWidth(veh_id, width_m)
            api.vehicle.moveTo(veh_id, f"{self.config.edge_id}_{lane}", front_m)
            api.vehicle.setPreviousSpeed(veh_id, speed_mps)
        except _SUMO_ERRORS as e:
            raise SumoError(f"vehicle {veh_id!r} rejected: {_one_line(e)}") from e
        self._stale = self._placed = True

    def _set(self, setter: Any, veh_id: str, value: float) -> None:
        """A TraCI setter with SumoError on failure."""
        try:
            setter(veh_id, value)
        except _SUMO_ERRORS as e:
            raise SumoError(f"vehicle {veh_id!r}: {_one_line(e)}") from e

    # ---- the loop ---------------------------------------------------------------------------
    def push_ego(self, state: EgoState) -> None:
        """Puts the ego where our dynamics moved it, applied by the next :meth:`step`: front
        bumper, navigational angle, keepRoute=2 (exact lateral position, any lane). SUMO sets
        the ego's speed to displacement / step in that step; right after it, :meth:`step` sets
        our speed and acceleration (setPreviousSpeed), which the drivers use in their next
        decisions, together with this pose (one step of lag)."""
        api = self._require()
        xf, yf = front_bumper(state.x_m, state.y_m, state.yaw_rad, self.config.ego_cg_to_front_m)
        try:
            api.vehicle.moveToXY(self._ego_id, "", -1, xf, yf, nav_angle_deg(state.yaw_rad), 2)
        except _SUMO_ERRORS as e:
            raise SumoError(f"cannot move the ego {self._ego_id!r}: {_one_line(e)}") from e
        self._pushed = (state.speed_mps, state.ax_mps2)

    def step(self) -> None:
        """One SUMO step (simulationStep), then the pushed ego's own speed."""
        api = self._require()
        try:
            api.simulationStep()
            if self._pushed is not None:
                api.vehicle.setPreviousSpeed(self._ego_id, *self._pushed)
        except _SUMO_ERRORS as e:
            raise SumoError(f"SUMO step failed: {_one_line(e)}") from e
        self._pushed = None
        self._stale, self._placed = True, False

    @property
    def time_s(self) -> float:
        """SUMO's simulation time."""
        return self._require().simulation.getTime()

    def _refresh(self) -> None:
        """Reads the ego's context subscription once per step; (re-)subscribing reads it at once,
        so vehicles placed since the last step are seen before the next one."""
        if not self._stale:
            return
        self._stale = False
        self._obstacles = self._ego_state = self._ego_raw = None
        self._rows, self._types = [], {}
        if self._ego_id is None:
            return
        api = self._require()
        try:
            if self._placed:
                ctx = self._read_directly()
                self._placed = False
            else:
                ctx = api.vehicle.getContextSubscriptionResults(self._ego_id)
        except _SUMO_ERRORS:
            ctx = {}  # the ego has left the network
        for vid, d in ctx.items():
            if vid == self._ego_id:
                self._ego_raw = d
                continue
            x, y = d[tc.VAR_POSITION]
            yaw = yaw_rad(d[tc.VAR_ANGLE])
            length = d[tc.VAR_LENGTH]
            cx, cy = centre_from_front(x, y, yaw, length)
            self._rows.append(VehicleRow(vid, cx, cy, yaw, d[tc.VAR_SPEED], d[tc.VAR_LANE_INDEX],
                                         length, d[tc.VAR_WIDTH]))
            self._types[vid] = d[tc.VAR_TYPE]

    def _read_directly(self) -> dict[str, dict[int, Any]]:
        """The subscription's variables by getters, for vehicles placed since the last step:
        until a step refreshes them, libsumo's subscription results may still hold the previous
        simulation of this process (vehicles that no longer exist, stale positions)."""
        v = self._require().vehicle
        getters = {tc.VAR_POSITION: v.getPosition, tc.VAR_ANGLE: v.getAngle,
                   tc.VAR_SPEED: v.getSpeed, tc.VAR_LANE_INDEX: v.getLaneIndex,
                   tc.VAR_LENGTH: v.getLength, tc.VAR_WIDTH: v.getWidth, tc.VAR_TYPE: v.getTypeID}
        ex, ey = v.getPosition(self._ego_id)
        ctx = {}
        for vid in v.getIDList():
            x, y = v.getPosition(vid)
            if math.hypot(x - ex, y - ey) <= self.config.context_range_m:
                ctx[vid] = {var: get(vid) for var, get in getters.items()}
        return ctx

    def obstacles(self) -> tuple[Obstacle, ...]:
        """Every vehicle within ``context_range_m`` of the ego (the ego excluded): centre, math
        yaw, earth-frame velocity along its heading, size, mass and braking deceleration."""
        self._refresh()
        if self._obstacles is None:
            obs = []
            for r in self._rows:
                info = self._info(self._types[r.id])
                c, s = math.cos(r.yaw_rad), math.sin(r.yaw_rad)
                obs.append(Obstacle(r.id, r.x_m, r.y_m, r.speed_mps * c, r.speed_mps * s,
                                    r.length_m, r.width_m, self._mass_kg.get(r.id, info.mass_kg),
                                    r.yaw_rad, self._decel_mps2.get(r.id, info.decel_mps2)))
            self._obstacles = tuple(obs)
        return self._obstacles

    def vehicles(self) -> list[VehicleRow]:
        """The vehicles of the subscription (the ego excluded), for actors.csv."""
        self._refresh()
        return list(self._rows)

    def _info(self, vtype: str) -> _TypeInfo:
        """Length, minGap, decel, tau and mass of a vType, read from SUMO once."""
        info = self._type_info.get(vtype)
        if info is None:
            t = self._require().vehicletype
            try:
                info = _TypeInfo(t.getLength(vtype), t.getMinGap(vtype), t.getDecel(vtype),
                                 t.getTau(vtype), t.getMass(vtype))
            except _SUMO_ERRORS as e:
                raise SumoError(f"unknown vType {vtype!r}") from e
            self._type_info[vtype] = info
        return info

    def ego_state_from_sumo(self) -> EgoState:
        """The ego as SUMO moved it (the ``sumo`` baseline): centre of gravity ``ego_cg_to_front_m``
        behind the front bumper, math yaw, speed along the heading (vy = 0), yaw rate and
        acceleration from the previous step's values (0 at the first read)."""
        self._refresh()
        if self._ego_state is None:
            d = self._ego_raw
            if d is None:
                raise SumoError(f"the ego {self._ego_id!r} is not in the simulation")
            t = self.time_s
            xf, yf = d[tc.VAR_POSITION]
            yaw = yaw_rad(d[tc.VAR_ANGLE])
            v = d[tc.VAR_SPEED]
            x, y = front_bumper(xf, yf, yaw, -self.config.ego_cg_to_front_m)
            yaw_rate = ax = 0.0
            if self._ego_prev is not None and t > self._ego_prev[0]:
                dt = t - self._ego_prev[0]
                dyaw = math.remainder(yaw - self._ego_prev[1], math.tau)
                yaw_rate, ax = dyaw / dt, (v - self._ego_prev[2]) / dt
            self._ego_prev = (t, yaw, v)
            self._ego_state = EgoState(x, y, yaw, v, 0.0, yaw_rate, ax)
        return self._ego_state

    # ---- read-outs --------------------------------------------------------------------------
    def vehicle_count(self) -> int:
        """All vehicles in the network now (the ego included)."""
        return self._require().vehicle.getIDCount()

    def collisions(self) -> list[tuple[str, str]]:
        """(collider, victim) of SUMO's collisions in the last step."""
        return [(c.collider, c.victim) for c in self._require().simulation.getCollisions()]

    def ssm_min_ttc_s(self) -> float | None:
        """The SSM device's minimum TTC of the ego so far; None while it logged none."""
        try:
            text = self._require().vehicle.getParameter(self._ego_id, "device.ssm.minTTC")
            value = float(text)
        except (ValueError, *_SUMO_ERRORS):
            return None
        return value if math.isfinite(value) and value >= 0.0 else None

    def actor_present(self, veh_id: str) -> bool:
        """True while ``veh_id`` is in the network."""
        return veh_id in self._require().vehicle.getIDList()

    def _require(self) -> Any:
        if self._api is None:
            raise SumoError("SUMO bridge is not started")
        return self._api


def _check_net(net_file: Path, edge_id: str) -> None:
    """SumoError unless ``net_file`` is a network with lanes on ``edge_id``: libsumo 1.28
    crashes the process (segfault) on a truncated or empty network instead of raising."""
    if not net_file.is_file():
        raise SumoError(f"SUMO network not found: {net_file}")
    try:
        root = ET.parse(net_file).getroot()
    except ET.ParseError as e:
        raise SumoError(f"SUMO network {net_file} is not valid XML: {e}") from e
    edge = next((e for e in root.iter("edge") if e.get("id") == edge_id), None)
    if root.tag != "net" or edge is None or edge.find("lane") is None:
        raise SumoError(f"{net_file} is not a SUMO network with lanes on edge {edge_id!r}")


def _one_line(e: BaseException) -> str:
    """An exception's message on one line."""
    return " ".join(str(e).split()) or type(e).__name__
