"""examples/plan_and_plot.py runs and writes its picture."""
import os
import subprocess
import sys

from conftest import SOURCE


def test_the_example_plans_simulates_and_writes_a_png(tmp_path):
    out = tmp_path / "plan.png"
    done = subprocess.run([sys.executable, str(SOURCE / "examples" / "plan_and_plot.py"), "--out", str(out)],
                          capture_output=True, text=True, env=dict(os.environ, MPLBACKEND="Agg"), timeout=300)
    assert done.returncode == 0, done.stderr
    assert "plan ok" in done.stdout
    data = out.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 20000
