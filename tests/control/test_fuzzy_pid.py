"""The fuzzy-PID, eqs (45)-(46): rule tables, the compiled surface vs scikit-fuzzy, the PID."""
import subprocess
import sys

import numpy as np
import pytest

from sumo_apf.control import fuzzy_pid
from sumo_apf.control.fuzzy_pid import (
    FuzzyPid,
    compare_surrogate,
    compile_surface,
    mamdani_surface,
    ship_surface,
    surface_grid,
    surface_key,
    term_triangles,
)
from sumo_apf.control.fuzzy_rules import DKD_RULES, DKI_RULES, DKP_RULES, RULE_TABLES, TERMS
from sumo_apf.params import build_params
from sumo_apf.vehicle.dynamics import BicycleModel
from sumo_apf.vehicle.state import EgoState

DT_S = 0.05
LEVEL = {term: k - 3 for k, term in enumerate(TERMS)}


def levels(table):
    """A rule table as integers -3 (NB) .. 3 (PB)."""
    return np.array([[LEVEL[c] for c in row] for row in table])


def test_rule_tables_are_the_literatures():
    """Eq (46) rule bases (Liu Jinkun's tables): 7 x 7 over NB..PB; spot cells of the printed
    tables; Delta k_p falls and Delta k_i rises with both e and e_c; the e = PS row of
    Delta k_d is all Z; the e = Z rows of Delta k_p and Delta k_i are antisymmetric in e_c."""
    for table in RULE_TABLES.values():
        assert len(table) == 7 and all(len(row) == 7 and set(row) <= set(TERMS) for row in table)
    kp, ki, kd = levels(DKP_RULES), levels(DKI_RULES), levels(DKD_RULES)
    assert (DKP_RULES[0][0], DKP_RULES[6][6], DKP_RULES[3][3], DKP_RULES[1][6]) == (
        "PB", "NB", "Z", "NS")
    assert (DKI_RULES[0][0], DKI_RULES[6][6], DKI_RULES[4][6]) == ("NB", "PB", "PB")
    assert (DKD_RULES[0][0], DKD_RULES[0][3], DKD_RULES[5][1], DKD_RULES[6][0]) == (
        "PS", "NB", "NS", "PB")
    assert np.all(np.diff(kp, axis=0) <= 0) and np.all(np.diff(kp, axis=1) <= 0)
    assert np.all(np.diff(ki, axis=0) >= 0) and np.all(np.diff(ki, axis=1) >= 0)
    assert np.all(kd[4] == 0)
    assert np.array_equal(kp[3], -kp[3][::-1]) and np.array_equal(ki[3], -ki[3][::-1])


def test_surface_hand_computed_points():
    """Mamdani + centroid (eq 46): at (0, 0) only rule (Z, Z) fires fully: Delta k_p = Delta k_i
    = centroid of Z = 0, Delta k_d = centroid of NS = -range/3. At (-6, -6) only (NB, NB) fires:
    PB, NB, PS, whose shoulder triangles [2R/3, R, R] have centroid 8R/9."""
    fuzzy = build_params().fuzzy
    surface = compile_surface(fuzzy)
    assert surface(0.0, 0.0) == pytest.approx((0.0, 0.0, -fuzzy.dkd_range / 3), abs=1e-12)
    assert surface(-6.0, -6.0) == pytest.approx(
        (8 * fuzzy.dkp_range / 9, -8 * fuzzy.dki_range / 9, fuzzy.dkd_range / 3), rel=1e-9)
    assert surface(-50.0, -50.0) == surface(-6.0, -6.0)               # inputs clipped
    assert term_triangles(6.0)[0] == (-6.0, -6.0, -4.0)


def test_surface_antisymmetry_where_the_tables_are():
    """Row e = Z of Delta k_p and Delta k_i and column e_c = Z of Delta k_i are antisymmetric,
    so the surface is odd along those lines."""
    surface = compile_surface(build_params().fuzzy)
    for x in np.linspace(0.1, 6.0, 17):
        assert surface(0.0, x)[0] == pytest.approx(-surface(0.0, -x)[0], abs=1e-12)
        assert surface(0.0, x)[1] == pytest.approx(-surface(0.0, -x)[1], abs=1e-12)
        assert surface(x, 0.0)[1] == pytest.approx(-surface(-x, 0.0)[1], abs=1e-12)


def test_surrogate_agrees_with_scikit_fuzzy():
    """The compiled lookup equals scikit-fuzzy's compute() within 2 % of each output's
    half-range at 1000 random (e, e_c) (eq 46's Delta k), and is much cheaper."""
    result = compare_surrogate(build_params(), n_points=1000, seed=0, n_timed=3)
    for name in ("dkp", "dki", "dkd"):
        assert result[f"max_abs_error_{name}"] <= 0.02
    assert result["speedup"] > 100.0


def test_scikit_fuzzy_is_not_imported_to_run_the_controller():
    """The surface compiles without scikit-fuzzy: importing and running the PID leaves it out."""
    code = ("import sys; from sumo_apf.params import build_params; "
            "from sumo_apf.control.fuzzy_pid import FuzzyPid; "
            "FuzzyPid(build_params(), 0.05).update(10.0, 12.0); "
            "print('skfuzzy' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"


def test_compiled_surface_is_cached_per_parameters():
    """Equal fuzzy parameters share one compiled surface (many episodes, one compilation)."""
    assert compile_surface(build_params().fuzzy) is compile_surface(build_params().fuzzy)
    other = build_params({"fuzzy.dkp_range": 1.0}).fuzzy
    assert compile_surface(other) is not compile_surface(build_params().fuzzy)


def test_speed_step_settles_within_braking_limit():
    """A 20 -> 10 m/s target step through the bicycle model's drive lag: the demand stays in
    [-brake_max, accel_max] and the speed settles within 0.5 m/s of the target by 6 s."""
    params = build_params()
    pid, model = FuzzyPid(params, DT_S), BicycleModel(params.vehicle)
    ego, speeds, demands = EgoState(0.0, 0.0, 0.0, 20.0), [], []
    for _ in range(round(15.0 / DT_S)):
        accel, _ = pid.update(ego.vx_mps, 10.0)
        ego = model.step(ego, 0.0, accel, DT_S)
        speeds.append(ego.vx_mps)
        demands.append(accel)
    speeds = np.array(speeds)
    assert min(demands) >= -params.vehicle.brake_max_mps2 and max(demands) <= 3.0
    assert min(demands) == -params.vehicle.brake_max_mps2           # it did brake hard
    assert np.all(np.abs(speeds[round(6.0 / DT_S):] - 10.0) <= 0.5)
    assert abs(speeds[-1] - 10.0) < 0.05


def test_integral_and_anti_windup():
    """Eq (46) PID: unsaturated, the integral is sum(e dt) (0.1 m/s for 10 steps: 0.05 m);
    saturated by a large error, the integral is frozen and the demand is accel_max."""
    params = build_params()
    pid = FuzzyPid(params, DT_S)
    for _ in range(10):
        accel, debug = pid.update(19.9, 20.0)
    assert not debug.saturated and debug.integral_m == pytest.approx(0.05, rel=1e-12)
    assert accel == pytest.approx(debug.kp * 0.1 + debug.ki * 0.05, rel=1e-12)
    pid.reset()
    for _ in range(100):
        accel, debug = pid.update(10.0, 20.0)
    assert accel == params.vehicle.accel_max_mps2 and debug.saturated
    assert debug.integral_m == 0.0


def test_shipped_surface_is_the_compiled_one_of_the_defaults():
    """The packaged grid is keyed for the default parameters and equals a fresh compilation
    exactly (rebuild it with ship_surface when the default rule base or ranges change); the
    surface built on it agrees with scikit-fuzzy (test_surrogate_agrees_with_scikit_fuzzy)."""
    fuzzy = build_params().fuzzy
    shipped = fuzzy_pid._shipped_grid(surface_key(fuzzy))
    assert shipped is not None, "sumo_apf/data/fuzzy_surface.npz is stale: run ship_surface"
    fresh = mamdani_surface(fuzzy, *fuzzy_pid._surface_axes(fuzzy))
    assert np.array_equal(shipped, fresh)


def test_surface_key_follows_rules_and_ranges_not_gains(monkeypatch):
    """Another range or rule table gives another key, so that grid is compiled, not the shipped
    one taken: with Delta k_p's range halved its output halves (the centroid scales with the
    universe) and the other two stay; the PID's base gains do not enter the surface."""
    base = build_params().fuzzy
    assert surface_key(build_params({"fuzzy.kp0": 2.0}).fuzzy) == surface_key(base)
    other = build_params({"fuzzy.dkp_range": 0.5 * base.dkp_range}).fuzzy
    assert surface_key(other) != surface_key(base)
    assert fuzzy_pid._shipped_grid(surface_key(other)) is None
    compiled, shipped = surface_grid(other), surface_grid(base)
    assert np.allclose(compiled[0], 0.5 * shipped[0], rtol=0.0, atol=1e-12)
    assert np.array_equal(compiled[1:], shipped[1:])
    key = surface_key(base)
    monkeypatch.setattr(fuzzy_pid, "RULE_TABLES",
                        dict(RULE_TABLES, dkd=tuple(reversed(RULE_TABLES["dkd"]))))
    assert surface_key(base) != key


def test_ship_surface_writes_grid_and_key(tmp_path, monkeypatch):
    """ship_surface's file is what surface_grid reads back for its parameters."""
    fuzzy = build_params({"fuzzy.dkp_range": 0.5}).fuzzy
    ship_surface(fuzzy, tmp_path / "s.npz")
    monkeypatch.setattr("sumo_apf.data.data_file", lambda name: tmp_path / "s.npz")
    grid = fuzzy_pid._shipped_grid(surface_key(fuzzy))
    assert grid is not None and grid.shape == (3, 241, 241)
    assert fuzzy_pid._shipped_grid(surface_key(build_params().fuzzy)) is None


def test_lookup_kernel_equals_its_plain_python():
    """The compiled surface lookup gives its plain-Python function's numbers at random points,
    the grid's nodes, both kinds of triangle and beyond the universe (clipped)."""
    fuzzy = build_params().fuzzy
    grids = np.ascontiguousarray(surface_grid(fuzzy))
    rng = np.random.default_rng(1)
    points = [*rng.uniform(-7.0, 7.0, (200, 2)), (0.0, 0.0), (6.0, -6.0), (2.0, 1.0), (-9.0, 9.0)]
    kernel = fuzzy_pid._surface_lookup
    for e, ec in points:
        args = (grids, float(e), float(ec), fuzzy.e_range_mps, fuzzy.ec_range_mps2, 40)
        np.testing.assert_allclose(kernel(*args), kernel.py_func(*args), rtol=1e-13, atol=1e-15)
