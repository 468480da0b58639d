"""The episode's record: preallocated per-step arrays of the ego's trajectory (SI: angles in
radians, reported in degrees), the safety assessment of every step, and the vehicles sensed,
turned into the trajectory and actors tables at the end."""
from __future__ import annotations

from typing import Any

import numpy as np

from sumo_apf.analysis import conflicts
from sumo_apf.io import report
from sumo_apf.planner_api import Decision
from sumo_apf.road_frame import RoadFrame
from sumo_apf.sim.safety_check import Assessment
from sumo_apf.sim.sensing import VehicleRow
from sumo_apf.vehicle.state import EgoState


def _points(values: np.ndarray | None) -> str:
    """A path's coordinates as one cell: space-separated, to the millimetre ("" without a path)."""
    return "" if values is None else " ".join(f"{v:.3f}" for v in values.tolist())


#: the trajectory's angle columns: recorded in radians (and rad/s), reported in degrees
_DEGREE_COLUMNS = {"yaw_deg": "yaw_rad", "yaw_rate_dps": "yaw_rate_rps", "steer_deg": "steer_rad",
                   "sideslip_deg": "sideslip_rad"}


class Recorder:
    """Preallocated per-step arrays of the trajectory (SI: angles in radians) and the safety inputs
    of the metrics."""

    def __init__(self, n_steps: int, keep_tables: bool, actors_radius_m: float,
                 frame: RoadFrame) -> None:
        self.n = 0
        self.frame = frame
        self.cols = {_DEGREE_COLUMNS.get(c, c): np.full(n_steps, np.nan) for c in report.TRAJECTORY_COLUMNS
                     if c not in report.TRAJECTORY_TEXT_COLUMNS}
        self.text: dict[str, list[str]] = {c: [] for c in report.TRAJECTORY_TEXT_COLUMNS
                                           if c not in ("plan_x_m", "plan_y_m")}
        self.paths: list[tuple[np.ndarray | None, np.ndarray | None]] = []  # the plans' X, Y
        self.safety = {"leader_speed_mps": np.full(n_steps, np.nan),
                       "n_vehicles": np.full(n_steps, np.nan),
                       "contact_speed_mps": np.full(n_steps, np.nan),
                       "edge_margin_m": np.full(n_steps, np.nan),
                       "road_yaw_rad": np.full(n_steps, np.nan)}  # heading relative to the road
        self.collided = np.zeros(n_steps, dtype=bool)
        self.keep_tables = keep_tables
        self.actors_radius_m = actors_radius_m
        self.vehicles: list[tuple[int, tuple[VehicleRow, ...]]] = []  # (step, rows) sensed

    def add(self, t: float, ego: EgoState, d: Decision, lane: int, ego_road: EgoState,
            safe: Assessment) -> None:
        """One trajectory row (the state at t, network and road frame, what the driver did) and
        the step's safety assessment."""
        k = self.n
        c = self.cols
        c["min_gap_m"][k], c["leader_gap_m"][k] = safe.min_gap_m, safe.leader_gap_m
        self.safety["leader_speed_mps"][k] = safe.leader_speed_mps
        self.safety["n_vehicles"][k] = safe.n_vehicles
        self.safety["contact_speed_mps"][k] = safe.contact_speed_mps
        self.safety["edge_margin_m"][k] = safe.edge_margin_m
        self.collided[k] = safe.collided
        c["time_s"][k] = t
        c["x_m"][k], c["y_m"][k] = ego.x_m, ego.y_m
        c["s_m"][k], c["d_m"][k] = ego_road.x_m, ego_road.y_m - self.frame.y0_m
        self.safety["road_yaw_rad"][k] = ego_road.yaw_rad
        c["yaw_rad"][k] = ego.yaw_rad
        c["speed_mps"][k] = ego.speed_mps
        c["vx_mps"][k], c["vy_mps"][k] = ego.vx_mps, ego.vy_mps
        c["yaw_rate_rps"][k] = ego.yaw_rate_rps
        c["steer_rad"][k] = d.steer_rad
        c["ax_mps2"][k], c["ay_mps2"][k] = d.ax_mps2, d.ay_mps2
        c["sideslip_rad"][k] = ego.sideslip_rad
        c["lane_index"][k] = lane
        c["ref_x_m"][k], c["ref_y_m"][k] = d.ref_x_m, d.ref_y_m
        c["target_speed_mps"][k] = d.target_speed_mps
        c["mpc_solve_ms"][k] = d.mpc_solve_ms
        c["force_y_n"][k] = d.force_y_n
        text = self.text
        text["mode"].append(d.mode)
        text["mpc_status"].append(d.mpc_status)
        text["manoeuvre"].append(d.manoeuvre)
        text["focus_id"].append(d.focus_id)
        self.paths.append((d.path_x_m, d.path_y_m))
        self.n += 1

    def add_vehicles(self, vehicles: tuple[VehicleRow, ...]) -> None:
        """The vehicles sensed at this step (before :meth:`add`), for the conflicts and actors.csv."""
        self.vehicles.append((self.n, vehicles))

    def si(self, column: str) -> np.ndarray:
        """A recorded column as recorded (SI: angles in radians), the steps so far."""
        return self.cols[column][:self.n]

    def trajectory(self) -> dict[str, Any]:
        """The trajectory table (column -> values; angles in degrees), jerk from the recorded ax."""
        n = self.n
        table: dict[str, Any] = {c: v[:n] for c, v in self.cols.items()}
        for deg, rad in _DEGREE_COLUMNS.items():
            table[deg] = np.degrees(table.pop(rad))
        dt = np.diff(table["time_s"]) if n > 1 else np.array([])
        jerk = np.zeros(n)
        if n > 1:
            jerk[1:] = np.diff(table["ax_mps2"]) / dt
        table["jerk_mps3"] = jerk
        table["lane_index"] = table["lane_index"].astype(int)
        table.update({c: v[:n] for c, v in self.text.items()})
        kept = self.keep_tables  # the path's text only where the tables are written
        table["plan_x_m"] = [_points(x) if kept else "" for x, _ in self.paths[:n]]
        table["plan_y_m"] = [_points(y) if kept else "" for _, y in self.paths[:n]]
        return table

    def others(self) -> tuple[conflicts.OthersTrack, conflicts.OthersTrack]:
        """Every vehicle sensed, one row per vehicle and recorded step: in network coordinates
        and in the road frame."""
        rows = [(k, *v) for k, vehicles in self.vehicles if k < self.n for v in vehicles]
        cols: list[Any] = list(zip(*rows)) if rows else [() for _ in range(12)]
        step, vid, x, y, yaw, speed, lane, length, width, rx, ry, ryaw = (np.array(c) for c in cols)
        common = dict(step=step, id=vid, speed_mps=speed, lane_index=lane, length_m=length,
                      width_m=width)
        return (conflicts.OthersTrack(x_m=x, y_m=y, yaw_rad=yaw, **common),
                conflicts.OthersTrack(x_m=rx, y_m=ry, yaw_rad=ryaw, **common))

    def actors(self, others: conflicts.OthersTrack, road_others: conflicts.OthersTrack
               ) -> dict[str, Any]:
        """The actors table (column -> values): the vehicles within the radius of the ego's CG."""
        ex, ey = self.cols["x_m"][others.step], self.cols["y_m"][others.step]
        near = np.hypot(others.x_m - ex, others.y_m - ey) <= self.actors_radius_m
        table = {"time_s": self.cols["time_s"][others.step], "x_m": others.x_m,
                 "y_m": others.y_m, "yaw_deg": np.degrees(others.yaw_rad),
                 "speed_mps": others.speed_mps, "lane_index": others.lane_index,
                 "length_m": others.length_m, "width_m": others.width_m, "id": others.id,
                 "s_m": road_others.x_m, "d_m": road_others.y_m - self.frame.y0_m}
        return {c: table[c][near] for c in report.ACTORS_COLUMNS}
