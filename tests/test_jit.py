"""The compiled core's cache: the first run compiles once and says so, later processes load the
compiled code (no compiling), and nothing is written into the package's folder."""
import os
import subprocess
import sys
from pathlib import Path

import sumo_apf

# a process that imports one kernel module, runs compile_once, calls the kernel and reports
# what numba's dispatcher did (its cache hits and misses)
PROBE = """
from sumo_apf.jit import compile_once
from sumo_apf.planner.safety_distance import braking_distance_m
print("compiled_s", compile_once())
assert braking_distance_m(20.0, 10.0, 5.47, 5.47, 1.0) > 0.0
stats = braking_distance_m.stats
print("hits", sum(stats.cache_hits.values()), "misses", sum(stats.cache_misses.values()))
"""


def run_probe(cache: Path) -> tuple[str, str]:
    env = {k: v for k, v in os.environ.items() if k not in ("NUMBA_CACHE_DIR", "NUMBA_DISABLE_JIT")}
    env["SUMO_APF_NUMBA_CACHE"] = str(cache)
    done = subprocess.run([sys.executable, "-c", PROBE], env=env, capture_output=True, text=True, check=True)
    return done.stdout, done.stderr


def test_the_first_run_compiles_once_with_one_line_and_the_next_loads_the_cache(tmp_path):
    first_out, first_err = run_probe(tmp_path / "cache")
    assert first_err.count("compiling the numba kernels") == 1 and "compiled_s 0.0" not in first_out
    second_out, second_err = run_probe(tmp_path / "cache")
    assert second_err == "" and "compiled_s 0.0" in second_out
    assert "hits 1 misses 0" in second_out   # the call found what the first run compiled
    folders = list((tmp_path / "cache").iterdir())
    assert len(folders) == 1 and (folders[0] / "compiled").exists()
    package = Path(sumo_apf.__file__).parent
    assert not any(package.rglob("*.nbi")) and not any(package.rglob("*.nbc"))
