"""The command line's bad-input paths: exit 2, one line naming what is wrong, nothing written."""
import subprocess
import sys
from pathlib import Path

import pytest

from sumo_apf.cli import main

SCENARIO1 = Path(__file__).resolve().parents[1] / "experiments" / "scenarios" / "scenario1.toml"


@pytest.mark.parametrize("argv, fragment", [
    (["scenario", "absent.toml"], "absent.toml: no such scenario file"),
    (["scenario", str(SCENARIO1), "--set", "apf.k_rp=-1"], "apf.k_rp: -1.0 is out of range"),
    (["scenario", str(SCENARIO1), "--set", "apf.unknown=1"], "apf.unknown: unknown parameter"),
    (["scenario", str(SCENARIO1), "--set", "ego.lane=5"], "ego.lane: lane 5 does not exist"),
    (["scenario", str(SCENARIO1), "--set", "noequals"], "expected KEY=VALUE"),
    (["scenario", str(SCENARIO1), "--seed", "x"], "invalid int value"),
    (["scenario", str(SCENARIO1), "--seed", "-1"], "--seed: -1 is not in 0.."),
    (["scenario", str(SCENARIO1), "--seed", "3000000000"], "--seed: 3000000000 is not in 0.."),
    (["frobnicate"], "invalid choice"),
    (["sweep", "absent_sweep.toml"], "absent_sweep.toml"),
])
def test_bad_input_exits_2_with_one_line_and_writes_nothing(tmp_path, capsys, argv, fragment):
    out = tmp_path / "out"
    code = main(argv + ["--out", str(out)] if argv[0] in ("scenario", "sweep") else argv)
    err = capsys.readouterr().err
    assert code == 2
    assert err.startswith("sumo-apf: error: ") and fragment in err and err.count("\n") == 1
    assert not out.exists()


def test_console_script_exit_code_2():
    proc = subprocess.run([sys.executable, "-m", "sumo_apf.cli", "scenario", "absent.toml"],
                          capture_output=True, text=True)
    assert proc.returncode == 2 and "Traceback" not in proc.stderr


def test_params_lists_every_key(capsys):
    from sumo_apf.params import known_keys

    assert main(["params"]) == 0
    out = capsys.readouterr().out
    assert all(f"`{key}`" in out for key in known_keys())


def test_version_names_ours_and_sumos(capsys):
    from importlib.metadata import version

    with pytest.raises(SystemExit) as done:
        main(["--version"])
    assert done.value.code == 0
    out = capsys.readouterr().out
    assert f"sumo-apf {version('sumo-apf')}" in out and f"SUMO {version('libsumo')}" in out
