"""Longitudinal fuzzy-PID: Mamdani gain adaptation of a PID on the speed error, eqs (45)-(46).

Reference: the paper, Section "Longitudinal tracking controller", eqs (45)-(46); the rule tables of
:mod:`sumo_apf.control.fuzzy_rules` (Liu Jinkun, fuzzy self-tuning PID); scikit-fuzzy's
``skfuzzy.control`` (Mamdani: AND = min, implication = min, aggregation = max, centroid).

Inputs  e = v_x - v (m/s) and e_c = de/dt (m/s^2), eq (45), each on [-range, range] with seven
        triangular sets NB..PB (peaks evenly spaced, shoulders at the ends; inputs outside the
        universe are clipped, as scikit-fuzzy does).
Outputs Delta k_p, Delta k_i, Delta k_d on their ranges, eq (46): k = k0 + Delta k.
Control a = k_p e + k_i int(e) dt + k_d e_c, clipped to [-brake_max, accel_max] (the
        longitudinal acceleration demand of :mod:`sumo_apf.vehicle.dynamics`).

Speed: the rule base is defined with scikit-fuzzy (:func:`build_skfuzzy_system`), but its
``compute()`` costs milliseconds. Its control surface is therefore evaluated once on a grid (the
same universes, memberships, rules, min/max and the exact centroid of the piecewise-linear
aggregate, vectorised: :func:`mamdani_surface`) and looked up by piecewise-linear interpolation on
triangles (:class:`FuzzySurface`, a numba kernel: :mod:`sumo_apf.jit`); :func:`compare_surrogate`
measures both against each other. The triangles follow the surface's kinks: its pieces meet where two memberships are
equal, i.e. on the diagonals of each square between neighbouring peaks (and on half-way lines,
which are grid lines), so each grid cell is split along the diagonal that lies on a kink.
The grid of the default rule base and ranges ships compiled (``sumo_apf/data/fuzzy_surface.npz``,
keyed by a digest of everything it depends on: :func:`surface_key`), so a new process loads it in
milliseconds instead of compiling it (~1 s); any other rule base, range or grid size is compiled
at first use. :func:`ship_surface` rebuilds the shipped file; a test checks it against a fresh
compilation and scikit-fuzzy.

Choices where the paper is silent:
- e_c is differentiated on the measurement, -(v_k - v_{k-1}) / dt: equal to de/dt while the
  target holds, without an impulse when the planner switches the target speed (eq 44).
- Positional PID (the paper says "incremental", meaning the gain increments of (46)) with
  conditional integration as anti-windup: the integral is frozen while the demand is saturated
  and the error pushes further into saturation.
"""
from __future__ import annotations

import functools
import hashlib
import time
import warnings
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from sumo_apf.control.fuzzy_rules import RULE_TABLES, TERMS
from sumo_apf.jit import kernel
from sumo_apf.params import FuzzyPidParams, Params

OUTPUTS: tuple[str, ...] = ("dkp", "dki", "dkd")
# Samples of each universe (scikit-fuzzy's and the surface grid's): 240 intervals put every
# peak (each 40) and every half-way point between peaks (each 20) on a sample, where the
# piecewise-linear memberships and the surface's kinks are.
_UNIVERSE_POINTS = 241
_SURFACE_POINTS = 241
_CHUNK = 4096  # grid points per vectorised block while compiling
SHIPPED_SURFACE = "fuzzy_surface.npz"  # package data: the compiled grid of the default parameters


def _half_ranges(fuzzy: FuzzyPidParams) -> dict[str, float]:
    """Half-range of every fuzzy variable, eq (45)-(46)."""
    return {"e": fuzzy.e_range_mps, "ec": fuzzy.ec_range_mps2, "dkp": fuzzy.dkp_range,
            "dki": fuzzy.dki_range, "dkd": fuzzy.dkd_range}


def term_triangles(half_range: float) -> list[tuple[float, float, float]]:
    """(left foot, peak, right foot) of NB..PB on [-half_range, half_range]."""
    step = half_range / 3.0
    peaks = [(k - 3) * step for k in range(7)]
    return [(max(p - step, -half_range), p, min(p + step, half_range)) for p in peaks]


def universe(half_range: float) -> np.ndarray:
    """The sampled universe of a variable."""
    return np.linspace(-half_range, half_range, _UNIVERSE_POINTS)


def triangle_membership(x: np.ndarray, tri: tuple[float, float, float]) -> np.ndarray:
    """Membership of x in a triangle (feet equal to the peak make a shoulder)."""
    a, b, c = tri
    left = np.ones_like(x) if b == a else (x - a) / (b - a)
    right = np.ones_like(x) if c == b else (c - x) / (c - b)
    return np.clip(np.minimum(left, right), 0.0, 1.0)


def build_skfuzzy_system(fuzzy: FuzzyPidParams):
    """The rule base as a scikit-fuzzy ``ControlSystem`` (inputs "e", "ec"; outputs "dkp",
    "dki", "dkd"); scikit-fuzzy is imported here, not at module import."""
    import skfuzzy
    from skfuzzy import control as ctrl

    ranges = _half_ranges(fuzzy)
    variables = {"e": ctrl.Antecedent(universe(ranges["e"]), "e"),
                 "ec": ctrl.Antecedent(universe(ranges["ec"]), "ec")}
    for name in OUTPUTS:
        variables[name] = ctrl.Consequent(universe(ranges[name]), name,
                                          defuzzify_method="centroid")
    for name, var in variables.items():
        for term, tri in zip(TERMS, term_triangles(ranges[name])):
            var[term] = skfuzzy.trimf(var.universe, list(tri))
    rules = [ctrl.Rule(variables["e"][te] & variables["ec"][tc],
                       [variables[name][RULE_TABLES[name][i][j]] for name in OUTPUTS])
             for i, te in enumerate(TERMS) for j, tc in enumerate(TERMS)]
    return ctrl.ControlSystem(rules)


def build_skfuzzy_simulation(fuzzy: FuzzyPidParams):
    """A scikit-fuzzy ``ControlSystemSimulation`` of the rule base."""
    from skfuzzy import control as ctrl

    return ctrl.ControlSystemSimulation(build_skfuzzy_system(fuzzy))


def skfuzzy_gains(simulation, e, ec) -> tuple:
    """(Delta k_p, Delta k_i, Delta k_d) by scikit-fuzzy's ``compute()``: floats for float
    inputs, arrays for arrays (scikit-fuzzy's vectorised mode)."""
    simulation.input["e"] = e
    simulation.input["ec"] = ec
    with warnings.catch_warnings():   # scikit-fuzzy 0.5 calls np.maximum(a, b, out) positionally
        warnings.simplefilter("ignore", DeprecationWarning)
        simulation.compute()
    return tuple(simulation.output[name] for name in OUTPUTS)


def _centroid_weights(z: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Weights w_a, w_m with area = mf @ w_a, moment = mf @ w_m exactly for the piecewise-linear
    function through the samples (scikit-fuzzy's centroid)."""
    dz = np.diff(z)
    w_a = np.zeros_like(z)
    w_m = np.zeros_like(z)
    w_a[:-1] += dz / 2.0
    w_a[1:] += dz / 2.0
    w_m[:-1] += dz * (2.0 * z[:-1] + z[1:]) / 6.0
    w_m[1:] += dz * (z[:-1] + 2.0 * z[1:]) / 6.0
    return w_a, w_m


def mamdani_surface(fuzzy: FuzzyPidParams, e: np.ndarray, ec: np.ndarray) -> np.ndarray:
    """Outputs (3, len(e), len(ec)) of the Mamdani system on the grid e x ec: rule firing
    min(mu_e, mu_ec), each output term cut at the max of its rules' firing, aggregated by max,
    centroid of the aggregate on the output universe."""
    ranges = _half_ranges(fuzzy)
    e = np.clip(e, -ranges["e"], ranges["e"])
    ec = np.clip(ec, -ranges["ec"], ranges["ec"])
    mu_e = np.stack([triangle_membership(e, t) for t in term_triangles(ranges["e"])], axis=1)
    mu_ec = np.stack([triangle_membership(ec, t) for t in term_triangles(ranges["ec"])], axis=1)
    firing = np.minimum(mu_e[:, None, :, None], mu_ec[None, :, None, :])  # (ne, nec, 7, 7)
    firing = firing.reshape(e.size * ec.size, 7, 7)
    out = np.empty((len(OUTPUTS), e.size * ec.size))
    for k, name in enumerate(OUTPUTS):
        table = np.array([[TERMS.index(c) for c in row] for row in RULE_TABLES[name]])
        cuts = np.stack([firing[:, table == t].max(axis=1, initial=0.0) for t in range(7)],
                        axis=1)
        z = universe(ranges[name])
        mfs = np.stack([triangle_membership(z, t) for t in term_triangles(ranges[name])])
        w_a, w_m = _centroid_weights(z)
        for s in range(0, cuts.shape[0], _CHUNK):
            c = cuts[s:s + _CHUNK]
            agg = np.minimum(c[:, 0, None], mfs[0])
            for t in range(1, 7):
                np.maximum(agg, np.minimum(c[:, t, None], mfs[t]), out=agg)
            out[k, s:s + _CHUNK] = (agg @ w_m) / (agg @ w_a)
    return out.reshape(len(OUTPUTS), e.size, ec.size)


def surface_key(fuzzy: FuzzyPidParams) -> str:
    """A digest of what the compiled grid depends on: the terms, the rule tables, the five
    half-ranges and the sample counts (the PID gains kp0, ki0, kd0 do not enter it)."""
    ranges = sorted((k, float(v)) for k, v in _half_ranges(fuzzy).items())
    text = repr((TERMS, sorted(RULE_TABLES.items()), ranges, _UNIVERSE_POINTS, _SURFACE_POINTS))
    return hashlib.sha256(text.encode()).hexdigest()


def _surface_axes(fuzzy: FuzzyPidParams) -> tuple[np.ndarray, np.ndarray]:
    """The grid's e and e_c samples."""
    ranges = _half_ranges(fuzzy)
    return (np.linspace(-ranges["e"], ranges["e"], _SURFACE_POINTS),
            np.linspace(-ranges["ec"], ranges["ec"], _SURFACE_POINTS))


def _shipped_grid(key: str) -> np.ndarray | None:
    """The shipped grid (3, n, n) if it was compiled for ``key``, else None."""
    from sumo_apf.data import data_file

    try:
        with np.load(data_file(SHIPPED_SURFACE)) as f:
            return f["grid"] if str(f["key"]) == key else None
    except (OSError, KeyError, ValueError):
        return None


def surface_grid(fuzzy: FuzzyPidParams) -> np.ndarray:
    """The surface (3, n, n) on the grid of :func:`_surface_axes`: the shipped one where its key
    matches, else compiled now (:func:`mamdani_surface`)."""
    shipped = _shipped_grid(surface_key(fuzzy))
    return shipped if shipped is not None else mamdani_surface(fuzzy, *_surface_axes(fuzzy))


def ship_surface(fuzzy: FuzzyPidParams, path: Path) -> None:
    """Compiles the surface of ``fuzzy`` and writes it with its key to ``path`` (to rebuild the
    shipped file after a change of the default rule base or ranges:
    ``ship_surface(build_params().fuzzy, <package>/data/fuzzy_surface.npz)``)."""
    grid = mamdani_surface(fuzzy, *_surface_axes(fuzzy))
    with open(path, "wb") as f:
        np.savez_compressed(f, grid=grid, key=np.array(surface_key(fuzzy)))


@kernel("UniTuple(float64, 3)(float64[:, :, ::1], float64, float64, float64, float64, int64)")
def _surface_lookup(grids: np.ndarray, e: float, ec: float, e_max: float, ec_max: float,
                    cells_per_term: int) -> tuple[float, float, float]:
    """(dkp, dki, dkd) at (e, ec), clipped to [-e_max, e_max] x [-ec_max, ec_max], from the
    grids (3, n, n): piecewise-linear interpolation on the triangle of the cell that holds the
    point (the module docstring: the cells split along the diagonal on the surface's kink)."""
    n = grids.shape[1]
    fe = (min(max(e, -e_max), e_max) + e_max) * ((n - 1) / (2.0 * e_max))
    fc = (min(max(ec, -ec_max), ec_max) + ec_max) * ((n - 1) / (2.0 * ec_max))
    i = min(int(fe), n - 2)
    j = min(int(fc), n - 2)
    u = fe - i
    v = fc - j
    m = cells_per_term
    out = np.empty(3)
    for o in range(3):
        g = grids[o]
        if i % m + j % m == m - 1:          # kink on the anti-diagonal (i+1, j)-(i, j+1)
            v10, v01 = g[i + 1, j], g[i, j + 1]
            if u + v <= 1.0:
                v00 = g[i, j]
                out[o] = v00 + u * (v10 - v00) + v * (v01 - v00)
            else:
                v11 = g[i + 1, j + 1]
                out[o] = v11 + (1.0 - u) * (v01 - v11) + (1.0 - v) * (v10 - v11)
        else:                               # main diagonal (i, j)-(i+1, j+1)
            v00, v11 = g[i, j], g[i + 1, j + 1]
            if u >= v:
                v10 = g[i + 1, j]
                out[o] = v00 + u * (v10 - v00) + v * (v11 - v10)
            else:
                v01 = g[i, j + 1]
                out[o] = v00 + v * (v01 - v00) + u * (v11 - v01)
    return out[0], out[1], out[2]


class FuzzySurface:
    """The compiled control surface: ``surface(e, ec) -> (dkp, dki, dkd)`` in plain floats."""

    def __init__(self, fuzzy: FuzzyPidParams):
        ranges = _half_ranges(fuzzy)
        self._e_max, self._ec_max = ranges["e"], ranges["ec"]
        self._cells_per_term = (_SURFACE_POINTS - 1) // 6
        self._grids = np.ascontiguousarray(surface_grid(fuzzy), dtype=np.float64)  # (3, n, n)

    def __call__(self, e: float, ec: float) -> tuple[float, float, float]:
        """Piecewise-linear interpolation on the triangle of the cell that holds (e, ec)."""
        return _surface_lookup(self._grids, e, ec, self._e_max, self._ec_max,
                               self._cells_per_term)


@functools.lru_cache(maxsize=8)
def compile_surface(fuzzy: FuzzyPidParams) -> FuzzySurface:
    """The surface of these fuzzy parameters, once per process (shipped, or compiled: ~1 s)."""
    return FuzzySurface(fuzzy)


def compare_surrogate(params: Params, n_points: int = 1000, seed: int = 0,
                      n_timed: int = 50) -> dict[str, float]:
    """The compiled surface against scikit-fuzzy at n_points uniform random (e, e_c).

    Returns the mean cost of one surface lookup and of one scalar ``compute()`` (us; the latter
    timed on the first n_timed points, it costs tens of ms), their ratio, and the largest
    absolute difference as a fraction of the output's half-range (worst output, and per
    output). The reference values come from one array-valued ``compute()`` over all points
    (scikit-fuzzy's same inference, vectorised; identical to the scalar calls)."""
    fuzzy = params.fuzzy
    ranges = _half_ranges(fuzzy)
    rng = np.random.default_rng(seed)
    e = rng.uniform(-ranges["e"], ranges["e"], n_points)
    ec = rng.uniform(-ranges["ec"], ranges["ec"], n_points)
    pts = list(zip(e.tolist(), ec.tolist()))
    surface = compile_surface(fuzzy)
    scalar = build_skfuzzy_simulation(fuzzy)
    timed = pts[:max(1, min(n_timed, n_points))]
    t0 = time.perf_counter()
    for x, y in timed:
        skfuzzy_gains(scalar, x, y)
    skfuzzy_us = (time.perf_counter() - t0) / len(timed) * 1e6
    repeats = 20
    t0 = time.perf_counter()
    for _ in range(repeats):
        for x, y in pts:
            surface(x, y)
    surrogate_us = (time.perf_counter() - t0) / (repeats * n_points) * 1e6
    reference = np.stack(skfuzzy_gains(build_skfuzzy_simulation(fuzzy), e, ec), axis=1)
    errors = np.abs(np.array([surface(x, y) for x, y in pts]) - reference)
    fractions = errors.max(axis=0) / np.array([ranges[name] for name in OUTPUTS])
    result = {"surrogate_us": surrogate_us, "skfuzzy_us": skfuzzy_us,
              "speedup": skfuzzy_us / surrogate_us, "max_abs_error": float(fractions.max())}
    result.update({f"max_abs_error_{name}": float(f) for name, f in zip(OUTPUTS, fractions)})
    return result


@dataclass(frozen=True)
class FuzzyPidDebug:
    """One update's record: e (m/s), e_c (m/s^2), the adapted gains, the integral (m) and
    whether the demand was clipped."""
    error_mps: float
    error_rate_mps2: float
    kp: float
    ki: float
    kd: float
    integral_m: float
    saturated: bool


class FuzzyPid:
    """``update(speed, target) -> (acceleration demand m/s^2, FuzzyPidDebug)`` per period dt_s."""

    def __init__(self, params: Params, dt_s: float):
        if not dt_s > 0.0:
            raise ValueError(f"dt_s must be > 0, got {dt_s!r}")
        self.params = params
        self.dt_s = dt_s
        self._surface = compile_surface(params.fuzzy)
        self._a_max = params.vehicle.accel_max_mps2
        self._a_min = -params.vehicle.brake_max_mps2
        self.reset()

    def reset(self) -> None:
        """Clear the integral and the previous speed (a new episode)."""
        self._integral = 0.0
        self._prev_speed: float | None = None

    def update(self, speed_mps: float, target_speed_mps: float) -> tuple[float, FuzzyPidDebug]:
        """The longitudinal acceleration demand for this period, eqs (45)-(46)."""
        fz = self.params.fuzzy
        e = target_speed_mps - speed_mps                                     # eq (45) e
        prev = speed_mps if self._prev_speed is None else self._prev_speed
        ec = (prev - speed_mps) / self.dt_s                                  # eq (45) e_c
        self._prev_speed = speed_mps
        dkp, dki, dkd = self._surface(e, ec)
        kp, ki, kd = fz.kp0 + dkp, fz.ki0 + dki, fz.kd0 + dkd               # eq (46)
        integral = self._integral + e * self.dt_s
        demand = kp * e + ki * integral + kd * ec
        if (demand > self._a_max and e > 0.0) or (demand < self._a_min and e < 0.0):
            integral = self._integral                                        # anti-windup
            demand = kp * e + ki * integral + kd * ec
        self._integral = integral
        accel = min(max(demand, self._a_min), self._a_max)
        return accel, FuzzyPidDebug(error_mps=e, error_rate_mps2=ec, kp=kp, ki=ki, kd=kd,
                                    integral_m=integral, saturated=accel != demand)
