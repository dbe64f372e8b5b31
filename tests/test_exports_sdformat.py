"""The real SDF parser loads each gz-sim target's export: Debian's sdformat 12 (the library
Gazebo Fortress uses, package libsdformat-dev, installed by .ci/run) for the Fortress target,
through a small C++ checker (tests/data/sdformat_check.cc) compiled here with g++; it prints
what the library read, compared with the spec.  sdformat 13 (Garden) and 14 (Harmonic) have
no Debian package: those targets skip, saying so."""
from __future__ import annotations

import shutil
import subprocess
import warnings
from pathlib import Path

import numpy as np
import pytest

from auvmodel.parsers.errors import AuvModelWarning
from auvmodel.pipeline.exports.common import export

from test_exports_consumers import LIN, LIN_X, QUAD, QUAD_X, R_B, R_G, full_ma, vehicle_spec

CHECKER = Path(__file__).parent / "data" / "sdformat_check.cc"


def _flags(package: str) -> list[str] | None:
    if shutil.which("g++") is None or shutil.which("pkg-config") is None:
        return None
    res = subprocess.run(["pkg-config", "--cflags", "--libs", package], capture_output=True,
                         text=True)
    return res.stdout.split() if res.returncode == 0 else None


def _checker(tmp, package: str):
    flags = _flags(package)
    if flags is None:
        return None
    exe = tmp / f"check-{package}"
    res = subprocess.run(["g++", "-std=c++17", str(CHECKER), "-o", str(exe), *flags],
                         capture_output=True, text=True)
    assert res.returncode == 0, res.stderr
    return exe


@pytest.fixture(scope="module")
def sdformat12(tmp_path_factory):
    exe = _checker(tmp_path_factory.mktemp("sdformat"), "sdformat12")
    if exe is None:
        pytest.skip("sdformat 12 is not installed (Debian libsdformat-dev; .ci/run installs "
                    "it with apt) or g++/pkg-config is missing")
    return exe


def _read(exe, path) -> tuple[int, dict, list[str]]:
    res = subprocess.run([str(exe), str(path)], capture_output=True, text=True, timeout=60)
    values, errors = {}, []
    for line in res.stdout.splitlines():
        key, _, rest = line.partition(" ")
        if key == "error":
            errors.append(rest)
        elif key == "term":
            name, _, value = rest.partition(" ")
            values[name] = value
        else:
            values[key] = rest
    return res.returncode, values, errors


def test_fortress_target_loads_in_sdformat12_with_the_specs_values(tmp_path, sdformat12):
    spec = vehicle_spec(R_G, R_B, lin=LIN, quad=QUAD, ma=full_ma(), lin_x=LIN_X, quad_x=QUAD_X)
    p = tmp_path / "fortress.sdf"
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", AuvModelWarning)
        export(spec, "gz-sim", p, gz_version="fortress")
    rc, v, errors = _read(sdformat12, p)
    assert rc == 0 and errors == []
    assert v["plugin"] == ("ignition-gazebo-hydrodynamics-system "
                           "ignition::gazebo::systems::Hydrodynamics")
    assert float(v["mass"]) == pytest.approx(30.0)
    # the CG in FLU, the inertia about it, the buoyancy sphere on the CB (FLU), of volume ∇
    assert [float(x) for x in v["com"].split()] == pytest.approx(
        [R_G[0], -R_G[1], -R_G[2]], abs=1e-6)
    i_cg = np.array(spec["rigid_body"]["inertia_about_cg"])
    assert float(v["ixx"]) == pytest.approx(i_cg[0, 0], rel=1e-5)
    assert float(v["ixy"]) == pytest.approx(-i_cg[0, 1], rel=1e-5)       # FLU flips (x, y)
    assert float(v["collision_z"]) == pytest.approx(-R_B[2], abs=1e-6)
    assert 4 / 3 * np.pi * float(v["radius"]) ** 3 == pytest.approx(0.0302, rel=1e-5)
    # damping and legacy added mass as the plugin will read them (Fossen sign, FLU)
    assert float(v["xU"]) == pytest.approx(-LIN[0]) and float(v["nRabsR"]) == pytest.approx(-QUAD[5])
    assert float(v["yR"]) == pytest.approx(-LIN_X[1, 5])                 # both indices flip
    assert float(v["xW"]) == pytest.approx(+LIN_X[0, 2])                 # one index flips
    assert float(v["yRabsR"]) == pytest.approx(-QUAD_X[1, 5])
    assert float(v["xDotU"]) == pytest.approx(-full_ma()[0, 0], rel=1e-9)
    assert v["disable_added_mass"] == "false"


@pytest.mark.parametrize("target, package", [("garden", "sdformat13"),
                                             ("harmonic", "sdformat14")])
def test_newer_targets_load_in_their_sdformat(tmp_path, target, package):
    exe = _checker(tmp_path, package)
    if exe is None:
        pytest.skip(f"{package} (Gazebo {target.title()}'s SDF parser) is not installed: "
                    "Debian packages only sdformat 12")
    spec = vehicle_spec(R_G, R_B, lin=LIN, quad=QUAD, ma=full_ma())   # pragma: no cover
    p = tmp_path / f"{target}.sdf"
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", AuvModelWarning)
        export(spec, "gz-sim", p, gz_version=target)
    rc, v, errors = _read(exe, p)
    assert rc == 0 and errors == [] and float(v["xU"]) == pytest.approx(-LIN[0])
