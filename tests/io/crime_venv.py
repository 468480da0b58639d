"""A virtual environment with commonroad-crime (tests/io/crime_requirements.txt), built once with
pip (it needs PyPI) and kept under the user's cache folder, keyed by the requirements and the
Python version; ``SUMO_APF_CRIME_VENV`` names another folder. It is built in a temporary folder
beside it and renamed into place, so a run that stops half-way leaves nothing that looks built,
and two runs building at once keep the first one's."""
from __future__ import annotations

import hashlib
import os
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

REQUIREMENTS = Path(__file__).with_name("crime_requirements.txt")


def venv_dir() -> Path:
    """Where the environment is (or will be)."""
    named = os.environ.get("SUMO_APF_CRIME_VENV")
    if named:
        return Path(named)
    key = hashlib.sha256(REQUIREMENTS.read_bytes() + sys.version.encode()).hexdigest()[:12]
    cache = Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache")
    return cache / "sumo_apf" / f"crime-venv-{key}"


def python_of(venv: Path) -> Path:
    return venv / "bin" / "python"


def ensure_venv() -> Path:
    """The environment's python, built first where missing; RuntimeError with pip's last lines
    where pip fails (no network, a package gone)."""
    venv = venv_dir()
    if (venv / "BUILT").is_file():
        return python_of(venv)
    venv.parent.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(prefix=venv.name + ".", dir=venv.parent))
    try:
        subprocess.run([sys.executable, "-m", "venv", str(tmp)], check=True)
        done = subprocess.run([str(python_of(tmp)), "-m", "pip", "install", "-q",
                               "--disable-pip-version-check", "-r", str(REQUIREMENTS)],
                              capture_output=True, text=True)
        if done.returncode != 0:
            tail = "\n".join((done.stdout + done.stderr).splitlines()[-15:])
            raise RuntimeError(f"pip could not install {REQUIREMENTS.name}:\n{tail}")
        (tmp / "BUILT").write_text(REQUIREMENTS.read_text())
        try:
            tmp.rename(venv)
        except OSError:  # another run built it meanwhile
            if not (venv / "BUILT").is_file():
                raise
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    return python_of(venv)
