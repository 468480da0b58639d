"""Every parameter of the method as frozen dataclasses, with dotted-key overrides.

Defaults are Table 1 of the paper (Section V) where it gives a value; the rest are chosen and
documented per field (``metadata``: symbol, unit, equation, admissible range). A parameter is
addressed by ``group.field`` (``apf.k_rp``, ``vehicle.mass_kg``); :func:`build_params` applies a
mapping of such keys and validates every value, raising :class:`ParamError` naming the key.
"""
from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

from sumo_apf.errors import InputError

G_MPS2 = 9.80665  # standard gravity, for accelerations in g


class ParamError(InputError):
    """A bad parameter key or value; the message names the key."""


def _p(default: Any, symbol: str, unit: str, eq: str, lo: float | None = None,
       hi: float | None = None, lo_open: bool = False, doc: str = "") -> Any:
    """A dataclass field with its documentation and admissible range [lo, hi] (or (lo, hi])."""
    return field(default=default, metadata={"symbol": symbol, "unit": unit, "eq": eq, "lo": lo,
                                            "hi": hi, "lo_open": lo_open, "doc": doc})


@dataclass(frozen=True)
class SafetyParams:
    """Safety-distance models, eqs (1)-(8); Table 1."""
    t0_s: float = _p(0.8, "t_0", "s", "(3),(6)", 0.0, 5.0, doc="driver response time (Table 1)")
    a_br_mps2: float = _p(5.47, "a_br", "m/s^2", "(3)", 0.0, 15.0, True,
                          doc="max braking deceleration of R (Table 1)")
    d0_m: float = _p(3.0, "d_0", "m", "(3),(6)", 0.0, 50.0, doc="ideal stopping clearance (Table 1)")
    a_be_mps2: float = _p(5.47, "a_be", "m/s^2", "(6),(8)", 0.0, 15.0, True,
                          doc="max braking deceleration of E (Table 1)")
    a_ob_mps2: float = _p(5.47, "a_ob", "m/s^2", "(8)", 0.0, 15.0, True,
                          doc="max braking deceleration of OB (Table 1)")
    t_t_s: float = _p(1.0, "T_t", "s", "(8)", 0.0, 5.0,
                      doc="braking-system delay (Table 1: OCR 'I' read as 1)")
    lc_time_s: float = _p(2.5, "t", "s", "(2),(5)", 0.0, 20.0, True,
                          doc="lane-change duration; not in the paper: 2.5 s gives S3's S_f = 21 m")
    dl_zero_refuses: int = _p(0, "-", "0/1", "(1)-(6)", 0, 1,
                              doc="beyond the paper; 1 = the paper's reading: |Delta L| <= d_0 ('Delta "
                                  "L = 0') refuses the lane change whatever the gap. 0: the gap is "
                                  "tested against the braking branch of (3)/(6) instead, so a far car "
                                  "at about the ego's speed does not block an overtake")
    lc_requires_gain: int = _p(1, "-", "0/1", "(1)-(7)", 0, 1,
                               doc="beyond the paper (the incentive criterion of MOBIL, Kesting, "
                                   "Treiber & Helbing 2007): a lane change away from the home lane "
                                   "is taken only where the target lane's front vehicle leaves more "
                                   "time than the kept lane's leader (gap over the closing speed at "
                                   "the desired speed); 0: the paper's spacing test alone, which "
                                   "also changes into a lane blocked as badly")
    lc_rear_rss: int = _p(1, "-", "0/1", "(1)-(3)", 0, 1,
                          doc="beyond the paper (RSS: Shalev-Shwartz, Shammah & Shashua 2017): a "
                              "rear vehicle R faster than the ego must be, after the manoeuvre "
                              "(Delta L_1 of (2) later), still RSS's safe distance behind the ego "
                              "(R's response t_0, braking at a_br; the ego's at a_be, at F's speed "
                              "where F is slower) plus d_0, so "
                              "the gap stays safe against R's speed over the whole lane change; 0: "
                              "the paper's (3), Delta L_1 + v_r t_0")
    lc_overtake_rear: int = _p(1, "-", "0/1", "(1)-(3)", 0, 1,
                               doc="beyond the paper (RSS's safe distance, as lc_rear_rss): leaving "
                                   "the home lane to pass a slower leader, the target lane's rear "
                                   "vehicle R, if faster than the desired speed, must not close to "
                                   "RSS's distance plus d_0 before the ego, at its desired speed, "
                                   "has passed the leader by the spacing (3) of its return; a rear "
                                   "car that never brakes otherwise hits an ego still overtaking; "
                                   "0: the lane change alone is tested")
    lc_braking_rear: int = _p(1, "-", "0/1", "(1)-(3)", 0, 1,
                              doc="beyond the paper (RSS's safe distance, as lc_rear_rss): a lane "
                                  "change whose lateral move cannot clear the vehicle ahead before "
                                  "contact within apf.path_ay_urgent_g (the emergency brake will act "
                                  "during it) is begun only where the target lane's rear vehicle R "
                                  "could stop behind the ego braking to a stand: a gap above RSS's "
                                  "d_min to a stopped car plus d_0; else the ego brakes in its lane. "
                                  "0: the spacing test at the ego's speed alone")
    lc_abort: int = _p(1, "-", "0/1", "(1)", 0, 1,
                       doc="beyond the paper: a lane change whose target lane's rear vehicle no "
                           "longer leaves the spacing of (1) (tested every step) returns to the "
                           "lane it left while the ego's centre is still in that lane and that "
                           "lane's leader is beyond the longitudinal guard (speed.rss_guard), so "
                           "the ego neither cuts in front of a closing car nor stops across the "
                           "marking, nor returns behind a car it can no longer stop for (an "
                           "aborted lane change, as SUMO's SL2015 can); 0: the paper's form (no "
                           "abort)")


@dataclass(frozen=True)
class ApfParams:
    """Improved APF, eqs (13)-(32); Table 1 plus documented choices."""
    k_b1: float = _p(1.0, "k_b1", "-", "(14)", 0.0, None, doc="left boundary coefficient (Table 1)")
    k_b2: float = _p(1.0, "k_b2", "-", "(14)", 0.0, None, doc="right boundary coefficient (Table 1)")
    k_c: float = _p(6.5, "k_c", "-", "(15)", 0.0, None, doc="centreline coefficient (Table 1)")
    sigma_c: float = _p(0.5, "sigma_c", "m", "(15)", 0.01, None,
                        doc="centreline convergence coefficient (Table 1)")
    k_b: float = _p(1.6, "k_b", "-", "(19)", 0.0, None, doc="zone I distance coefficient (Table 1)")
    k_s: float = _p(1.5, "k_s", "-", "(20)", 0.0, None, doc="zone II distance coefficient (Table 1)")
    risk_lambda: float = _p(1.18e-8, "lambda", "-", "(23)", 0.0, None,
                            doc="risk coefficient of obstacle (Table 1)")
    k_rp: float = _p(10.0, "k_rp", "-", "(24)", 0.0, None, doc="position repulsion gain (Table 1)")
    k_rv: float = _p(12.0, "k_rv", "-", "(26)", 0.0, None, doc="speed repulsion gain (Table 1)")
    k_attg: float = _p(8.0, "k_attg", "N/m", "(29)", 0.0, None,
                       doc="global attraction gain; not in the paper (chosen)")
    k_attv: float = _p(0.05, "k_attv", "N s/m^2", "(30)", 0.0, None,
                       doc="speed attraction gain; not in the paper (chosen)")
    crash_angle_deg: float = _p(30.0, "theta", "deg", "(22)", 0.0, 90.0, True,
                                doc="crash angle of 1/3-overlap crashes; not in the paper (chosen)")
    goal_ahead_s: float = _p(2.0, "-", "s", "(29)", 0.0, 20.0, True,
                             doc="goal point: this many seconds of desired speed ahead, on the "
                                 "target lane's centre; not in the paper (chosen)")
    path_heading_max_deg: float = _p(5.0, "-", "deg", "(32)", 0.0, 45.0, True,
                                     doc="heading bound of the planned path; chosen: the MPC "
                                         "overshoots it by ~0.7 deg, so 5 deg keeps S1's and S3's "
                                         "yaw within the paper's 6 deg envelope")
    path_ay_max_g: float = _p(0.1, "-", "g", "(32)", 0.0, 1.0, True,
                              doc="lateral-acceleration bound of the planned path; the MPC peaks at "
                                  "~1.6x this, 0.1 g gives the paper's S1 0.16-0.2 g; chosen")
    threat_speed_cap_mps: float = _p(10.0, "-", "m/s", "(23)", 0.0, 60.0, True,
                                     doc="beyond the paper: |v| in e^|v| of T_l (23) is capped here, "
                                         "bounding the threat level at its value of Section V's "
                                         "closing speed (10 m/s), the range Table 1's lambda was tuned "
                                         "on (bounded obstacle potentials for highway driving: Wolf & "
                                         "Burdick, ICRA 2008). 60 = the paper's form")
    path_fx_repulsion_share: float = _p(0.0, "-", "-", "(32)", 0.0, 1.0,
                                        doc="beyond the paper: the share of the obstacles' "
                                            "longitudinal repulsion in the path's direction (the "
                                            "speed law handles the longitudinal part: the speed "
                                            "repulsion 'decelerates the ego'), so a large F_x cannot "
                                            "collapse the lateral motion v F_y/|F|. 1 = the paper's form")
    lc_lateral_floor: int = _p(1, "-", "0/1", "(32)", 0, 1,
                               doc="beyond the paper: in LC the path's lateral speed towards the "
                                   "target lane is at least that of a lane change at the path's "
                                   "lateral-acceleration bound (accelerate, then brake onto the lane "
                                   "centre), so the manoeuvre cannot stall on the centreline ridge "
                                   "(15) or a weak lateral force. 0 = the paper's form")
    path_ay_urgent_g: float = _p(0.3, "-", "g", "(32)", 0.0, 1.0,
                                 doc="beyond the paper: the path's lateral-acceleration bound rises "
                                     "from path_ay_max_g (comfort) up to this when the lane change "
                                     "must clear the vehicle ahead sooner than the comfort bound "
                                     "allows (the MPC's own a_y bound stays 0.4 g, eq (40)); "
                                     "<= path_ay_max_g switches it off")
    path_heading_urgent_deg: float = _p(15.0, "-", "deg", "(32)", 0.0, 45.0,
                                        doc="beyond the paper: while the lateral-acceleration bound "
                                            "is raised for urgency (path_ay_urgent_g), the heading "
                                            "bound rises with it, up to this, to the heading of the "
                                            "raised move's peak lateral speed sqrt(a_y D) (D the "
                                            "lateral distance to the target lane's centre): at low "
                                            "speed path_heading_max_deg alone caps the lateral "
                                            "speed (1.1 m/s at 45 km/h) below what clearing needs. "
                                            "<= path_heading_max_deg switches it off")
    lc_clear_ttc_s: float = _p(1.2, "-", "s", "(32)", 0.0, 10.0,
                               doc="beyond the paper: the urgency test of path_ay_urgent_g asks the "
                                   "lane change to clear the closing vehicle ahead this long before "
                                   "contact (TTC at clearance)")
    edge_margin_m: float = _p(0.3, "-", "m", "(14)", 0.0, 1.0,
                              doc="beyond the paper: the planned footprint keeps this from the "
                                  "road's outer edges (the paper's walls (14) let a passing car push "
                                  "the ego within cm of the edge). 0 = the paper's form")
    classic_k_att: float = _p(8.0, "k_att", "N/m", "(9),(11)", 0.0, None,
                              doc="classic APF attraction gain (baseline)")
    classic_k_rep: float = _p(5.0e5, "k_rep", "N m^2", "(10),(12)", 0.0, None,
                              doc="classic APF repulsion gain (baseline)")
    classic_rho0_m: float = _p(30.0, "rho_0", "m", "(10),(12)", 0.0, None, True,
                               doc="classic APF fixed influence range (baseline)")


@dataclass(frozen=True)
class SpeedParams:
    """The longitudinal layers beyond the paper (replacing eq (44)'s step to OB's speed): an ACC
    following law with a time gap and ISO 15622's comfort limits, a comfort brake for a vehicle the
    planned footprint would touch, and an emergency brake. Both planners use them."""
    acc_enabled: int = _p(1, "-", "0/1", "(44)", 0, 1,
                          doc="1: the target speed is a jerk-limited reference driven by the "
                              "following law; 0: the paper's eq (44) (a step to OB's speed), the "
                              "footprint cap at the touched vehicle's speed and no emergency layer")
    time_gap_s: float = _p(1.8, "T", "s", "-", 0.0, 5.0, True,
                           doc="desired time gap of the following law (IDM, Treiber et al. 2000); "
                               "ISO 15622 allows >= 0.8 s, ACC settings span ~1-2.2 s; 1.8 s gives "
                               "the paper's S2 gap (26 m centre to centre at 36 km/h)")
    min_gap_m: float = _p(3.0, "s_0", "m", "-", 0.0, 50.0,
                          doc="standstill gap, bumper to bumper (Table 1's d_0)")
    accel_mps2: float = _p(1.5, "a", "m/s^2", "-", 0.0, 10.0, True,
                           doc="IDM maximum acceleration (Treiber et al. 2000: 1-1.5)")
    comfort_decel_mps2: float = _p(2.0, "b", "m/s^2", "-", 0.0, 10.0, True,
                                   doc="IDM comfortable deceleration (Treiber et al. 2000: 1.5-2)")
    decel_max_mps2: float = _p(3.0, "-", "m/s^2", "-", 0.0, 15.0, True,
                               doc="largest deceleration of the reference in ordinary following: "
                                   "ISO 15622 ACC allows 3.5 m/s^2 of the vehicle and the fuzzy-PID "
                                   "overshoots a ramp of its reference by ~15 %")
    jerk_max_mps3: float = _p(2.5, "-", "m/s^3", "-", 0.0, 50.0, True,
                              doc="largest jerk of the speed reference in ordinary following (ISO "
                                  "15622 ACC)")
    cut_in_horizon_s: float = _p(3.0, "-", "s", "-", 0.0, 10.0,
                                 doc="a vehicle ahead whose lateral speed brings it into the ego's "
                                     "band within this time (before the ego has passed it) is braked "
                                     "for like one in the lane (comfort brake, emergency test): a "
                                     "cut-in seen as it starts, as a driver watches a neighbour "
                                     "drift in (UN R157's cut-in scenarios reach TTC 3 s); 0: off")
    cut_in_lateral_mps: float = _p(0.75, "-", "m/s", "-", 0.0, 5.0,
                                   doc="beyond the paper: a vehicle ahead whose lateral speed points "
                                       "into the ego's band (beyond 0.1 m/s of noise) is predicted "
                                       "to go on at least at this lateral speed, the mean of a "
                                       "raised-cosine lane change peaking at 1.5 m/s (the "
                                       "catalogue's faster cut-ins): a lane change's lateral speed "
                                       "starts from zero, so its present value foresees the entry "
                                       "too late (UN R157 judges a cut-in by the lateral "
                                       "movement's start); once yielded to, it stays a cut-in while "
                                       "it still closes laterally (braking has begun, passing it is "
                                       "no longer the plan); 0: the previous form (the present "
                                       "lateral speed held)")
    aeb_enabled: int = _p(1, "-", "0/1", "-", 0, 1,
                          doc="emergency braking (vehicle.brake_max_mps2, the model's tyre/brake "
                              "limit) when the gap to a vehicle in the ego's path falls to what "
                              "braking needs; 0: off")
    aeb_delay_s: float = _p(0.4, "-", "s", "-", 0.0, 5.0,
                            doc="brake build-up in the emergency test (drive lag 0.3 s + a step)")
    aeb_margin_m: float = _p(1.0, "-", "m", "-", 0.0, 20.0,
                             doc="gap left after an emergency stop to the lead's speed")
    rss_guard: int = _p(1, "-", "0/1", "-", 0, 1,
                        doc="beyond the paper (RSS: Shalev-Shwartz, Shammah & Shashua 2017, 'On a "
                            "Formal Model of Safe and Scalable Self-driving Cars'): within RSS's "
                            "safe longitudinal distance d_min = v rho + a rho^2/2 + (v + a rho)^2 "
                            "/ (2 a_be) - v_l^2 / (2 b_l) + aeb_margin_m of a vehicle in the ego's "
                            "path (rho = aeb_delay_s, a the reference's acceleration if positive, "
                            "b_l = max(a_ob, the lead's deceleration)) the ego brakes at once at "
                            "decel_max_mps2, and with the emergency brake as soon as that vehicle "
                            "brakes; braking deferred to a lane change ends there (the decision of "
                            "(44) is due); 0: the previous form")
    aeb_release_share: float = _p(0.5, "-", "-", "-", 0.0, 1.0,
                                  doc="beyond the paper: an emergency brake is held until no "
                                      "vehicle in the path is inside the emergency test or the "
                                      "guard distance, and stopping the closing on each needs at "
                                      "most this share of a_be (Euro NCAP AEB: braking is kept "
                                      "until the threat is resolved); 1: the previous form "
                                      "(released the step the test clears)")


@dataclass(frozen=True)
class VehicleParams:
    """The ego: a C-class passenger car. Values of CarSim's 'C-Class, Hatchback' vehicle
    (CarSim 2019 data set, as published in CarSim-based studies): m = 1270 kg, I_z = 1536.7 kg m^2,
    a = 1.015 m, b = 1.895 m; cornering stiffness chosen as 60 kN/rad per tyre (linear range)."""
    mass_kg: float = _p(1270.0, "m", "kg", "(18),(33)", 0.0, None, True, doc="mass")
    iz_kgm2: float = _p(1536.7, "I_z", "kg m^2", "(33)", 0.0, None, True, doc="yaw inertia")
    a_m: float = _p(1.015, "a", "m", "(18),(33)", 0.0, None, True, doc="CG to front axle")
    b_m: float = _p(1.895, "b", "m", "(18),(33)", 0.0, None, True, doc="CG to rear axle")
    c_yf_npr: float = _p(60000.0, "C_yf = k_1/2", "N/rad", "(34),(35)", 0.0, None, True,
                         doc="front cornering stiffness per tyre")
    c_yr_npr: float = _p(60000.0, "C_yr = k_2/2", "N/rad", "(34),(35)", 0.0, None, True,
                         doc="rear cornering stiffness per tyre")
    length_m: float = _p(4.5, "-", "m", "-", 0.0, 20.0, True, doc="body length")
    width_m: float = _p(1.8, "w", "m", "(23)", 0.0, 5.0, True, doc="body width")
    front_overhang_m: float = _p(0.8, "-", "m", "-", 0.0, 5.0,
                                 doc="front bumper ahead of the front axle")
    delta_max_deg: float = _p(25.0, "delta_max", "deg", "(17),(40)", 0.0, 60.0, True,
                              doc="max front-wheel angle")
    accel_max_mps2: float = _p(3.0, "-", "m/s^2", "-", 0.0, 10.0, True, doc="max drive acceleration")
    brake_max_mps2: float = _p(7.59, "-", "m/s^2", "(46)", 0.0, 15.0, True,
                               doc="beyond the paper: the brakes' limit, reached only by the "
                                   "emergency brake, whose test assumes Table 1's a_be whatever "
                                   "this is. 7.59 (0.774 g): UN R157's careful driver's brakes, so "
                                   "that the ego, SUMO's driver on it (sumo) and the reference "
                                   "drive one car; a C-class car on dry asphalt reaches ~9 m/s^2. "
                                   "5.47 = Table 1's a_be, the paper's car")
    drive_lag_s: float = _p(0.3, "tau", "s", "-", 0.0, 5.0, True,
                            doc="first-order lag of the longitudinal response (stands in for "
                                "CarSim's pedal solver)")
    substeps: int = _p(4, "-", "-", "RK4", 1, 100, doc="RK4 sub-steps per control period")
    min_slip_speed_mps: float = _p(3.0, "-", "m/s", "(35)", 0.1, 20.0,
                                   doc="floor of the slip-angle denominator: no division by vx->0")

    @property
    def wheelbase_m(self) -> float:
        """L = a + b, eq (17)."""
        return self.a_m + self.b_m

    @property
    def cg_to_front_m(self) -> float:
        """From the centre of gravity to the front bumper (SUMO's reference point)."""
        return self.a_m + self.front_overhang_m

    @property
    def centre_ahead_of_cg_m(self) -> float:
        """Where the footprint's geometric centre lies along the heading, from the CG (negative:
        behind it; -0.435 m with the defaults)."""
        return self.cg_to_front_m - 0.5 * self.length_m


@dataclass(frozen=True)
class MpcParams:
    """Lateral MPC, eqs (37)-(43)."""
    n_p: int = _p(25, "N_p", "steps", "(39)", 2, 200, doc="prediction horizon")
    n_c: int = _p(8, "N_c", "steps", "(39)", 1, 200, doc="control horizon (< N_p)")
    q_yaw: float = _p(2000.0, "Q_phi", "1/rad^2", "(39)", 0.0, None, doc="heading weight")
    q_y: float = _p(1000.0, "Q_Y", "1/m^2", "(39)", 0.0, None, doc="lateral position weight")
    r: float = _p(50000.0, "R", "1/rad^2", "(39)", 0.0, None, doc="steering increment weight")
    rho: float = _p(1.0e7, "rho", "-", "(39)", 0.0, None,
                    doc="slack weight (1e5 let a_y overshoot 0.4 g by ~25 % on a 3.75 m step)")
    d_delta_max_dps: float = _p(9.4, "d_delta_max", "deg/s", "(40)", 0.0, 360.0, True,
                                doc="steering rate bound")
    beta_max_deg: float = _p(12.0, "beta_y,max", "deg", "(40)", 0.1, 90.0,
                             doc="sideslip bound")
    ay_max_g: float = _p(0.4, "a_y,max", "g", "(40)", 0.01, 2.0, doc="lateral accel bound")
    max_iter: int = _p(1000, "-", "-", "OSQP", 10, 100000, doc="OSQP iteration cap")


@dataclass(frozen=True)
class FuzzyPidParams:
    """Longitudinal fuzzy-PID, eqs (45)-(46)."""
    kp0: float = _p(3.0, "k_p0", "1/s", "(46)", 0.0, None, doc="base proportional gain")
    ki0: float = _p(0.6, "k_i0", "1/s^2", "(46)", 0.0, None, doc="base integral gain")
    kd0: float = _p(0.03, "k_d0", "-", "(46)", 0.0, None, doc="base derivative gain")
    e_range_mps: float = _p(6.0, "e", "m/s", "(45)", 0.0, None, True, doc="universe of e")
    ec_range_mps2: float = _p(6.0, "e_c", "m/s^2", "(45)", 0.0, None, True, doc="universe of e_c")
    dkp_range: float = _p(2.0, "dk_p", "1/s", "(46)", 0.0, 100.0, True, doc="range of dk_p")
    dki_range: float = _p(0.6, "dk_i", "1/s^2", "(46)", 0.0, 100.0, True, doc="range of dk_i")
    dkd_range: float = _p(0.03, "dk_d", "-", "(46)", 0.0, 10.0, True, doc="range of dk_d")


@dataclass(frozen=True)
class PerceptionParams:
    """Imperfect perception of the others (beyond the paper: its open question)."""
    noise_std_m: float = _p(0.0, "-", "m", "-", 0.0, 50.0, doc="std of Gaussian position noise")
    latency_s: float = _p(0.0, "-", "s", "-", 0.0, 5.0, doc="age of the perceived obstacle states")


@dataclass(frozen=True)
class MetricsParams:
    """Surrogate safety measures."""
    ttc_threshold_s: float = _p(3.0, "TTC*", "s", "TET/TIT", 0.0, 60.0, True,
                                doc="TET/TIT threshold (Minderhoud & Bovy 2001)")
    actors_radius_m: float = _p(200.0, "-", "m", "-", 0.0, 3000.0, True,
                                doc="actors.csv keeps vehicles within this distance of the ego")
    lat_gap_threshold_m: float = _p(0.6, "-", "m", "events", 0.0, 10.0,
                                    doc="events.csv: a lateral gap below this is a near miss "
                                        "(SUMO's default minGapLat)")
    pet_threshold_s: float = _p(2.0, "PET*", "s", "events", 0.0, 60.0,
                                doc="events.csv: a PET at or below this is a near miss (SUMO SSM "
                                    "device's default)")
    tet_all_conflicts: int = _p(0, "-", "-", "TET/TIT", 0, 1,
                                doc="1: tet_s/tit_s2 over the ego's TTC to any vehicle (front, "
                                    "rear, 2-D); 0: the leader's only (metrics.py's leader)")
    contact_resolution_m: float = _p(0.05, "-", "m", "-", 0.0, 1.0,
                                     doc="contact between steps: both footprints sampled every "
                                         "this much relative motion (a car passed through in one "
                                         "step is a collision); 0: tested at the steps only; "
                                         "beyond the paper")


@dataclass(frozen=True)
class SimParams:
    """SUMO settings."""
    lateral_resolution_m: float = _p(0.375, "-", "m", "-", 0.01, 3.75, True,
                                     doc="sublane width (divides the 3.75 m lane)")
    context_range_m: float = _p(200.0, "-", "m", "-", 1.0, 3000.0, doc="subscription radius")
    ego_lateral_margin_m: float = _p(
        0.6, "-", "m", "-", 0.0, 2.0,
        doc="our ego is this much wider on each side in SUMO, so SL2015's drivers, which keep "
            "clear only of the sublanes a vehicle occupies, pass it no closer (SL2015's default "
            "minGapLat); 0: its true width")
    ego_margin_within_lanes: int = _p(
        1, "-", "0/1", "-", 0, 1,
        doc="1: that margin stays out of the sublane beside a boundary between lanes that the "
            "ego's true footprint does not cross, so SL2015 does not take the ego for the "
            "leader/follower of a car waiting at the next lane's edge and skip it in that car's "
            "lane-change check (sim/ego_box.py; measured in the density sweep: such a car crept "
            "in and passed the ego at 0.29 m); 0: the margin on every side")


@dataclass(frozen=True)
class CarefulParams:
    """The reference driver ``planner.kind = "careful_driver"`` (beyond the paper): the
    "competent and careful human driver" of UN Regulation No. 157 (ALKS), Annex 4, Appendix 3,
    and the choices where the regulation is silent (see planner/careful_driver.py)."""
    perception_time_s: float = _p(0.4, "-", "s", "R157", 0.0, 5.0,
                                  doc="risk perception time (UN R157 Annex 4 App. 3)")
    reaction_time_s: float = _p(0.75, "-", "s", "R157", 0.0, 5.0,
                                doc="reaction time, foot from accelerator to brake (UN R157 "
                                    "Annex 4 App. 3)")
    max_decel_g: float = _p(0.774, "-", "g", "R157", 0.0, 2.0, True,
                            doc="maximum braking deceleration (UN R157 Annex 4 App. 3)")
    brake_ramp_s: float = _p(0.6, "-", "s", "R157", 0.0, 5.0,
                             doc="time to reach the maximum deceleration, i.e. jerk 0.774 g / "
                                 "0.6 s = 12.65 m/s^3 (UN R157 Annex 4 App. 3)")
    wander_zone_m: float = _p(0.375, "-", "m", "R157", 0.0, 2.0,
                              doc="lateral wandering distance: a neighbour's lateral movement "
                                  "towards the ego's lane beyond it is a cut-in (UN R157 "
                                  "Annex 4 App. 3)")
    coast_decel_mps2: float = _p(0.4, "-", "m/s^2", "-", 0.0, 5.0,
                                 doc="deceleration with the foot off the accelerator during the "
                                     "reaction time; chosen (as the EC JRC's reference code)")
    comfort_decel_mps2: float = _p(3.0, "-", "m/s^2", "-", 0.0, 10.0, True,
                                   doc="largest deceleration of ordinary following; a vehicle "
                                       "ahead that needs more is a hazard; chosen")
    comfort_accel_mps2: float = _p(1.5, "-", "m/s^2", "-", 0.0, 10.0, True,
                                   doc="largest acceleration of ordinary following; chosen")
    critical_ttc_s: float = _p(2.0, "-", "s", "-", 0.0, 20.0,
                               doc="a perceived hazard with a TTC below this is braked for even "
                                   "when comfortable deceleration would do; chosen (as the JRC's "
                                   "reference code)")
    gap_gain_1ps2: float = _p(0.25, "-", "1/s^2", "-", 0.0, 10.0,
                              doc="following: acceleration per m of gap error; chosen")
    speed_gain_1ps: float = _p(0.75, "-", "1/s", "-", 0.0, 10.0,
                               doc="following: acceleration per m/s of speed difference; chosen")
    standstill_gap_m: float = _p(2.0, "-", "m", "-", 0.0, 20.0,
                                 doc="gap kept at standstill, added to speed x time gap; chosen")
    drive_lag_s: float = _p(0.05, "tau", "s", "-", 0.0, 5.0, True,
                            doc="drive lag of the ego under this driver: the regulation's braking "
                                "profile is the build-up itself, so one control period; chosen")


@dataclass(frozen=True)
class CurveParams:
    """The speed the road's curves allow (beyond the paper, whose road is straight): the desired
    speed is capped where a_y = v^2 kappa of the curves ahead would exceed a comfort bound
    (planner/curve_speed.py)."""
    ay_comfort_mps2: float = _p(2.0, "a_y,c", "m/s^2", "-", 0.0, 10.0,
                                doc="largest lateral acceleration v^2 kappa the target speed allows "
                                    "on a curve (2 m/s^2: the curve capability ISO 15622 asks of "
                                    "ACC systems); 0: no curve speed limit")
    decel_mps2: float = _p(1.0, "-", "m/s^2", "-", 0.0, 10.0, True,
                           doc="deceleration with which the cap looks ahead: a curve's speed is "
                               "reached by its start, v^2 <= v_c^2 + 2 b d; chosen (comfortable)")


@dataclass(frozen=True)
class Params:
    """All parameter groups; the group names are the first part of a dotted key."""
    safety: SafetyParams = field(default_factory=SafetyParams)
    apf: ApfParams = field(default_factory=ApfParams)
    speed: SpeedParams = field(default_factory=SpeedParams)
    vehicle: VehicleParams = field(default_factory=VehicleParams)
    mpc: MpcParams = field(default_factory=MpcParams)
    fuzzy: FuzzyPidParams = field(default_factory=FuzzyPidParams)
    perception: PerceptionParams = field(default_factory=PerceptionParams)
    metrics: MetricsParams = field(default_factory=MetricsParams)
    sim: SimParams = field(default_factory=SimParams)
    careful: CarefulParams = field(default_factory=CarefulParams)
    curve: CurveParams = field(default_factory=CurveParams)


GROUPS: tuple[str, ...] = tuple(f.name for f in dataclasses.fields(Params))


def _coerce(key: str, f: dataclasses.Field, value: Any) -> Any:
    """The value as the field's type, or ParamError naming the key."""
    want = f.type if isinstance(f.type, str) else f.type.__name__
    if isinstance(value, bool):  # a 0/1 switch takes a TOML boolean too
        if not (want == "int" and (f.metadata["lo"], f.metadata["hi"]) == (0, 1)):
            raise ParamError(f"{key}: expected a number, got {value!r}")
        value = int(value)
    if want == "int":
        if isinstance(value, float) and value.is_integer():
            value = int(value)
        if not isinstance(value, int):
            raise ParamError(f"{key}: expected an integer, got {value!r}")
    else:
        if not isinstance(value, (int, float)):
            raise ParamError(f"{key}: expected a number, got {value!r}")
        value = float(value)
        if not math.isfinite(value):
            raise ParamError(f"{key}: must be finite, got {value!r}")
    lo, hi, lo_open = f.metadata["lo"], f.metadata["hi"], f.metadata["lo_open"]
    if lo is not None and (value < lo or (lo_open and value == lo)):
        raise ParamError(f"{key}: {value!r} is out of range (must be {'>' if lo_open else '>='} {lo})")
    if hi is not None and value > hi:
        raise ParamError(f"{key}: {value!r} is out of range (must be <= {hi})")
    return value


def parse_value(text: str) -> Any:
    """A ``--set`` value as TOML would read it: number, boolean or (unquoted) string."""
    from sumo_apf.toml_compat import tomllib
    try:
        return tomllib.loads(f"v = {text}")["v"]
    except tomllib.TOMLDecodeError:
        return text


def build_params(overrides: Mapping[str, Any] | None = None) -> Params:
    """Defaults with ``overrides`` ({"apf.k_rp": 12.0, ...}) applied and validated."""
    by_group: dict[str, dict[str, Any]] = {g: {} for g in GROUPS}
    for key, value in (overrides or {}).items():
        group, _, name = key.partition(".")
        if group not in by_group or not name:
            raise ParamError(f"{key}: unknown parameter (groups: {', '.join(GROUPS)})")
        cls = type(getattr(Params(), group))
        fields = {f.name: f for f in dataclasses.fields(cls)}
        if name not in fields:
            raise ParamError(f"{key}: unknown parameter in [{group}] "
                             f"(known: {', '.join(fields)})")
        by_group[group][name] = _coerce(key, fields[name], value)
    groups = {g: type(getattr(Params(), g))(**vals) for g, vals in by_group.items()}
    params = Params(**groups)
    if params.mpc.n_c >= params.mpc.n_p:
        raise ParamError(f"mpc.n_c: {params.mpc.n_c} must be smaller than mpc.n_p = {params.mpc.n_p}")
    return params


def is_param_key(key: str) -> bool:
    """True where ``key``'s first part names a parameter group (else it is a scenario key)."""
    return key.partition(".")[0] in GROUPS


def known_keys() -> frozenset[str]:
    """Every parameter's dotted key."""
    return frozenset(row["key"] for row in describe())


def describe() -> list[dict[str, Any]]:
    """One row per parameter: key, default, symbol, unit, equation, doc (for the README table)."""
    rows = []
    for g in GROUPS:
        obj = getattr(Params(), g)
        for f in dataclasses.fields(obj):
            rows.append({"key": f"{g}.{f.name}", "default": getattr(obj, f.name), **f.metadata})
    return rows
