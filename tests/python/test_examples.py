"""examples/python: the Table II, III and IV scripts run against the daemon (Table IV against
the sim arm) and save non-blank PNG figures."""

import os
import subprocess
import sys

import pytest

from conftest import SOURCE_DIR
from test_client import non_blank

SCRIPTS = os.path.join(SOURCE_DIR, "examples", "python")


@pytest.mark.parametrize("script, figures, needs_arm", [
    ("table2.py", ["table2_J1.png", "table2_J2.png"], False),
    ("table3.py", ["table3.png", "table3_trajectories.png"], False),
    ("table4.py", ["table4.png", "table4_optimal.png"], True),
])
def test_an_example_script_runs_and_saves_its_figures(request, daemon, tmp_path, script,
                                                      figures, needs_arm):
    args = [sys.executable, os.path.join(SCRIPTS, script), "--server", daemon.url,
            "--out", str(tmp_path), "--no-progress"]
    if needs_arm:
        request.getfixturevalue("arm")
        args += ["--driver", "arm-1", "--cycles", "1"]
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}  # the script finds it
    out = subprocess.run(args, capture_output=True, timeout=150, env=env)
    assert out.returncode == 0, out.stderr.decode()
    text = out.stdout.decode()
    assert "Table" in text
    for name in figures:
        assert f"figure: {tmp_path / name}" in text
        non_blank(tmp_path / name)
    if script == "table4.py":
        for label in ("optimal", "catalogue", "rigid", "K_min", "K_max", "3x", "0.4x"):
            assert f"\n{label} " in text
