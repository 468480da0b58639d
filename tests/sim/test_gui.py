"""`sumo-apf gui` drives the same episode in sumo-gui over TraCI (on a virtual screen here)."""
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

SCENARIO1 = Path(__file__).resolve().parents[2] / "experiments" / "scenarios" / "scenario1.toml"
XVFB_RUN = shutil.which("xvfb-run")


@pytest.mark.skipif(XVFB_RUN is None and os.environ.get("CI") != "true",
                    reason="xvfb-run not installed (.ci/run installs it; in CI this fails)")
def test_gui_runs_the_episode_in_sumo_gui(tmp_path):
    assert XVFB_RUN is not None, "CI: xvfb-run is missing (apt-get install xvfb)"
    proc = subprocess.run([XVFB_RUN, "-a", sys.executable, "-m", "sumo_apf.cli", "gui",
                           str(SCENARIO1), "--set", "duration_s=1"], cwd=tmp_path,
                          capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr[-2000:]
    assert "scenario1: status ok" in proc.stdout
    assert not any(tmp_path.iterdir())  # gui writes nothing
