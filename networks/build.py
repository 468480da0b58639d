"""Builds the packaged road, sumo_apf/data/two_lane.net.xml, from this folder's two_lane.nod.xml +
two_lane.edg.xml with SUMO's netconvert: a straight 3000 m road along +X, two 3.75 m lanes
centred on y = 0 (spreadType="center": lane 0 at y = -1.875, lane 1 at y = +1.875), 120 km/h.

    python networks/build.py [--out PATH]

Coordinates are kept as given (no normalisation) and written with 3 decimals (-1.875, not -1.88).
Reference: https://sumo.dlr.de/docs/netconvert.html
"""
from __future__ import annotations

import argparse
import os
import subprocess
from pathlib import Path

from sumo_apf.sim.network import NET_FILE
from sumo_apf.sim.sumo_paths import binary

NETWORK_DIR = Path(__file__).resolve().parent  # the node and edge sources


def build(out: Path = NET_FILE) -> Path:
    """Runs netconvert on the committed node and edge files; returns the written net file."""
    out = Path(out).resolve()
    subprocess.run(
        [str(binary("netconvert")),
         "--node-files", "two_lane.nod.xml", "--edge-files", "two_lane.edg.xml",
         "--output-file", os.path.relpath(out, NETWORK_DIR),
         "--offset.disable-normalization", "true", "--no-turnarounds", "true",
         "--no-internal-links", "true", "--precision", "3"],
        cwd=NETWORK_DIR, check=True, capture_output=True, text=True)
    return out


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=NET_FILE, help="net file to write")
    build(parser.parse_args().out)
