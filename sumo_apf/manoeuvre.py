"""The ego's manoeuvres as the views show them (the trajectory record's ``manoeuvre`` column) and
the colours of the views (sumo-gui's and the animation's): the Okabe-Ito palette, told apart with
the common colour-vision deficiencies (M. Okabe, K. Ito, Color Universal Design, 2008)."""
from __future__ import annotations

LANE_KEEPING, LANE_CHANGE, FOLLOWING, EMERGENCY = "lane_keeping", "lane_change", "following", "emergency"

#: the ego's colour per manoeuvre (RGB, 0-255)
COLOURS: dict[str, tuple[int, int, int]] = {
    LANE_KEEPING: (0, 158, 115),   # bluish green
    LANE_CHANGE: (0, 114, 178),    # blue
    FOLLOWING: (230, 159, 0),      # orange
    EMERGENCY: (213, 94, 0),       # vermillion
}
FOCUS_COLOUR = (204, 121, 167)     # reddish purple: the vehicle the planner follows or yields to
PATH_COLOUR = (86, 180, 233)       # sky blue: the plan's reference path
