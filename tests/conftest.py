"""Shared test paths.  Real files from other projects are read from ../shared/corpus."""
from __future__ import annotations

import os
import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
FIXTURES = ROOT / "fixtures"
CISCREA = FIXTURES / "ciscrea"
BAD = FIXTURES / "bad"
SHARED = Path(os.environ.get("AUVMODEL_SHARED", ROOT.parent / "shared"))
CORPUS = SHARED / "corpus"

# How far a number read from a table may sit from the decimal printed in the file.  pandas 3
# converts correctly rounded (as float()); pandas 2's default converter, which the fast
# reader keeps for speed, is off in the last bits of 15-17-digit numbers: 9.9e-13 relative
# at worst on 600,000 random doubles.
PANDAS_MAJOR = int(__import__("pandas").__version__.split(".")[0])
PARSE_REL = 0.0 if PANDAS_MAJOR >= 3 else 2e-12


def corpus_folder(name: str) -> Path:
    """A folder of ../shared/corpus, or a clean skip saying where it was looked for."""
    folder = CORPUS / name
    if not folder.is_dir():
        pytest.skip(f"corpus folder {folder} is absent (it sits beside the repository as "
                    "../shared/corpus; set AUVMODEL_SHARED to point elsewhere)")
    return folder


@pytest.fixture
def corpus_cfd() -> Path:
    return corpus_folder("cfd")


@pytest.fixture
def corpus_wamit() -> Path:
    return corpus_folder("wamit")


@pytest.fixture
def corpus_tracking() -> Path:
    return corpus_folder("tracking")


@pytest.fixture(scope="session")
def ciscrea_build(tmp_path_factory):
    """`auvmodel build fixtures/ciscrea/manifest.yaml`, run once per session for the tests
    that only read its outputs: (output folder, the spec as loaded YAML, the click result).
    Tests must not write into the folder or change the spec.  The build takes seconds, so
    every test using this fixture is marked slow (below)."""
    import yaml
    from click.testing import CliRunner

    from auvmodel.cli.main import cli
    out = tmp_path_factory.mktemp("ciscrea-build")
    res = CliRunner().invoke(cli, ["build", str(CISCREA / "manifest.yaml"), "--outdir", str(out)])
    assert res.exit_code == 0, res.stderr
    return out, yaml.safe_load((out / "CISCREA.yaml").read_text()), res


def pytest_collection_modifyitems(config, items):
    """A test that needs the whole CISCREA build (``ciscrea_build``) is a slow test."""
    for item in items:
        if "ciscrea_build" in getattr(item, "fixturenames", ()):
            item.add_marker(pytest.mark.slow)


def decoupled_spec(second_source: bool = True) -> dict:
    """A test vehicle with its CG and CB at the reference point and W = B: every DOF
    decoupled.  Damping from a "cfd" source and, unless asked not to, an "exp" source (so
    the merged nominal carries intervals)."""
    import numpy as np

    from auvmodel.pipeline.core import spec as specs
    from auvmodel.pipeline.stages import damping_merge
    from auvmodel.pipeline.stages.rigid_body import put_rigid_body
    spec = specs.new_spec("test", rho=1000.0, g=9.81)
    for dof, lin, quad in (("surge", 2.0, 25.0), ("sway", 3.0, 48.0), ("heave", 1.0, 80.0),
                           ("roll", 0.1, 0.5), ("pitch", 0.1, 0.5), ("yaw", 0.021, 0.2496)):
        sources = [("cfd", lin, quad)] + ([("exp", lin * 1.2, quad * 0.9)] if second_source
                                          else [])
        for name, a, b in sources:
            spec = specs.put_damping_source(spec, dof, name, {
                "symmetric": {"linear": a, "quadratic": b, "half_difference": [0.0, 0.0],
                              "speed_range": [0.0, 1.0],
                              "ci95": {"linear": None, "quadratic": None}},
                "rho": None}, "fit-damping")
        damping_merge.remerge(spec, dof)
    spec = put_rigid_body(spec, "test", mass=15.5, r_g=(0, 0, 0), moments=(0.28, 0.34, 0.3578),
                   volume=15.5 / 1000.0, r_b=(0, 0, 0))
    spec["added_mass"] = {"matrix": np.diag([12.0, 20.3, 67.1, 0.385, 0.791, 0.138]).tolist()}
    return spec


_MANIFEST_PATHS = re.compile(r"\b(file|pool|thrust_table|mesh|primitives|layout|out): ([^,}\s]+)")


def ciscrea_manifest_text() -> str:
    """The CISCREA manifest with its paths made absolute, so a test can write a changed copy
    into its own tmp_path (never into fixtures/)."""
    text = (CISCREA / "manifest.yaml").read_text()
    return _MANIFEST_PATHS.sub(lambda m: f"{m.group(1)}: {(CISCREA / m.group(2)).resolve()}",
                               text)
