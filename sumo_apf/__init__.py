"""sumo_apf: SUMO co-simulation of an ego driven by the improved APF planner, a lateral MPC and a
longitudinal fuzzy-PID, for batch collision-avoidance experiments."""

__version__ = "0.1.0"
