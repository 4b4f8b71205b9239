"""examples/explore.py runs on small fig5- and fig6-style sweeps.

Source of the expected numbers: the results file read with plain h5py (not through
roasweep.open_results, which the example uses).
"""
import subprocess
import sys

import h5py
import numpy as np

import roasweep
from conftest import SOURCE_DIR, run_sweep

# The six-point sweep of the reduced regression test (media x slew rates, beta fixed).
FIG5 = (SOURCE_DIR / "tests" / "baselines" / "ctest_small.toml").read_text()

FIG6 = """[model]
medium = "olive_oil"
[controller]
beta = 1e-6
[roa]
tol_mm = 0.05
[sweep]
mode = "grid"
[[sweep.axis]]
key = "radius_mm"
values = [0.3, 0.6]
"""


def test_explore_selects_plots_and_compares(tmp_path):
    fig5 = run_sweep(tmp_path, "fig5", FIG5)
    fig6 = run_sweep(tmp_path, "fig6", FIG6)
    png = tmp_path / "explore.png"
    r = subprocess.run([sys.executable, str(SOURCE_DIR / "examples" / "explore.py"), "--fig5", str(fig5),
                        "--fig6", str(fig6), "--out", str(png), "--radii-mm", "0.3", "0.6"],
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert png.stat().st_size > 10000
    with h5py.File(fig5, "r") as f:
        i = list(f["axes/medium"].asstr()[()]).index("soybean_oil")
        j = int(np.argmin(abs(f["axes/slew_rate"][()] - 0.08162)))
        xL, xH = f["results/x_L"][i, j] * 1e3, f["results/x_H"][i, j] * 1e3
    assert f"soybean_oil, S = 81.62 mm/s: ROA' = [-{xL:.3f}, {xH:.3f}] mm" in r.stdout, r.stdout
    if roasweep._core is not None and hasattr(roasweep._core, "roa_json"):
        assert "largest difference 0 mm" in r.stdout, r.stdout
    else:
        assert "part 2 skipped: roasweep.roa" in r.stdout, r.stdout
