"""The SUMO side of the co-simulation, and the only module that imports libsumo/traci.

Headless runs use libsumo (SUMO in this process: one simulation per process at a time, started and
closed as often as needed, never shared across threads); ``gui=True`` runs sumo-gui through TraCI.
Every conversion goes through :mod:`sumo_apf.sim.frames`: SUMO positions a vehicle by its front-bumper
centre and heads it by the navigational angle (deg, 0 = north, clockwise); we use centres (the
ego: its centre of gravity) and the mathematical yaw.

The bridge starts SUMO, places vehicles, pushes the ego, steps, and reads: per step ONE context
subscription on the ego (all vehicles within ``context_range_m``, the ego included), raw, read
once (:meth:`SumoBridge.context`; :mod:`sumo_apf.sim.sensing` converts it). The ego is pushed with
``moveToXY(keepRoute=2)`` + ``setPreviousSpeed``. SUMO's drivers see the pushed pose in the next
step's decisions: they react to the ego with one step of lag, as to any other vehicle. The
background traffic is :mod:`sumo_apf.sim.traffic`; the episode loop (:mod:`sumo_apf.sim.episode`)
owns the step.

References: TraCI vehicle API https://sumo.dlr.de/docs/TraCI/Change_Vehicle_State.html,
sublane model https://sumo.dlr.de/docs/Simulation/SublaneModel.html,
SSM device https://sumo.dlr.de/docs/Simulation/Output/SSM_Device.html
"""
from __future__ import annotations

import contextlib
import io
import math
import os
import warnings
from dataclasses import dataclass
from pathlib import Path
from typing import Any, ClassVar, NamedTuple

import libsumo
import traci
from libsumo import constants as tc

from sumo_apf.network import NET_FILE, VTYPES_FILE, Network, RoadError, load_network
from sumo_apf.params import Params
from sumo_apf.road_frame import RoadFrame
from sumo_apf.sim.ego_box import lane_boundaries_m, lateral_box
from sumo_apf.sim.frames import front_bumper, nav_angle_deg
from sumo_apf.sumo_paths import binary
from sumo_apf.vehicle.state import EgoState

_SUMO_ERRORS = (libsumo.TraCIException, libsumo.FatalTraCIError,
                traci.TraCIException, traci.FatalTraCIError)
#: the variables of the ego's context subscription (keys of :meth:`SumoBridge.context`'s values)
CONTEXT_VARS = (tc.VAR_POSITION, tc.VAR_ANGLE, tc.VAR_SPEED, tc.VAR_LANE_INDEX,
                tc.VAR_LENGTH, tc.VAR_WIDTH, tc.VAR_TYPE)
POSITION, ANGLE, SPEED, LANE_INDEX, LENGTH, WIDTH, TYPE = CONTEXT_VARS

#: one context read-out: vehicle id -> {variable: value}, the ego included
Context = dict[str, dict[int, Any]]
_GUI_START_RETRIES = 8  # traci.start: connection attempts 1 s apart (its default 60 takes a minute)


#: SUMO's own outputs a run may ask for (``--sumo-output``), and their files
SUMO_OUTPUT_FILES = {"fcd": "fcd.xml", "ssm": "ssm.xml", "collisions": "collisions.xml"}


@dataclass(frozen=True)
class SumoOutputs:
    """SUMO's own XML outputs of one episode (any of :data:`SUMO_OUTPUT_FILES`), written by SUMO
    into ``dir_path``: floating-car data of every vehicle, the ego's SSM conflicts, collisions."""
    kinds: tuple[str, ...]
    dir_path: Path

    def options(self) -> list[str]:
        """SUMO's command-line options that write them."""
        option = {"fcd": "--fcd-output", "ssm": "--device.ssm.file",
                  "collisions": "--collision-output"}
        return [arg for kind in self.kinds
                for arg in (option[kind], str(self.dir_path / SUMO_OUTPUT_FILES[kind]))]


def sumo_version() -> str:
    """SUMO's version as libsumo reports it, e.g. ``1.28.0``."""
    return str(libsumo.simulation.getVersion()[1]).removeprefix("SUMO ").strip()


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
    ego_brake_max_mps2: float  # the ego's brakes, also when SUMO drives it (``sumo``)
    ego_lateral_margin_m: float = 0.0
    ego_margin_within_lanes: bool = False
    gui: bool = False
    net_file: Path = NET_FILE
    route_files: tuple[Path, ...] = ()  # extra route files, loaded after the packaged vtypes
    begin_s: float = 0.0
    outputs: SumoOutputs | None = None
    route: tuple[str, ...] | None = None  # the road's edges (None: the network's one chain)
    gui_args: tuple[str, ...] = ()  # sumo-gui's own options (sim/gui_view.py: window, settings)

    @classmethod
    def from_params(cls, params: Params, step_s: float, seed: int, **kwargs: Any) -> BridgeConfig:
        """The config of ``params.sim`` and the ego's geometry (CG ``a + front overhang`` behind
        the front bumper, ``params.vehicle``)."""
        v = params.vehicle
        return cls(step_s=step_s, seed=seed,
                   lateral_resolution_m=params.sim.lateral_resolution_m,
                   context_range_m=params.sim.context_range_m,
                   ego_length_m=v.length_m, ego_width_m=v.width_m,
                   ego_cg_to_front_m=v.cg_to_front_m, ego_brake_max_mps2=v.brake_max_mps2,
                   ego_lateral_margin_m=params.sim.ego_lateral_margin_m,
                   ego_margin_within_lanes=bool(params.sim.ego_margin_within_lanes), **kwargs)


class TypeInfo(NamedTuple):
    """What the bridge, the traffic and the sensing need of a vType."""
    length_m: float
    min_gap_m: float
    decel_mps2: float
    tau_s: float
    mass_kg: float


@dataclass(frozen=True)
class VehicleSpec:
    """A vehicle to place now, on ``lane`` with its centre at ``x_centre_m`` along the route.
    ``constant``: holds
    speed and lane exactly (speedMode 0, laneChangeMode 0); else an ordinary SUMO driver (Krauss,
    SL2015) whose desired speed is ``speed_mps``. Sizes, deceleration and mass: the vType's where
    None."""
    veh_id: str
    lane: int
    x_centre_m: float
    speed_mps: float
    vtype: str = "car"
    constant: bool = True
    length_m: float | None = None
    width_m: float | None = None
    decel_mps2: float | None = None
    mass_kg: float | None = None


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
           # the device's other options given explicitly (their defaults): SUMO reports each one a
           # vehicle does not supply, in sumo-gui's message window too
           "--device.ssm.thresholds", "3.0 3.0", "--device.ssm.trajectories", "false",
           "--device.ssm.extratime", "5", "--device.ssm.geo", "false",
           "--device.ssm.write-positions", "false", "--device.ssm.write-lane-positions", "false",
           "--device.ssm.exclude-conflict-types", "", "--device.ssm.mdrac.prt", "1",
           # implied by the action step length; explicit, so SUMO does not announce it
           "--step-method.ballistic", "true",
           "--no-warnings", "--no-step-log", "--duration-log.disable"]
    outputs = config.outputs.options() if config.outputs else []
    if "--device.ssm.file" not in outputs:  # the live device.ssm.minTTC only
        outputs += ["--device.ssm.file", os.devnull]
    cmd += outputs
    if config.gui:
        cmd += ["--start", *config.gui_args]
    return cmd


class SumoBridge:
    """One SUMO simulation: vehicles placed, the ego pushed, steps, per-step read-outs.

    A context manager: ``with SumoBridge(cfg) as sumo: ...`` closes SUMO also on errors."""

    _libsumo_open: ClassVar[bool] = False

    def __init__(self, config: BridgeConfig) -> None:
        self.config = config
        self._api: Any = None
        self._ego_id: str | None = None
        self._context: Context | None = None  # this step's read-out, once read
        self._placed = False  # vehicles were placed since the last step (re-subscribe)
        self._pushed: tuple[float, float] | None = None  # speed, acceleration of the pushed ego
        self._type_info: dict[str, TypeInfo] = {}
        self._mass_kg: dict[str, float] = {}  # per-vehicle overrides
        self._decel_mps2: dict[str, float] = {}
        self._lengths: dict[str, float] = {}  # scripted actors' lengths, read once
        self._ego_margin_m = 0.0  # sim.ego_lateral_margin_m for our ego, 0 for a SUMO-driven one
        self._shown_width_m: float | None = None  # the ego's width in SUMO now (sim/ego_box.py)
        self._boundaries_m: tuple[float, ...] = ()  # between the road's lanes (sim/ego_box.py)
        self.route_id = "r_road"
        self.network: Network | None = None  # the road model, read at start
        self.frame: RoadFrame | None = None  # its road frame (sensing converts into it)
        self.n_lanes = 0
        self.road_length_m = 0.0
        self.lane_speed_mps: list[float] = []  # each lane's speed limit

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
        try:
            net = load_network(Path(self.config.net_file), self.config.route)
        except RoadError as e:
            raise SumoError(str(e)) from e
        self.network, self.frame = net, RoadFrame(net.line, net.road)
        self._boundaries_m = lane_boundaries_m(net.road)
        self.n_lanes, self.road_length_m = net.road.n_lanes, net.length_m
        self.lane_speed_mps = list(net.lane_speeds_mps)
        cmd = sumo_command(self.config)
        if self.config.gui:
            label = f"sumo_apf_{id(self)}"
            try:  # traci's own retry messages (one per second, relaunching) are not ours to print
                with warnings.catch_warnings(), contextlib.redirect_stdout(io.StringIO()):
                    warnings.simplefilter("ignore")
                    traci.start(cmd, label=label, numRetries=_GUI_START_RETRIES)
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
            self._api.route.add(self.route_id, list(net.route))
        except _SUMO_ERRORS as e:
            self.close()
            raise SumoError(f"network {self.config.net_file}: {_one_line(e)}") from e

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
    def add_vehicle(self, spec: VehicleSpec) -> None:
        """A vehicle placed now, exactly where ``spec`` says, without insertion checks
        (``moveTo`` right after ``add`` forces it in)."""
        api = self._require()
        veh_id = spec.veh_id
        try:
            length = spec.length_m if spec.length_m is not None else self.vtype_info(spec.vtype).length_m
        except SumoError as e:
            raise SumoError(f"vehicle {veh_id!r}: {e}") from e
        self.insert(veh_id, spec.vtype, spec.lane, spec.x_centre_m + 0.5 * length,
                     spec.speed_mps, spec.length_m, spec.width_m)
        try:
            if spec.decel_mps2 is not None:
                api.vehicle.setDecel(veh_id, spec.decel_mps2)
                self._decel_mps2[veh_id] = spec.decel_mps2
            if spec.constant:
                api.vehicle.setSpeedMode(veh_id, 0)
                api.vehicle.setLaneChangeMode(veh_id, 0)
                api.vehicle.setSpeed(veh_id, spec.speed_mps)
            else:
                api.vehicle.setSpeedFactor(veh_id, spec.speed_mps / self.lane_speed_mps[spec.lane])
        except _SUMO_ERRORS as e:
            raise SumoError(f"vehicle {veh_id!r} rejected: {_one_line(e)}") from e
        if spec.mass_kg is not None:
            self._mass_kg[veh_id] = spec.mass_kg

    def add_ego(self, veh_id: str, lane: int, x_centre_m: float, speed_mps: float,
                driven_by_sumo: bool) -> None:
        """The ego, its centre of gravity (``EgoState.x_m``) at ``x_centre_m`` on ``lane``, with
        the SSM device. ``driven_by_sumo=False``: SUMO does not drive it (speedMode 0,
        laneChangeMode 0; call :meth:`push_ego` every step) and sees it ``ego_lateral_margin_m``
        wider on each side, the margin kept inside the lanes it occupies where
        ``ego_margin_within_lanes`` (:mod:`sumo_apf.sim.ego_box` says why). True (the ``sumo``
        baseline): Krauss/SL2015 drive it, at its true width, with ``speed_mps`` as its maximum
        (desired) speed and the ego's brakes: its deceleration, emergency braking included, is at
        most ``ego_brake_max_mps2`` (the vType's emergencyDecel of 9 m/s² would give SUMO's
        driver better brakes than the car it stands in for)."""
        api = self._require()
        cfg = self.config
        self._ego_margin_m = 0.0 if driven_by_sumo else cfg.ego_lateral_margin_m
        # placed on the lane's centre (insert checks the lane)
        _, width = self._shown_lateral_box(self._road_frame().road.lane_centre_m(lane))
        self.insert(veh_id, "ego", lane, x_centre_m + cfg.ego_cg_to_front_m, speed_mps,
                    cfg.ego_length_m, width)
        try:
            if driven_by_sumo:
                api.vehicle.setMaxSpeed(veh_id, speed_mps)
                api.vehicle.setDecel(veh_id, min(api.vehicle.getDecel(veh_id),
                                                 cfg.ego_brake_max_mps2))
                api.vehicle.setEmergencyDecel(veh_id, cfg.ego_brake_max_mps2)
            else:
                api.vehicle.setSpeedMode(veh_id, 0)
                api.vehicle.setLaneChangeMode(veh_id, 0)
            api.vehicle.subscribeContext(veh_id, tc.CMD_GET_VEHICLE_VARIABLE, cfg.context_range_m,
                                         CONTEXT_VARS)
        except _SUMO_ERRORS as e:
            raise SumoError(f"ego {veh_id!r} rejected: {_one_line(e)}") from e
        self._ego_id, self._shown_width_m = veh_id, width
        self._context, self._placed = None, True  # fresh results only after a step

    def _shown_lateral_box(self, y_m: float) -> tuple[float, float]:
        """(centre offset, width) of the box SUMO is shown of our ego with its centre at ``y_m``."""
        cfg = self.config
        return lateral_box(y_m, cfg.ego_width_m, self._ego_margin_m, self._boundaries_m,
                           cfg.ego_margin_within_lanes, cfg.lateral_resolution_m)

    def _road_frame(self) -> RoadFrame:
        if self.frame is None:
            raise SumoError("SUMO bridge is not started")
        return self.frame

    def insert(self, veh_id: str, vtype: str, lane: int, front_m: float, speed_mps: float,
               length_m: float | None = None, width_m: float | None = None) -> None:
        """add + moveTo: in the network now, front bumper at ``front_m`` along the route (on the
        lane's centre), at ``speed_mps`` (no insertion checks; sizes: the vType's where None)."""
        api = self._require()
        if not (isinstance(lane, int) and 0 <= lane < self.n_lanes):
            raise SumoError(f"vehicle {veh_id!r}: lane {lane!r} not on the road "
                            f"(lanes 0..{self.n_lanes - 1})")
        length = length_m if length_m is not None else self.vtype_info(vtype).length_m
        if not (length <= front_m <= self.road_length_m) or not speed_mps >= 0.0:
            raise SumoError(f"vehicle {veh_id!r}: front bumper at {front_m:.2f} m, length "
                            f"{length:.2f} m, speed {speed_mps} m/s is not on the "
                            f"{self.road_length_m:.0f} m road")
        net = self._network()
        lane_id, pos = net.lane_position(front_m, lane)
        depart_pos = pos if lane_id in net.edges[0].lane_ids else 0.0  # on the route's first edge
        try:
            api.vehicle.add(veh_id, self.route_id, vtype, depart="now", departLane=str(lane),
                            departPos=repr(depart_pos), departSpeed="0")
            if length_m is not None:
                api.vehicle.setLength(veh_id, length_m)
            if width_m is not None:
                api.vehicle.setWidth(veh_id, width_m)
            api.vehicle.moveTo(veh_id, lane_id, pos)
            api.vehicle.setPreviousSpeed(veh_id, speed_mps)
        except _SUMO_ERRORS as e:
            raise SumoError(f"vehicle {veh_id!r} rejected: {_one_line(e)}") from e
        self._context, self._placed = None, True

    def add_timed(self, veh_id: str, vtype: str, lane: int, depart_s: float) -> None:
        """A vehicle entering at the road's start at ``depart_s`` at its desired speed, with
        SUMO's ordinary insertion checks (delayed while the entry has no safe gap)."""
        try:
            self._require().vehicle.add(veh_id, self.route_id, vtype, depart=repr(depart_s),
                                        departLane=str(lane), departPos="base",
                                        departSpeed="desired")
        except _SUMO_ERRORS as e:
            raise SumoError(f"vehicle {veh_id!r} rejected: {_one_line(e)}") from e

    def set_speed_factor(self, veh_id: str, factor: float) -> None:
        """A SUMO driver's desired speed as a multiple of the lane's limit."""
        self._set(self._require().vehicle.setSpeedFactor, veh_id, factor)

    def _set(self, setter: Any, veh_id: str, value: float) -> None:
        """A TraCI setter with SumoError on failure."""
        try:
            setter(veh_id, value)
        except _SUMO_ERRORS as e:
            raise SumoError(f"vehicle {veh_id!r}: {_one_line(e)}") from e

    # ---- scripted actors --------------------------------------------------------------------
    def move_actor(self, veh_id: str, x_m: float, y_m: float, yaw_rad: float,
                   speed_mps: float) -> None:
        """Puts a scripted (constant) actor's centre at (x_m, y_m) heading yaw_rad, applied by the
        next :meth:`step` (moveToXY, keepRoute=2: exact lateral position, any lane) with speed
        ``speed_mps`` (setSpeed: a constant actor has speedMode 0, so SUMO reports exactly this
        speed after the step); SUMO's drivers see it like any vehicle."""
        api = self._require()
        length = self._actor_length(veh_id)
        xf, yf = front_bumper(x_m, y_m, yaw_rad, 0.5 * length)
        try:
            api.vehicle.moveToXY(veh_id, "", -1, xf, yf, nav_angle_deg(yaw_rad), 2)
            api.vehicle.setSpeed(veh_id, speed_mps)
        except _SUMO_ERRORS as e:
            raise SumoError(f"cannot move actor {veh_id!r}: {_one_line(e)}") from e

    def _actor_length(self, veh_id: str) -> float:
        length = self._lengths.get(veh_id)
        if length is None:
            try:
                length = self._lengths[veh_id] = self._require().vehicle.getLength(veh_id)
            except _SUMO_ERRORS as e:
                raise SumoError(f"actor {veh_id!r}: {_one_line(e)}") from e
        return length

    def change_lane(self, veh_id: str, lane: int, lateral_speed_mps: float,
                    duration_s: float) -> None:
        """Asks a SUMO-driven actor to change to ``lane`` (and stay there for ``duration_s``) at
        up to ``lateral_speed_mps`` (changeLane, setMaxSpeedLat; SL2015 keeps its safety rules)."""
        api = self._require()
        try:
            api.vehicle.setMaxSpeedLat(veh_id, lateral_speed_mps)
            api.vehicle.changeLane(veh_id, lane, duration_s)
        except _SUMO_ERRORS as e:
            raise SumoError(f"actor {veh_id!r} lane change: {_one_line(e)}") from e

    def change_speed(self, veh_id: str, speed_mps: float, duration_s: float) -> None:
        """Asks a SUMO-driven actor to go linearly to ``speed_mps`` within ``duration_s``
        (slowDown, which also speeds up); call :meth:`hold_speed` when it is done."""
        self._set_two(self._require().vehicle.slowDown, veh_id, speed_mps, duration_s)

    def hold_speed(self, veh_id: str, speed_mps: float) -> None:
        """A SUMO-driven actor keeps ``speed_mps`` from now on (setSpeed; still collision-free)."""
        self._set(self._require().vehicle.setSpeed, veh_id, speed_mps)

    def _set_two(self, setter: Any, veh_id: str, a: float, b: float) -> None:
        try:
            setter(veh_id, a, b)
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
        # SUMO's lateral position is that of the pushed front bumper; the shown box's centre
        # line is it shifted across the road (sim/ego_box.py), in the road frame
        frame = self._road_frame()
        x_road, y_road, _ = frame.point(xf, yf, state.yaw_rad)
        offset, width = self._shown_lateral_box(y_road)
        if offset:
            xf, yf = frame.to_network_point(x_road, y_road + offset)
        try:
            if self._shown_width_m is None or abs(width - self._shown_width_m) > 1e-4:
                api.vehicle.setWidth(self._ego_id, width)
                self._shown_width_m = width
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
        self._context, self._placed = None, False

    @property
    def time_s(self) -> float:
        """SUMO's simulation time."""
        return self._require().simulation.getTime()

    def context(self) -> Context:
        """The ego's context subscription (every vehicle within ``context_range_m``, the ego
        included), read once per step; empty before the ego exists or after it left. Vehicles
        placed since the last step are read by getters (re-subscribing would read at once, but
        until a step libsumo's results may still hold the previous simulation of this process:
        vehicles that no longer exist, stale positions)."""
        if self._context is None:
            ctx: Context = {}
            if self._ego_id is not None:
                try:
                    if self._placed:
                        ctx = self._read_directly()
                    else:
                        ctx = self._require().vehicle.getContextSubscriptionResults(self._ego_id)
                except _SUMO_ERRORS:
                    ctx = {}  # the ego has left the network
            self._context = ctx
        return self._context

    def _read_directly(self) -> Context:
        """The subscription's variables by getters, for the vehicles within range now."""
        v = self._require().vehicle
        getters = {POSITION: v.getPosition, ANGLE: v.getAngle, SPEED: v.getSpeed,
                   LANE_INDEX: v.getLaneIndex, LENGTH: v.getLength, WIDTH: v.getWidth,
                   TYPE: v.getTypeID}
        ex, ey = v.getPosition(self._ego_id)
        ctx = {}
        for vid in v.getIDList():
            x, y = v.getPosition(vid)
            if math.hypot(x - ex, y - ey) <= self.config.context_range_m:
                ctx[vid] = {var: get(vid) for var, get in getters.items()}
        return ctx

    @property
    def ego_id(self) -> str | None:
        """The ego's id once added."""
        return self._ego_id

    def vtype_info(self, vtype: str) -> TypeInfo:
        """Length, minGap, decel, tau and mass of a vType, read from SUMO once."""
        info = self._type_info.get(vtype)
        if info is None:
            t = self._require().vehicletype
            try:
                info = TypeInfo(t.getLength(vtype), t.getMinGap(vtype), t.getDecel(vtype),
                                t.getTau(vtype), t.getMass(vtype))
            except _SUMO_ERRORS as e:
                raise SumoError(f"unknown vType {vtype!r}") from e
            self._type_info[vtype] = info
        return info

    def mass_and_decel(self, veh_id: str, vtype: str) -> tuple[float, float]:
        """A vehicle's mass and braking deceleration: its own where placed with them, else its
        vType's."""
        info = self.vtype_info(vtype)
        return (self._mass_kg.get(veh_id, info.mass_kg),
                self._decel_mps2.get(veh_id, info.decel_mps2))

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

    def ego_leader(self) -> str | None:
        """The vehicle SUMO's car-following model of the ego responds to now (``getLeader``
        within the ego's brake gap), or None."""
        try:
            found = self._require().vehicle.getLeader(self._ego_id, 0.0)
        except _SUMO_ERRORS:
            return None
        return found[0] if found and found[0] else None

    @property
    def connection(self) -> Any:
        """The running simulation's TraCI connection (libsumo or sumo-gui), for the gui view."""
        return self._require()

    def present_ids(self) -> list[str]:
        """Every vehicle in the network now."""
        return list(self._require().vehicle.getIDList())

    def actor_speed_mps(self, veh_id: str) -> float:
        """A vehicle's current speed."""
        try:
            return self._require().vehicle.getSpeed(veh_id)
        except _SUMO_ERRORS as e:
            raise SumoError(f"vehicle {veh_id!r}: {_one_line(e)}") from e

    def actor_present(self, veh_id: str) -> bool:
        """True while ``veh_id`` is in the network."""
        return veh_id in self._require().vehicle.getIDList()

    def _network(self) -> Network:
        if self.network is None:
            raise SumoError("SUMO bridge is not started")
        return self.network

    def _require(self) -> Any:
        if self._api is None:
            raise SumoError("SUMO bridge is not started")
        return self._api


def _one_line(e: BaseException) -> str:
    """An exception's message on one line."""
    return " ".join(str(e).split()) or type(e).__name__
