"""Simulator model files in Fossen axes: an MSS-style ``vessel`` MAT file and auvmodel's own
JSON (the ``SimulatorModel`` record and the XML formats: ``simulator_models.py``)."""
from __future__ import annotations

import json
import os

import numpy as np

from .errors import ParseError
from .registry import register_format
from .simulator_models import SimulatorModel, _sniff_tag
from .textfile import read_bytes, read_text


# --- MSS MAT and auvmodel JSON ----------------------------------------------------------------

def _loadmat_isolated(path: str) -> dict:
    """``scipy.io.loadmat`` in a forked child: on a damaged file scipy's MAT reader can
    crash the interpreter (SIGSEGV), which no exception handler survives.  The child sends
    back the loaded variables, or the exception, pickled; a child that dies is a ParseError."""
    import pickle

    from scipy.io import loadmat
    if not hasattr(os, "fork"):
        return loadmat(path, squeeze_me=True, struct_as_record=False)
    r, w = os.pipe()
    pid = os.fork()
    if pid == 0:                                    # the child: load, send, leave at once
        try:
            os.close(r)
            null = os.open(os.devnull, os.O_WRONLY)
            os.dup2(null, 2)                        # a crash report is the parent's to give
            try:
                out = ("ok", loadmat(path, squeeze_me=True, struct_as_record=False))
            except BaseException as exc:            # noqa: BLE001  (sent to the parent)
                out = ("error", exc if isinstance(exc, (KeyError, MemoryError)) else
                       ValueError(f"{type(exc).__name__}: {str(exc)[:80]}"))
            data = pickle.dumps(out)
            with os.fdopen(w, "wb") as fh:
                fh.write(data)
        finally:
            os._exit(0)
    os.close(w)
    with os.fdopen(r, "rb") as fh:
        data = fh.read()
    os.waitpid(pid, 0)
    if not data:
        raise ParseError("not a readable MAT file (the MAT reader crashed on it)", path,
                         hint="the file is damaged: re-export it from MATLAB")
    kind, value = pickle.loads(data)
    if kind == "error":
        raise value
    return value


def read_mss_mat(path) -> SimulatorModel:
    """An MSS ``vessel`` struct (auvmodel's export, or wamit2vessel's: ``MA`` or the first
    frequency of ``A``, ω = 0), Fossen axes, positive matrices."""
    path = str(path)
    read_bytes(path)
    try:
        v = _loadmat_isolated(path)["vessel"]
    except ParseError:
        raise
    except KeyError:
        raise ParseError("no MSS vessel struct", path,
                         hint="the MAT file must hold a struct named 'vessel'") from None
    except MemoryError:
        raise ParseError("not a readable MAT file (it declares more data than fits in "
                         "memory)", path, hint="re-export it from MATLAB") from None
    except Exception as exc:    # scipy's MAT reader fails in many ways on a damaged file
        raise ParseError(f"not a readable MAT file ({type(exc).__name__}: "
                         f"{str(exc)[:80]})", path, hint="re-export it from MATLAB") from None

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
    except ValueError as exc:       # an integer of thousands of digits, among others
        raise ParseError(f"not JSON: {str(exc)[:80]}", path) from None
    except RecursionError:
        raise ParseError("not an auvmodel model: values nested too deeply", path,
                         hint="re-export the model with auvmodel export --kind json") from None
    if not isinstance(d, dict):
        raise ParseError("not an auvmodel model: the JSON is not an object", path, 1,
                         hint="re-export the model with auvmodel export --kind json")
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
