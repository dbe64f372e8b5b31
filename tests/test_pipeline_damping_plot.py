"""The damping plot: the band is the envelope of the source curves (not the box of the
coefficient intervals), one colour per source in every panel, six DOFs in a grid."""
from __future__ import annotations

import warnings

import numpy as np
import pytest

from auvmodel.parsers.records import DOFS
from auvmodel.pipeline.core import spec as specs
from auvmodel.pipeline.damping import plot
from auvmodel.pipeline.stages import damping_merge

# the smallest linear term comes with the largest quadratic one: the box's corners
# (min L, min Q) and (max L, max Q) are curves no source gives
CROSSED = {"cfd": (0.1, 30.0), "pool": (8.0, 18.0)}


def _spec(dofs=("surge",), sources=CROSSED):
    spec = specs.new_spec("t", rho=1000.0)
    for dof in dofs:
        for name, (lin, quad) in sources.items():
            spec = specs.put_damping_source(spec, dof, name, {
                "symmetric": {"linear": lin, "quadratic": quad, "half_difference": [0, 0],
                              "speed_range": [0.0, 1.0],
                              "ci95": {"linear": None, "quadratic": None}},
                "rho": None}, "fit-damping")
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            damping_merge.remerge(spec, dof)
    return spec


def test_the_band_is_the_envelope_of_the_source_curves_not_the_box():
    entry = _spec()["damping"]["surge"]
    v = np.linspace(0, 1, 101)
    lo, hi = plot.damping_band(entry, v)
    curves = np.array([l * v + q * v * v for l, q in CROSSED.values()])
    assert lo == pytest.approx(curves.min(axis=0)) and hi == pytest.approx(curves.max(axis=0))
    m = entry["margin"]
    box_hi = m["linear"]["interval"][1] * v + m["quadratic"]["interval"][1] * v * v
    box_lo = m["linear"]["interval"][0] * v + m["quadratic"]["interval"][0] * v * v
    # the box reaches beyond every source (38 N at 1 m/s where the highest source gives 30.1)
    assert box_hi[-1] == pytest.approx(38.0) and hi[-1] == pytest.approx(30.1)
    assert np.all(box_hi >= hi) and np.any(box_hi > hi + 1) and np.any(box_lo < lo - 1)


def test_a_source_is_drawn_only_over_its_speed_range():
    spec = _spec()
    spec["damping"]["surge"]["sources"]["pool"]["symmetric"]["speed_range"] = [0.0, 0.5]
    lo, hi = plot.damping_band(spec["damping"]["surge"], np.array([0.25, 0.75]))
    assert hi[1] == pytest.approx(0.1 * 0.75 + 30 * 0.75 ** 2)   # only cfd beyond 0.5
    assert hi[0] > lo[0]


def test_one_colour_per_source_across_panels():
    spec = _spec(("surge", "sway", "yaw"), {"cfd": (0.1, 30.0), "pool": (8.0, 18.0),
                                            "tank": (1.0, 25.0)})
    colours = plot.source_colours(spec)
    assert len(set(colours.values())) == 3 and list(colours) == ["cfd", "pool", "tank"]
    sub = _spec(("yaw",), {"tank": (1.0, 25.0)})
    sub["damping"]["surge"] = spec["damping"]["surge"]
    assert plot.source_colours(spec)["tank"] == colours["tank"]


@pytest.mark.parametrize("n, shape", [(1, (1, 1)), (3, (1, 3)), (4, (2, 2)), (6, (2, 3))])
def test_six_dofs_in_a_grid_not_one_row(n, shape):
    assert plot.grid_shape(n) == shape


def test_the_plot_of_six_dofs_is_written(tmp_path):
    pytest.importorskip("matplotlib")
    from matplotlib import image
    png = tmp_path / "d.png"
    plot.plot_damping(_spec(DOFS), png)
    h, w = image.imread(png).shape[:2]
    assert 0.5 < h / w < 1.0                     # two rows of three, not one long strip
