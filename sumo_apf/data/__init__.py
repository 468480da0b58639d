"""Data the commands need, shipped inside the package: the bundled two-lane road
(``two_lane.net.xml``) and two more roads a scenario can name (``curved_two_lane.net.xml``,
``three_lane.net.xml``), all built from ``networks/`` by ``networks/build.py``, the vehicle types
(``vtypes.rou.xml``), a sumo-gui configuration of both (``two_lane.sumocfg``) and the bench's
scenario (``bench_overtake.toml``)."""
from __future__ import annotations

from importlib import resources
from pathlib import Path


def data_file(name: str) -> Path:
    """The installed path of the packaged data file ``name`` (SUMO needs real files: the package
    is installed unzipped, so the resource is a file on disk)."""
    path = Path(str(resources.files(__name__).joinpath(name)))
    if not path.is_file():
        raise FileNotFoundError(f"packaged data file missing: {path}")
    return path
