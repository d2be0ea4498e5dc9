"""Every example script runs (with --quick: tiny and short) and writes the
PNGs it prints (STYLE item 25: examples are living docs)."""
import glob
import os
import subprocess
import sys

import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
EXAMPLES = sorted(p for p in glob.glob(os.path.join(ROOT, "examples", "python", "*.py"))
                  if not os.path.basename(p).startswith("_"))
#: the examples that take 1.5-7 s each (measured with --durations): the slow tier
SLOW = {"blob.py", "contact_eos.py", "demo.py", "hydrostatic_square.py", "kelvin_helmholtz.py",
        "rayleigh_taylor.py", "sedov_taylor.py", "sod_3d.py"}


def test_there_is_an_example_per_scene_and_a_demo():
    names = {os.path.basename(p) for p in EXAMPLES}
    for must in ("demo.py", "sod_shock_tube.py", "sod_3d.py", "hydrostatic_square.py",
                 "kelvin_helmholtz.py", "rayleigh_taylor.py", "sedov_taylor.py", "blob.py",
                 "contact_eos.py", "stiffened_tube.py", "impact_1d.py", "impact_2d.py"):
        assert must in names


@pytest.mark.parametrize("script", [
    pytest.param(p, marks=pytest.mark.slow) if os.path.basename(p) in SLOW else p for p in EXAMPLES],
    ids=os.path.basename)
def test_example_runs(script, tmp_path):
    r = subprocess.run([sys.executable, script, "--quick", "--out", str(tmp_path)], capture_output=True,
                       text=True, cwd=str(tmp_path), timeout=300)
    assert r.returncode == 0, r.stdout + r.stderr
    pngs = [ln.strip() for ln in r.stdout.splitlines() if ln.strip().endswith(".png")]
    assert pngs, r.stdout
    for p in pngs:
        assert os.path.getsize(p) > 1000, p
