import math
import warnings
from pathlib import Path

import numpy as np
import pytest

from auvmodel.parsers.errors import AssumptionWarning, AuvModelError
from auvmodel.pipeline.added_mass import primitives as pr
from auvmodel.pipeline.added_mass.mesh_shapes import lamb_spheroid

FIX = Path(__file__).resolve().parent.parent / "fixtures" / "primitives"


def _run(body: str, rho=1.0):
    text = f"auvmodel_primitives: 1\nrho: {rho}\nparts:\n{body}"
    return pr.primitives_added_mass("SHAPES.yaml", text)


def test_sphere_is_two_thirds_pi_rho_r3():
    r = _run("  - {type: sphere, centre: [0, 0, 0], radius: 0.5}\n", rho=1025.0)
    m = 2 / 3 * math.pi * 1025 * 0.5 ** 3
    assert np.allclose(np.diag(r.matrix), [m, m, m, 0, 0, 0])
    assert np.count_nonzero(r.matrix - np.diag(np.diag(r.matrix))) == 0


def test_spheroid_gives_lamb_values_along_each_axis():
    lamb = lamb_spheroid(1.0, 0.2, 1000.0)
    for axis, order in (("x", (0, 1, 2, 4, 5, 3)), ("y", (1, 0, 2, 3, 5, 4)),
                        ("z", (2, 0, 1, 3, 4, 5))):
        r = _run(f"  - {{type: spheroid, centre: [0, 0, 0], axis: {axis}, half_length: 1.0, "
                 f"radius: 0.2}}\n", rho=1000.0)
        d = np.diag(r.matrix)
        along, t1, t2, r1, r2, roll = order
        assert d[along] == pytest.approx(lamb["A11"])
        assert d[t1] == pytest.approx(lamb["A22"]) and d[t2] == pytest.approx(lamb["A22"])
        assert d[r1] == pytest.approx(lamb["A55"]) and d[r2] == pytest.approx(lamb["A55"])
        assert d[roll] == 0.0


def test_seed002_table3_cylinder_across_axis():
    # seed 002 Fig. 10 / Table 3: radius 1 m, length 80 m, theoretical 251.3274 per unit rho
    r = _run("  - {type: cylinder, centre: [0, 0, 0], axis: y, radius: 1, length: 80}\n")
    d = np.diag(r.matrix)
    assert d[0] == pytest.approx(251.3274, abs=1e-4) and d[2] == pytest.approx(251.3274, abs=1e-4)
    assert d[1] == 0.0                                           # axial: neglected
    assert d[3] == pytest.approx(math.pi * 80 ** 3 / 12)       # strip integral about the centre
    assert any("end effects neglected" in s for s in r.statements)


def test_two_spheres_off_reference_give_parallel_axis_terms():
    r = _run("  - {type: sphere, centre: [0, 1.0, 0], radius: 0.2}\n"
             "  - {type: sphere, centre: [0, -1.0, 0], radius: 0.2}\n", rho=1025.0)
    m = 2 / 3 * math.pi * 1025 * 0.2 ** 3
    a = r.matrix
    assert np.allclose(np.diag(a), [2 * m, 2 * m, 2 * m, 2 * m, 0, 2 * m])
    assert np.allclose(a[:3, 3:], 0.0)                          # couplings cancel by symmetry
    single = r.parts[0].at_reference
    assert single[0, 5] == pytest.approx(-m * 1.0)              # Fossen: surge–yaw term −m·y
    assert single[2, 3] == pytest.approx(m * 1.0)
    assert np.allclose(a, a.T)


def test_offset_spheroid_creates_coupling():
    r = _run("  - {type: spheroid, centre: [0, 0, 0.5], axis: x, half_length: 1, radius: 0.2}\n")
    a, lamb = r.matrix, lamb_spheroid(1, 0.2, 1.0)
    assert a[0, 4] == pytest.approx(lamb["A11"] * 0.5)
    assert a[4, 4] == pytest.approx(lamb["A55"] + lamb["A11"] * 0.25)
    assert a[3, 3] == pytest.approx(lamb["A22"] * 0.25)


def test_fixture_file_matches_readme_numbers():
    with warnings.catch_warnings():
        warnings.simplefilter("error", AssumptionWarning)
        r = pr.primitives_added_mass(FIX / "SHAPES.yaml")
    float_part = r.parts[1].at_reference
    m = 2 / 3 * math.pi * 1025 * 0.1 ** 3
    assert m == pytest.approx(2.1468, rel=1e-4)
    assert np.diag(float_part)[3:] == pytest.approx([0.09 * m, 0.13 * m, 0.04 * m])
    assert r.parts[2].local[0, 0] == pytest.approx(0.64403, rel=1e-4)
    block = r.as_block()
    assert block["checks"]["positive_definite"] is True         # the offset parts give roll
    assert len(block["parts"]) == 3 and len(block["matrix"]) == 6
    assert any("interaction between parts neglected" in s for s in block["statements"])
    src = r.as_source()
    assert src.name == "primitives" and np.array_equal(src.matrix, r.matrix)


def test_overlap_warns():
    with pytest.warns(AssumptionWarning, match="overlap"):
        r = _run("  - {name: a, type: sphere, centre: [0, 0, 0], radius: 0.5}\n"
                 "  - {name: b, type: cylinder, centre: [0.6, 0, 0], axis: x, radius: 0.1, "
                 "length: 0.6}\n")
    assert r.warnings and "'a' and 'b'" in r.warnings[0]


@pytest.mark.parametrize("body,line,match", [
    ("  - {type: sphere, centre: [0, 0, 0], radius: 0}\n", 4, "positive"),
    ("  - {type: sphere, centre: [0, 0, 0], radius: 1}\n"
     "  - type: cylinder\n    axis: y\n    radius: 1\n    length: -2\n", 8, "positive"),
    ("  - {type: box, centre: [0, 0, 0]}\n", 4, "boxes are not supported"),
    ("  - {type: cone, centre: [0, 0, 0]}\n", 4, "unknown primitive"),
    ("  - {type: cylinder, centre: [0, 0, 0], radius: 1, length: 2}\n", 4, "needs 'axis'"),
    ("  - {type: spheroid, axis: q, half_length: 2, radius: 1}\n", 4, "not x, y or z"),
    ("  - {type: spheroid, axis: x, half_length: 1, radius: 2}\n", 4, "prolate"),
    ("  - {type: sphere, centre: [0, 0], radius: 1}\n", 4, "three numbers"),
    ("  - {type: sphere, radius: 1, colour: red}\n", 4, "unknown key"),
])
def test_bad_inputs_name_path_and_line(body, line, match):
    with pytest.raises(AuvModelError, match=match) as e:
        _run(body)
    assert e.value.path == "SHAPES.yaml" and e.value.line == line
    assert str(e.value).startswith(f"SHAPES.yaml:{line}:")


def test_bad_rho_and_version():
    with pytest.raises(AuvModelError) as e:
        pr.primitives_added_mass("s.yaml", "auvmodel_primitives: 1\nrho: -1\nparts: []\n")
    assert e.value.line == 2
    with pytest.raises(AuvModelError, match="version"):
        pr.primitives_added_mass("s.yaml", "auvmodel_primitives: 2\nrho: 1\n")


def test_result_is_read_only_and_block_is_yaml():
    import yaml
    r = _run("  - {type: sphere, radius: 1}\n")
    with pytest.raises(ValueError):
        r.matrix[0, 0] = 1.0
    assert r.isclose(_run("  - {type: sphere, radius: 1}\n"))
    assert yaml.safe_load(yaml.safe_dump(r.as_block()))["rho"] == 1.0
