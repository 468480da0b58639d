"""Named parameter presets: dotted key -> value, applied under a run's own overrides.

``paper`` is the paper's form: every change beyond the paper (README, "How we read the paper")
switched off. A preset sits under the file's ``[params]``, a sweep axis and ``--set``: those win.
"""
from __future__ import annotations

from collections.abc import Mapping
from types import MappingProxyType
from typing import Any

from sumo_apf.errors import InputError

#: The paper's form. Each key is a parameter whose doc says "beyond the paper" (or the switch of
#: a parameter group beyond it); the value is the one that gives the paper's model.
PAPER_PRESET: Mapping[str, Any] = MappingProxyType({
    # eqs (1)-(6): |Delta L| <= d_0 refuses the lane change whatever the gap
    "safety.dl_zero_refuses": 1,
    # the paper's spacing test alone, no MOBIL incentive criterion
    "safety.lc_requires_gain": 0,
    # eqs (1)-(3) alone for the rear gap: no RSS distance to a faster rear car over the change
    "safety.lc_rear_rss": 0,
    # the lane change alone is tested, not the overtake it begins
    "safety.lc_overtake_rear": 0,
    # a lane change that must brake is tested like any other
    "safety.lc_braking_rear": 0,
    # a lane change, once begun, goes on whatever its target lane's rear gap does
    "safety.lc_abort": 0,
    # eq (23) uncapped: 60 m/s is the field's upper bound, above any closing speed on a road
    "apf.threat_speed_cap_mps": 60.0,
    # eq (32): the path's direction v F/|F| with the obstacles' full longitudinal repulsion
    "apf.path_fx_repulsion_share": 1.0,
    # eq (32): no lateral-speed floor in LC
    "apf.lc_lateral_floor": 0,
    # eq (32): the path keeps apf.path_ay_max_g whatever the urgency (<= it: off)
    "apf.path_ay_urgent_g": 0.0,
    # eq (32): the path keeps apf.path_heading_max_deg whatever the urgency (<= it: off)
    "apf.path_heading_urgent_deg": 0.0,
    # the urgency test asks no clearance before contact (inert once path_ay_urgent_g is off)
    "apf.lc_clear_ttc_s": 0.0,
    # eq (14): the walls alone, no margin from the road's outer edges
    "apf.edge_margin_m": 0.0,
    # eq (44): the target steps to OB's speed; the footprint cap at the touched vehicle's speed.
    # The following law's other speed.* parameters are read only with acc_enabled = 1
    "speed.acc_enabled": 0,
    # a cut-in counts once it meets the planned footprint
    "speed.cut_in_horizon_s": 0.0,
    # no emergency layer (speed.aeb_delay_s, speed.aeb_margin_m are read only with it)
    "speed.aeb_enabled": 0,
    # an emergency brake released as soon as its test fails (read only with aeb_enabled)
    "speed.aeb_release_share": 1.0,
    # no RSS longitudinal guard on deferred braking
    "speed.rss_guard": 0,
    # a cut-in is predicted at its own lateral speed only
    "speed.cut_in_lateral_mps": 0.0,
    # the paper's road is straight: no curve speed limit (curve.decel_mps2 is then not read)
    "curve.ay_comfort_mps2": 0.0,
    # the paper's car brakes at Table 1's a_be at most
    "vehicle.brake_max_mps2": 5.47,
})

#: What is beyond the paper but not in PAPER_PRESET (a dotted key or a whole group), and why:
#: measurement and other planners' settings, which do not move the improved APF off the paper.
LEFT_OUT: Mapping[str, str] = MappingProxyType({
    "metrics.contact_resolution_m": "a measurement: contact sampled between steps, the planner "
                                    "does not read it",
    "perception": "a measurement harness; its default (0 noise, 0 latency) is already the "
                  "paper's perfect perception",
    "careful": "the reference driver planner.kind = \"careful_driver\", not the paper's planner",
})

PRESETS: Mapping[str, Mapping[str, Any]] = MappingProxyType({"paper": PAPER_PRESET})


def preset_overrides(name: Any, where: str = "preset") -> dict[str, Any]:
    """The overrides of preset ``name``; InputError naming ``where`` and the name if unknown."""
    if not isinstance(name, str) or name not in PRESETS:
        raise InputError(f"{where}: {name!r} is not a preset (known: {', '.join(PRESETS)})")
    return dict(PRESETS[name])
