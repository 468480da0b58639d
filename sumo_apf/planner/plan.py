"""The planner's output for one step: a reference path over the MPC horizon, a target speed,
the mode, and the force breakdown for the debug record."""
from __future__ import annotations

import math
from dataclasses import dataclass, field, fields

import numpy as np

LK = "LK"  # lane keeping / following
LC = "LC"  # lane changing


@dataclass(frozen=True)
class SpeedRecord:
    """The longitudinal layers this period: the reference's acceleration, whether the emergency
    brake acts and the gap to the vehicle it brakes for (nan: none)."""
    a_ref_mps2: float
    emergency: bool
    aeb_gap_m: float = math.nan


@dataclass(frozen=True)
class PlanDebug:
    """What a plan was made of, for the recorder, the GUI and tests; nan (None) where a planner
    has no such quantity. Forces at the ego in N: road (13)-(15), attraction (29)-(32), repulsion
    (24)-(28) and their sums."""
    focus: int | None = None         # index in the snapshot's obstacles of the vehicle reacted to
    focus_range_m: float = math.nan  # its influence range r (22)
    following: bool = False          # eq (44): following the leader in LK
    f_road_y_n: float = math.nan
    f_att_x_n: float = math.nan
    f_att_y_n: float = math.nan
    f_rep_x_n: float = math.nan
    f_rep_y_n: float = math.nan
    f_x_n: float = math.nan
    f_y_n: float = math.nan
    threat_range_m: float = math.nan     # the nearest obstacle within its range: r (22), d, T_l (23)
    threat_distance_m: float = math.nan
    threat_level: float = math.nan
    leader_distance_m: float = math.nan  # the state lane's leader: d, r (22), S_brake (8)
    leader_range_m: float = math.nan
    s_brake_m: float = math.nan
    s_steer_m: float = math.nan          # the candidate lane's spacing test (1)-(7)
    s_r_m: float = math.nan
    s_f_m: float = math.nan
    lc_feasible: bool = False
    speed_cap_mps: float = math.nan      # the planned footprint's speed cap (paper's form)
    path_ay_max_mps2: float = math.nan   # the path's lateral bound this period
    lateral_need_mps2: float = math.nan  # what the lane change needs (nan: too late)
    speed_scale: float = math.nan        # the classic field's v_F / v_d
    speed: SpeedRecord | None = None     # the longitudinal layers (None: off)

    def numbers(self) -> dict[str, float]:
        """Every number of the record by name (booleans as 0/1; the focus index, nan if none)."""
        out = {f.name: float(getattr(self, f.name)) for f in fields(self)
               if f.name not in ("focus", "speed")}
        out["focus"] = math.nan if self.focus is None else float(self.focus)
        if self.speed is not None:
            out.update(a_ref_mps2=self.speed.a_ref_mps2, emergency=float(self.speed.emergency),
                       aeb_gap_m=self.speed.aeb_gap_m)
        return out


@dataclass(frozen=True)
class Plan:
    """Reference for the trackers. ``x_m, y_m, yaw_rad`` have N_p + 1 points: index 0 is the ego
    now, index k the point k control periods ahead (eq 39's y_ref). ``debug``: what the plan was
    made of (:class:`PlanDebug`)."""
    x_m: np.ndarray
    y_m: np.ndarray
    yaw_rad: np.ndarray
    target_speed_mps: float
    mode: str
    target_lane: int
    debug: PlanDebug = field(default_factory=PlanDebug)
