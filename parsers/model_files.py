"""Simulator model files in Fossen axes: an MSS-style ``vessel`` MAT file and auvmodel's own
JSON (the ``SimulatorModel`` record and the XML formats: ``simulator_models.py``)."""
from __future__ import annotations

import json

import numpy as np

from .errors import ParseError
from .registry import register_format
from .simulator_models import SimulatorModel, _sniff_tag
from .textfile import read_bytes, read_text


# --- MSS MAT and auvmodel JSON ----------------------------------------------------------------

def read_mss_mat(path) -> SimulatorModel:
    """An MSS ``vessel`` struct (auvmodel's export, or wamit2vessel's: ``MA`` or the first
    frequency of ``A``, ω = 0), Fossen axes, positive matrices."""
    from scipy.io import loadmat
    path = str(path)
    read_bytes(path)
    try:
        v = loadmat(path, squeeze_me=True, struct_as_record=False)["vessel"]
    except (KeyError, ValueError) as exc:
        raise ParseError(f"no MSS vessel struct: {exc}", path) from None

    def get(obj, name):
        x = getattr(obj, name, None)
        return None if x is None or (hasattr(x, "size") and x.size == 0) else x
    ma = get(v, "MA")
    if ma is None and get(v, "A") is not None:
        a = np.asarray(v.A, float)
        ma = a[:, :, 0] if a.ndim >= 3 else a
    main = get(v, "main")
    g = (lambda k: None if main is None or get(main, k) is None else get(main, k))
    mrb = get(v, "MRB")
    mass = None if g("m") is None else float(g("m"))
    r_g = None if g("CG") is None else np.asarray(g("CG"), float).ravel()[:3]
    inertia = None
    if mrb is not None and mass is not None and r_g is not None:
        # the inertia about the CG from the one about the origin: I_g = I_o + m S(r_g)^2
        s = np.array([[0, -r_g[2], r_g[1]], [r_g[2], 0, -r_g[0]], [-r_g[1], r_g[0], 0]])
        inertia = np.asarray(mrb, float)[3:, 3:] + mass * s @ s
    not_found = [n for n, x in (("mass", mass), ("CG", r_g), ("MRB", mrb), ("MA", ma),
                                ("nabla", g("nabla")), ("CB", g("CB")), ("rho", g("rho")))
                 if x is None]
    return SimulatorModel("mss-mat", path, "FRD", "positive",
                          None if get(v, "D") is None else np.asarray(v.D, float),
                          None if get(v, "Dq") is None else np.asarray(v.Dq, float),
                          None if ma is None else np.asarray(ma, float), "positive", mass, r_g,
                          inertia, None if g("nabla") is None else float(g("nabla")),
                          None if g("CB") is None else np.asarray(g("CB"), float).ravel()[:3],
                          "link origin", None if g("rho") is None else float(g("rho")),
                          None, None if g("name") is None else str(g("name")),
                          not_found=tuple(not_found))


def read_auvmodel_json(path) -> SimulatorModel:
    """auvmodel's JSON export (``format: auvmodel-fossen-model``), Fossen axes, positive."""
    path = str(path)
    try:
        d = json.loads(read_text(path))
    except json.JSONDecodeError as exc:
        raise ParseError(f"not JSON: {exc.msg}", path, exc.lineno) from None
    if d.get("format") != "auvmodel-fossen-model":
        raise ParseError("not an auvmodel model file (format: auvmodel-fossen-model)", path)
    arr = (lambda k: None if d.get(k) is None else np.asarray(d[k], float))
    not_found = [k for k in ("mass", "r_g", "inertia_about_cg", "M_A", "volume", "r_b")
                 if d.get(k) is None]
    return SimulatorModel("model-json", path, "FRD", "positive", arr("D_L"), arr("D_Q"),
                          arr("M_A"), "positive", d.get("mass"), arr("r_g"),
                          arr("inertia_about_cg"), d.get("volume"), arr("r_b"),
                          "link origin", d.get("rho"), None, d.get("vehicle"),
                          not_found=tuple(not_found))


# binary: decided by its suffix alone (a sniffer would decode binary as text)
register_format("mss-mat", (".mat",), read_mss_mat, None,
                description="MSS vessel struct in a MAT file (import)",
                family="simulator-model")
register_format("model-json", (".json",), read_auvmodel_json,
                _sniff_tag('"auvmodel-fossen-model"'),
                description="auvmodel's JSON Fossen model (import)",
                family="simulator-model")
