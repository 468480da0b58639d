"""Where SUMO is: the binaries of the eclipse-sumo wheel (``sumo.SUMO_HOME``), never a system SUMO
or the SUMO_HOME variable. Reference:
https://sumo.dlr.de/docs/Downloads.php#python_packages_virtual_environments
"""
from __future__ import annotations

from pathlib import Path


def sumo_home() -> Path:
    """The eclipse-sumo wheel's installation directory."""
    import sumo  # the wheel's package, not libsumo/traci

    return Path(sumo.SUMO_HOME)


def binary(name: str) -> Path:
    """The wheel's executable ``name`` (``sumo``, ``sumo-gui``, ``netconvert``, ...)."""
    path = sumo_home() / "bin" / name
    if not path.is_file():
        raise FileNotFoundError(f"SUMO binary {name!r} not found at {path} (is eclipse-sumo installed?)")
    return path
