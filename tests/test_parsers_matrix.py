"""The added-mass records (parsers/matrix.py): the one scaling table, the named frame and
PER constants, frozen records with read-only copies, dimensional round trips, and the
panel-mesh integrals on shapes whose answer is known by hand."""
from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from numpy.testing import assert_allclose, assert_array_equal

from auvmodel.parsers import mcc, registry, wamit
from auvmodel.parsers.errors import ConventionError, ParseError
from auvmodel.parsers.matrix import (
    ADDED_MASS, FOSSEN_BODY, HYDROSTATIC_RESTORING, NONDIMENSIONAL, PER_INFINITE_FREQUENCY,
    PER_ZERO_FREQUENCY, RADIATION_DAMPING, SCALING, SI, SIGN_POSITIVE, WAMIT_ORIGIN,
    WAMIT_TO_FOSSEN, WAMIT_ZUP, Matrix6, dof_labels, exponents, scale, si_units)
from auvmodel.parsers.wamit_records import Block, HydroCoefficients, PanelMesh, WamitRun

ADDED_MASS_FORMATS = {n: f for n, f in registry.formats().items()
                      if f.reader.__module__ in (mcc.__name__, wamit.__name__,
                                                "auvmodel.parsers.wamit_files")}


def test_added_mass_formats_and_families():
    assert {n: f.family for n, f in ADDED_MASS_FORMATS.items()} == {
        "wamit-1": "added-mass", "wamit-out": "wamit-out", "wamit-hst": "hydrostatics",
        "wamit-gdf": "mesh", "mcc": "added-mass"}
    assert all(f.description and f.sniffer for f in ADDED_MASS_FORMATS.values())


# --- the scaling table ---------------------------------------------------------------------

def test_wamit_exponents_and_units_are_one_table():
    # WAMIT manual Ch. 3: k = 3 / 4 / 5 for A and B, 2 / 3 / 4 for C (HydroDyn, MSS)
    expected = {ADDED_MASS: (3, 4, 5, "kg", "kg.m", "kg.m^2"),
                RADIATION_DAMPING: (3, 4, 5, "kg/s", "kg.m/s", "kg.m^2/s"),
                HYDROSTATIC_RESTORING: (2, 3, 4, "N/m", "N", "N.m")}
    for q, (ktt, kmix, krr, utt, umix, urr) in expected.items():
        assert SCALING[(q, True, True)] == (ktt, utt)
        assert SCALING[(q, True, False)] == SCALING[(q, False, True)] == (kmix, umix)
        assert SCALING[(q, False, False)] == (krr, urr)
    assert len(SCALING) == 12


def test_exponents_follow_the_mode_of_each_body():
    k = exponents(ADDED_MASS, 12)            # HydroDyn: mode mod 6 for N bodies
    assert k[0, 0] == k[6, 7] == k[2, 8] == 3
    assert k[0, 4] == k[10, 1] == k[3, 8] == 4
    assert k[3, 5] == k[9, 11] == k[4, 10] == 5
    assert_array_equal(k[:6, :6], k[6:, 6:])
    assert si_units(ADDED_MASS, 6)[1][4] == "kg.m" and si_units(ADDED_MASS, 6)[5][5] == "kg.m^2"


def test_scale_factors_by_hand():
    rho, L, w, g = 1025.0, 0.5, 2.0, 9.81
    fa = scale(ADDED_MASS, 6, rho, L)
    assert (fa[0, 0], fa[0, 4], fa[4, 0], fa[5, 5]) == (128.125, 64.0625, 64.0625, 32.03125)
    assert_allclose(scale(RADIATION_DAMPING, 6, rho, L, omega=w), w * fa, rtol=0)
    fc = scale(HYDROSTATIC_RESTORING, 6, rho, L, gravity=g)
    assert_allclose((fc[2, 2], fc[2, 4], fc[3, 3]), (rho * g * 0.25, rho * g * 0.125,
                                                      rho * g * 0.0625), rtol=1e-15)


def test_named_conventions():
    assert (PER_ZERO_FREQUENCY, PER_INFINITE_FREQUENCY) == (-1.0, 0.0)
    t = np.diag(WAMIT_TO_FOSSEN)
    assert WAMIT_TO_FOSSEN == (1, -1, -1, 1, -1, -1)       # MSS wamit2vessel.m Tscale
    assert_array_equal(t @ t, np.eye(6))                    # T = T^-1
    assert len({WAMIT_ZUP, FOSSEN_BODY}) == 2 and "XBODY" in WAMIT_ORIGIN
    assert dof_labels(6) == ("surge", "sway", "heave", "roll", "pitch", "yaw")
    assert dof_labels(12)[6:8] == ("surge2", "sway2") and dof_labels(12)[5] == "yaw1"


# --- Matrix6 -------------------------------------------------------------------------------

def matrix6(values, **kw) -> Matrix6:
    n = np.asarray(values).shape[0]
    args = dict(quantity=ADDED_MASS, frame=WAMIT_ZUP, reference_point=WAMIT_ORIGIN, units=SI,
                source="m.txt", format="test", lines=np.arange(n * n).reshape(n, n),
                present=np.ones((n, n), bool))
    return Matrix6(values, **(args | kw))


def test_matrix6_is_frozen_with_read_only_copies():
    raw = np.diag([1.0, 2, 3, 4, 5, 6])
    m = matrix6(raw)
    raw[0, 0] = 99.0
    assert m.values[0, 0] == 1.0                             # copied
    for arr in (m.values, m.lines, m.present):
        assert not arr.flags.writeable
    with pytest.raises(ValueError):
        m.values[1, 1] = 0.0
    with pytest.raises(dataclasses.FrozenInstanceError):
        m.units = NONDIMENSIONAL                             # type: ignore[misc]
    assert m != matrix6(np.diag([1.0, 2, 3, 4, 5, 6]))       # eq=False: identity
    assert m.sign == SIGN_POSITIVE and (m.n, m.n_bodies) == (6, 1)


def test_matrix6_isclose_units_and_lines():
    m = matrix6(np.diag([1.0, 2, 3, 4, 5, 6]))
    assert m.isclose(matrix6(np.diag([1.0, 2, 3, 4, 5, 6 + 1e-12])))
    assert not m.isclose(matrix6(np.diag([1.0, 2, 3, 4, 5, 6.1])))
    assert not m.isclose(matrix6(np.diag([1.0, 2, 3, 4, 5, 6]), frame=FOSSEN_BODY))
    assert (m.unit(0, 0), m.unit(1, 3), m.unit(4, 5)) == ("kg", "kg.m", "kg.m^2")
    assert matrix6(np.eye(6), units=NONDIMENSIONAL).unit(0, 0) == "-"
    assert m.line(0, 0) is None and m.line(0, 1) == 1        # 0 means "not in the file"


def test_matrix6_refuses_a_shape_that_is_not_6n():
    with pytest.raises(ValueError, match="6N x 6N"):
        matrix6(np.eye(5))
    with pytest.raises(ValueError, match="6N x 6N"):
        matrix6(np.ones((6, 12)), lines=np.zeros((6, 12)), present=np.ones((6, 12), bool))


# --- HydroCoefficients ---------------------------------------------------------------------

def coefficients() -> HydroCoefficients:
    a0 = np.diag([1.0, 2.0, 3.0, 0.1, 0.2, 0.3]) + 0.01
    return HydroCoefficients.from_arrays(
        zero=a0, infinite=0.9 * a0, omegas=[2.0, 0.5], a=[0.95 * a0, 0.99 * a0],
        b=[0.1 * a0, 0.05 * a0], units=NONDIMENSIONAL)


def test_blocks_are_sorted_by_frequency_and_know_their_limits():
    c = coefficients()
    assert_array_equal(c.omegas, [0.5, 2.0])
    assert_allclose(c.periods, [4 * math.pi, math.pi], rtol=1e-15)
    assert (c.zero.kind, c.infinite.kind, c.blocks[0].kind) == ("zero", "infinite", "wave")
    assert (c.zero.period, c.infinite.period) == (math.inf, 0.0)
    assert c.zero.b is None and c.block(2.0).b is not None
    assert (c.n_dof, c.n_bodies, c.frame, c.reference_point) == (6, 1, WAMIT_ZUP, WAMIT_ORIGIN)


def test_dimensional_applies_rho_l_k_and_omega():
    c = coefficients()
    rho, L = 1025.0, 0.5
    d = c.dimensional(rho, L, {"rho": "user"})
    assert (d.units, d.rho, d.length, d.provenance) == (SI, rho, L, {"rho": "user"})
    a = d.added_mass("infinite").values
    abar = c.infinite.a
    assert a[0, 0] == pytest.approx(rho * L ** 3 * abar[0, 0], rel=1e-15)
    assert a[0, 4] == pytest.approx(rho * L ** 4 * abar[0, 4], rel=1e-15)
    assert a[5, 5] == pytest.approx(rho * L ** 5 * abar[5, 5], rel=1e-15)
    b = d.damping(2.0)
    assert b.quantity == RADIATION_DAMPING and b.unit(3, 3) == "kg.m^2/s"
    assert b.values[3, 3] == pytest.approx(rho * 2.0 * L ** 5 * c.block(2.0).b[3, 3],
                                           rel=1e-15)
    assert d.nondimensional().isclose(c, rtol=1e-14)


def test_dimensional_never_defaults_rho_or_length():
    c = coefficients()
    with pytest.raises(ConventionError, match="water density rho is unknown") as err:
        c.dimensional(None, 1.0)
    assert "--rho" in err.value.hint and "out=RUN.out" in err.value.hint
    with pytest.raises(ConventionError, match="length scale ULEN is unknown") as err:
        c.dimensional(1025.0, None)
    assert "gdf=BODY.gdf" in err.value.hint
    for bad in (0.0, -1.0, math.nan, "x"):
        with pytest.raises(ConventionError):
            c.dimensional(bad, 1.0)
    with pytest.raises(ConventionError, match="already dimensional"):
        c.dimensional(1025.0, 1.0).dimensional(1025.0, 1.0)


def test_missing_blocks_and_limit_damping_are_errors():
    c = coefficients()
    with pytest.raises(ParseError, match="no block at 3.0") as err:
        c.block(3.0)
    assert "PER = -1" in err.value.hint
    with pytest.raises(ParseError, match="has no damping"):
        c.damping("zero")
    only = HydroCoefficients.from_arrays(infinite=np.eye(6), units=SI, rho=1.0, length=1.0)
    with pytest.raises(ParseError, match="no block at 'zero'"):
        only.added_mass("zero")


def test_records_are_frozen_and_isclose_compares_everything():
    c = coefficients()
    with pytest.raises(dataclasses.FrozenInstanceError):
        c.rho = 1.0                                          # type: ignore[misc]
    assert not c.zero.a.flags.writeable and not c.blocks[0].b.flags.writeable
    assert c.isclose(coefficients())
    other = HydroCoefficients.from_arrays(zero=c.zero.a, infinite=c.infinite.a,
                                          units=NONDIMENSIONAL)
    assert not c.isclose(other)                              # fewer blocks
    assert not c.isclose(c.dimensional(1.0, 2.0).nondimensional().dimensional(1.0, 1.0))


def test_block_isclose_and_label():
    blk = Block(math.inf, np.eye(6), None, np.ones((6, 6), bool), np.zeros((6, 6)))
    assert blk.label() == "PER = 0 (infinite-frequency limit)" and blk.first_line == 0
    assert Block(0.0, np.eye(6), None, np.ones((6, 6), bool), np.zeros((6, 6))).label() == \
        "PER = -1 (zero-frequency limit)"
    assert not blk.isclose(Block(math.inf, np.eye(6), np.eye(6), np.ones((6, 6), bool),
                                 np.zeros((6, 6))))


# --- PanelMesh -----------------------------------------------------------------------------

# a unit cube [0,1]^3, vertices counter-clockwise seen from outside (the fluid)
CUBE = [[(0, 0, 0), (0, 1, 0), (1, 1, 0), (1, 0, 0)], [(0, 0, 1), (1, 0, 1), (1, 1, 1), (0, 1, 1)],
        [(0, 0, 0), (1, 0, 0), (1, 0, 1), (0, 0, 1)], [(0, 1, 0), (0, 1, 1), (1, 1, 1), (1, 1, 0)],
        [(0, 0, 0), (0, 0, 1), (0, 1, 1), (0, 1, 0)], [(1, 0, 0), (1, 1, 0), (1, 1, 1), (1, 0, 1)]]


def mesh(panels, isx=0, isy=0) -> PanelMesh:
    v = np.array(panels, dtype=float)
    return PanelMesh("m.gdf", "h", 1.0, 9.80665, "m", isx, isy, v, 5 + 4 * np.arange(len(v)))


def test_closed_cube_volume_and_normals_point_into_the_fluid():
    m = mesh(CUBE)
    assert_allclose(m.volumes(), (1.0, 1.0, 1.0), rtol=1e-15)
    assert m.waterplane_area() == pytest.approx(0.0, abs=1e-15)      # closed: no waterplane
    assert not m.triangles.any() and m.n_panels == 6


def test_open_box_below_the_waterline_and_mirroring():
    # the box [-1,1] x [-1,1] x [-1,0] without its lid, described as the y >= 0 half
    half = [[(-1, 0, -1), (-1, 1, -1), (1, 1, -1), (1, 0, -1)],     # bottom (normal -z)
            [(-1, 1, -1), (-1, 1, 0), (1, 1, 0), (1, 1, -1)],       # side y = 1
            [(-1, 0, -1), (-1, 0, 0), (-1, 1, 0), (-1, 1, -1)],     # side x = -1
            [(1, 0, -1), (1, 1, -1), (1, 1, 0), (1, 0, 0)]]         # side x = 1
    m = mesh(half, isy=1)
    full = m.full()
    assert (full.n_panels, full.isy) == (8, 0)
    assert_array_equal(full.lines[:4], full.lines[4:])
    assert_allclose(full.volumes(0.0), (4.0, 4.0, 4.0), rtol=1e-15)
    assert full.waterplane_area() == pytest.approx(4.0, rel=1e-15)
    quarter = mesh([[(0, 0, -1), (0, 1, -1), (1, 1, -1), (1, 0, -1)],
                    [(0, 1, -1), (0, 1, 0), (1, 1, 0), (1, 1, -1)],
                    [(1, 0, -1), (1, 1, -1), (1, 1, 0), (1, 0, 0)]], isx=1, isy=1)
    assert quarter.full().n_panels == 12
    assert_allclose(quarter.volumes(), (4.0, 4.0, 4.0), rtol=1e-15)


def test_triangles_lids_and_removal():
    tri = [(0, 0, 0), (1, 0, 0), (1, 1, 0), (1, 1, 0)]
    lid = [(0, 0, 2), (1, 0, 2), (1, 1, 2), (0, 1, 2)]
    m = mesh([tri, lid, CUBE[2]])
    assert m.triangles.tolist() == [True, False, False]
    assert m.in_plane(2.0).tolist() == [False, True, False]
    rest = m.without(m.in_plane(2.0))
    assert rest.n_panels == 2 and rest.lines.tolist() == [5, 13]
    assert not rest.vertices.flags.writeable


def test_wamit_run_counts_bodies():
    run = WamitRun("r.out", "7.2", "low-order", ("a.gdf", "b.gdf"), 9.81, 1.0, "m", math.inf,
                   None, ("none",), (), (), (), (), (), None)
    assert run.n_bodies == 2 and run.lines == {}


def test_panel_mesh_isclose():
    m = mesh(CUBE)
    assert m.isclose(mesh(CUBE)) and not m.isclose(mesh(CUBE, isy=1))
    assert not m.isclose(mesh(CUBE[:5])) and m != mesh(CUBE)


def test_records_pickle_for_process_pools():
    import pickle
    c = coefficients()
    assert pickle.loads(pickle.dumps(c)).isclose(c, rtol=0.0)
    m = matrix6(np.diag([1.0, 2, 3, 4, 5, 6]))
    assert pickle.loads(pickle.dumps(m)).isclose(m, rtol=0.0)
    assert pickle.loads(pickle.dumps(mesh(CUBE))).isclose(mesh(CUBE), rtol=0.0)
