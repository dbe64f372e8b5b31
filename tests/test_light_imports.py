"""The small commands import only what they use (start-up time: benchmarks/bench_startup.py).

The Student-t quantile and the chi-square survival function come from ``scipy.special``
(``scipy.stats`` costs about a second of import); the fit's interval against
``scipy.stats`` itself is checked in test_pipeline_fit.py."""
from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest

HEAVY = ("scipy.stats", "matplotlib", "capytaine", "dask", "distributed", "control")


def test_fit_damping_imports_nothing_heavy(tmp_path):
    sweep = tmp_path / "six.csv"
    sweep.write_text("speed (m/s),surge (N)\n0.1,0.273\n0.2,1.06\n0.3,2.39\n0.4,4.253\n"
                     "0.5,6.539\n0.6,9.40\n")
    out = tmp_path / "spec.yaml"
    code = ("import sys, json\n"
            "from auvmodel.cli.main import cli\n"
            "try:\n"
            f"    cli.main(['fit-damping', {str(sweep)!r}, '--dof', 'surge', '-o', "
            f"{str(out)!r}, '-q'], standalone_mode=False)\n"
            "finally:\n"
            f"    print(json.dumps([m for m in {HEAVY!r} if m in sys.modules]))\n")
    res = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         timeout=120)
    assert res.returncode == 0, res.stderr
    assert out.exists()
    assert json.loads(res.stdout.strip().splitlines()[-1]) == []


@pytest.mark.parametrize("dof", [1, 2, 3, 4, 7, 30, 1000])
def test_t_quantile_from_scipy_special_equals_scipy_stats(dof):
    from scipy import special, stats
    assert special.stdtrit(dof, 0.975) == pytest.approx(stats.t.ppf(0.975, dof), rel=1e-12)


@pytest.mark.parametrize("dof", [1, 2, 5])
def test_chi_square_survival_from_scipy_special_equals_scipy_stats(dof):
    from scipy import special, stats
    q = np.array([0.01, 0.5, 3.0, 12.0])
    np.testing.assert_allclose(special.chdtrc(dof, q), stats.chi2.sf(q, dof), rtol=1e-12)



def test_family_table_of_the_registry_names_every_format_module():
    """A detection restricted to families imports only their modules: the table must hold
    every module that registers a format of the family."""
    from auvmodel.parsers import registry
    for fmt in registry.formats().values():
        module = fmt.reader.__module__.rsplit(".", 1)[1]
        assert fmt.family in registry._FAMILY_MODULES, fmt.name
        assert module in registry._FAMILY_MODULES[fmt.family], (fmt.name, module)


def test_a_family_read_loads_only_its_modules(tmp_path):
    sweep = tmp_path / "s.csv"
    sweep.write_text("speed (m/s),surge (N)\n0.1,0.27\n0.2,1.06\n")
    code = ("import sys\nfrom auvmodel.parsers import registry\n"
            f"t = registry.read({str(sweep)!r}, families=('table', 'sweep-file'))\n"
            "print(t.format, 'auvmodel.parsers.ros2_bag' in sys.modules, "
            "'auvmodel.parsers.wamit' in sys.modules)\n")
    res = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         timeout=120)
    assert res.returncode == 0, res.stderr
    assert res.stdout.split() == ["plain-table", "False", "False"]
