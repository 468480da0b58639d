"""Scenario files: the paper's three load as the paper describes them; every bad input is one
InputError naming the file and the key."""
import textwrap
from pathlib import Path

import numpy as np
import pytest

from sumo_apf.errors import InputError
from sumo_apf.io.scenario import is_valid_key, load_scenario, resolve_actors

SCENARIOS = Path(__file__).resolve().parents[2] / "experiments" / "scenarios"

BASE = """
name = "t"
duration_s = 5.0
step_s = 0.05
[ego]
lane = 0
speed_kmh = 72.0
start_m = 100.0
[[actors]]
id = "OB"
lane = 0
offset_m = 50.0
speed_kmh = 36.0
"""


def write(tmp_path: Path, text: str) -> Path:
    path = tmp_path / "s.toml"
    path.write_text(textwrap.dedent(text))
    return path


def test_paper_scenarios_match_section_v():
    s1 = load_scenario(SCENARIOS / "scenario1.toml")
    ob = s1.actors[0]
    assert (s1.ego.speed_kmh, ob.offset_m, ob.speed_kmh, ob.lane) == (72.0, (50.0, 50.0), (36.0, 36.0), 0)
    s2 = load_scenario(SCENARIOS / "scenario2.toml")
    f2 = [a for a in s2.actors if a.id == "F"][0]
    assert (f2.lane, f2.speed_kmh) == (1, (36.0, 36.0))
    s3 = load_scenario(SCENARIOS / "scenario3.toml")
    f3 = [a for a in s3.actors if a.id == "F"][0]
    assert (f3.lane, f3.offset_m, f3.speed_kmh) == (1, (20.0, 20.0), (64.8, 64.8))


def test_overrides_reach_scenario_and_params(tmp_path):
    s = load_scenario(write(tmp_path, BASE), {"ego.speed_kmh": 90, "apf.k_rp": 12,
                                              "actors.OB.speed_kmh": 20, "planner.kind": "sumo"})
    assert s.ego.speed_kmh == 90.0 and s.params.apf.k_rp == 12.0
    assert s.actors[0].speed_kmh == (20.0, 20.0) and s.planner_kind == "sumo"


def test_ranges_are_drawn_from_the_seed(tmp_path):
    s = load_scenario(write(tmp_path, BASE.replace("offset_m = 50.0", "offset_m = [40.0, 80.0]")))
    a = resolve_actors(s, np.random.default_rng(3))[0]
    b = resolve_actors(s, np.random.default_rng(3))[0]
    c = resolve_actors(s, np.random.default_rng(4))[0]
    assert a == b and 40.0 <= a.offset_m <= 80.0 and a.offset_m != c.offset_m


@pytest.mark.parametrize("edit, fragment", [
    (("duration_s = 5.0", "duration_s = 5.0\ncolour = 1"), "colour: unknown key"),
    (("step_s = 0.05", "step_s = 0.0"), "step_s: must be > 0"),
    (("step_s = 0.05", "step_s = -1"), "step_s: must be > 0"),
    (("speed_kmh = 72.0", "speed_kmh = -5.0"), "ego.speed_kmh: must be >= 0"),
    (("speed_kmh = 72.0", 'speed_kmh = "fast"'), "ego.speed_kmh: expected a number"),
    (("lane = 0\nspeed_kmh = 72.0", "lane = 2\nspeed_kmh = 72.0"), "ego.lane: lane 2 does not exist"),
    (("offset_m = 50.0", "offset_m = 2.0"), "actors.OB.offset_m: 'OB' overlaps 'ego'"),
    (("offset_m = 50.0", "offset_m = 5000.0"), "off the 3000 m road"),
    (("speed_kmh = 36.0", "speed_kmh = 36.0\nbehavior = \"wild\""), "actors.OB.behavior"),
    (("speed_kmh = 36.0", "speed_kmh = 36.0\nwings = 2"), "actors[0].wings: unknown key"),
    (("[ego]", "[planner]\nkind = \"rrt\"\n[ego]"), "planner.kind: 'rrt' is not one of"),
    (("[ego]", "[params]\n\"apf.k_rp\" = -3\n[ego]"), "apf.k_rp: -3.0 is out of range"),
    (("[ego]", "[params]\n\"apf.nope\" = 1\n[ego]"), "apf.nope: unknown parameter"),
    (("[ego]", "[traffic]\nflow_vph_per_lane = -1\n[ego]"), "traffic.flow_vph_per_lane: must be >= 0"),
    (("name = \"t\"", "name = \"t\"\nname2 = "), "not valid TOML"),
])
def test_bad_scenarios_name_file_and_key(tmp_path, edit, fragment):
    path = write(tmp_path, BASE.replace(*edit, 1))
    with pytest.raises(InputError) as info:
        load_scenario(path)
    message = str(info.value)
    assert message.startswith(str(path)) and fragment in message and "\n" not in message


def test_missing_file_and_bad_override(tmp_path):
    with pytest.raises(InputError, match="no such scenario file"):
        load_scenario(tmp_path / "absent.toml")
    with pytest.raises(InputError, match="actors.XX.speed_kmh: no actor"):
        load_scenario(write(tmp_path, BASE), {"actors.XX.speed_kmh": 3})


def test_is_valid_key():
    for key in ("traffic.flow_vph_per_lane", "planner.kind", "apf.k_rp", "perception.noise_std_m",
                "duration_s", "actors.OB.speed_kmh"):
        assert is_valid_key(key), key
    for key in ("traffic.flow", "apf.nope", "colour", "ego", "actors.OB"):
        assert not is_valid_key(key), key


def test_overlap_check_uses_the_scenarios_own_ego_length(tmp_path):
    path = write(tmp_path, BASE.replace("offset_m = 50.0", "offset_m = 6.0"))
    load_scenario(path)  # 4.5 m cars 6 m apart: no overlap
    with pytest.raises(InputError, match="'OB' overlaps 'ego'"):
        load_scenario(path, {"vehicle.length_m": 9.0})


def test_a_utf8_bom_is_allowed(tmp_path):
    plain = load_scenario(write(tmp_path, BASE))
    bom = tmp_path / "bom.toml"
    bom.write_bytes(b"\xef\xbb\xbf" + textwrap.dedent(BASE).encode("utf-8"))
    with_bom = load_scenario(bom)
    assert (with_bom.name, with_bom.ego, with_bom.actors) == (plain.name, plain.ego, plain.actors)


def test_a_directory_is_not_a_scenario_file(tmp_path):
    with pytest.raises(InputError, match="is a directory, not a scenario file"):
        load_scenario(tmp_path)


@pytest.mark.parametrize("step_s", [0.01, 0.05, 0.125, 0.5])
def test_whole_millisecond_steps_in_range_are_accepted(tmp_path, step_s):
    assert load_scenario(write(tmp_path, BASE), {"step_s": step_s}).step_s == step_s
