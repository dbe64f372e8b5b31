"""MSS-style MAT export (scipy.io.savemat): a ``vessel`` struct in Fossen axes at the link
origin, SI units, positive matrices (MSS convention τ = −D·ν):

``vessel.MRB``, ``vessel.MA`` (as in the spec; MSS's m2c symmetrises it), ``vessel.D``
(linear), ``vessel.Dq`` (quadratic, (i, j) multiplying |ν_j|ν_j), and
``vessel.main.{name, m, rho, g, nabla, CG, CB, W, B}`` (absent values as empty arrays).
"""
from __future__ import annotations

import io
from pathlib import Path

import numpy as np

from auvmodel.pipeline.core.atomic import write_atomic
from auvmodel.pipeline.exports.common import ExportError, ExportReport, model_of, volume_of


def _arr(x):
    return np.zeros((0, 0)) if x is None else np.asarray(x, float)


def export_mss(spec: dict, path, *, link_origin=None) -> ExportReport:
    try:
        from scipy.io import savemat
    except ImportError:                                    # pragma: no cover
        raise ExportError("the MSS export needs scipy", hint="pip install scipy") from None
    report = ExportReport("mss-mat")
    m = model_of(spec, report, link_origin)
    volume = volume_of(m, report)
    main = {"name": m.name, "m": _arr(m.mass), "rho": m.rho, "g": m.g, "nabla": _arr(volume),
            "CG": _arr(m.r_g), "CB": _arr(m.r_b), "W": _arr(m.weight), "B": _arr(m.buoyancy)}
    vessel = {"main": main, "MRB": _arr(m.m_rb), "MA": _arr(m.m_a), "D": m.d_lin,
              "Dq": m.d_quad,
              "conventions": "Fossen body axes (x forward, y starboard, z down) at the link "
                             "origin; positive MA, D, Dq; tau = -(D + Dq|nu|) nu; SI"}
    buf = io.BytesIO()
    savemat(buf, {"vessel": vessel}, oned_as="column")
    write_atomic(path, buf.getvalue())
    report.files.append(str(Path(path)))
    return report
