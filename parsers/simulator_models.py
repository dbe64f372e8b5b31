"""Simulator model files read back: a gz-sim SDF with the Hydrodynamics plugin, a UUV
Simulator ``<hydrodynamic_model type="fossen">`` xacro or its controller ``params.yaml``, an
MSS-style MAT file and auvmodel's own JSON.

Each reader returns a :class:`SimulatorModel` *as the file states it*: its frame (gz-sim's
FLU link frame, or FRD), its sign (Fossen derivatives, negative, or positive D/M_A), and
positions relative to the point the file names.  Converting to the spec's convention is the
import stage's job (``pipeline/stages/import_model.py``).  What a file does not carry is
listed in ``not_found``.

Reading rules from the consumers' code (shared reference simulators.md §3.1, §3.2):

* gz-sim: ``<{a}{V}>`` linear, ``<{a}{V}abs{V}>`` quadratic |v|·v, ``<{a}Dot{V}>`` legacy
  added mass, all Fossen-signed; ``<fluid_added_mass>`` (21 upper-triangular entries,
  positive); the Buoyancy system's volume from the link's collisions.  The legacy names
  ``<xUU>`` mean u|u| in the plugin before gz-sim PR #1784 and u·u from gz-sim 7 on (with a
  warning); ``legacy_quadratic`` says which reading to take (default ``"abs"``, the
  examples' intent; ``"product"`` is refused: u·u is not a damping the spec can hold).
* MSS MAT and auvmodel JSON: ``model_files.py``.
* UUV: ``added_mass`` 36 values row-major, positive; damping 6 or 36 values, negative; only
  the diagonal of ``quadratic_damping`` is used by the plugin; ``center_of_buoyancy`` FLU
  relative to the CG; ``${...}`` resolved from the file's own ``xacro:property`` elements.
"""
from __future__ import annotations

import ast
import math
import operator
import re
import xml.etree.ElementTree as ET
from dataclasses import dataclass, field

import numpy as np

from .errors import ParseError
from .plausibility import LARGEST
from .registry import register_format
from .textfile import read_text

AXES, VELS = "xyzkmn", "UVWPQR"
FLUID_KEYS = ("xx", "xy", "xz", "xp", "xq", "xr", "yy", "yz", "yp", "yq", "yr", "zz", "zp",
              "zq", "zr", "pp", "pq", "pr", "qq", "qr", "rr")
TERM = re.compile(r"^([xyzkmn])(Dot)?([UVWPQR])(?:(abs)?([UVWPQR]))?$")


@dataclass(frozen=True, eq=False)
class SimulatorModel:
    """A simulator's Fossen model as its file states it (see the module docstring)."""
    format: str
    path: str
    frame: str                       # "FLU" (gz-sim link frame) | "FRD"
    sign: str                        # "derivative" (negative damping, legacy M_A) | "positive"
    d_lin: np.ndarray | None
    d_quad: np.ndarray | None        # (i, j) multiplies |v_j| v_j
    m_a: np.ndarray | None
    m_a_sign: str                    # "derivative" | "positive"
    mass: float | None = None
    r_g: np.ndarray | None = None    # from the link origin, file frame
    inertia_cg: np.ndarray | None = None   # tensor about the CG, file frame
    volume: float | None = None
    cob: np.ndarray | None = None    # file frame
    cob_from: str = "link origin"    # "link origin" | "cg"
    rho: float | None = None
    link_name: str | None = None
    model_name: str | None = None
    neutrally_buoyant: bool = False
    dimensions: tuple[float, float, float] | None = None
    not_found: tuple[str, ...] = ()
    notes: tuple[str, ...] = field(default_factory=tuple)


def _num(text: str | None, path: str, what: str, raw: str | None = None) -> float:
    """``text`` as a number; ``what`` names it ("<mass>"); with the file's ``raw`` text the
    error names the line of the element's first occurrence."""
    def where() -> int | None:
        tag = what if what.startswith("<") else f"<{what}>"
        return None if raw is None else _line_of(raw, tag)
    try:
        v = float(str(text).strip())
    except (TypeError, ValueError):
        raise ParseError(f"{what} is not a number: {str(text)[:40]!r}", path, where(),
                         hint="write a number") from None
    if not abs(v) <= LARGEST:            # non-finite, or a damaged value that overflows
        raise ParseError(f"{what} is not a finite number of a plausible size: "
                         f"{str(text).strip()[:40]!r}", path, where(), hint="repair the value")
    return v


def _nums(text: str | None, path: str, what: str, raw: str | None = None) -> list[float]:
    return [_num(x, path, what, raw) for x in (text or "").split()]


def _line_of(raw: str, needle: str) -> int | None:
    k = raw.find(needle)
    return None if k < 0 else raw.count("\n", 0, k) + 1


def _xml(path: str) -> tuple[ET.Element, str]:
    raw = read_text(path)
    try:
        return ET.fromstring(raw.encode("utf-8")), raw
    except ET.ParseError as exc:
        raise ParseError(f"not well-formed XML: {exc}", path, exc.position[0]) from None


# --- gz-sim SDF -----------------------------------------------------------------------------

def _shape_volume(geom: ET.Element, path: str) -> float | None:
    if geom.find("sphere/radius") is not None:
        return 4.0 / 3.0 * math.pi * _num(geom.findtext("sphere/radius"), path, "radius") ** 3
    if geom.find("box/size") is not None:
        return float(np.prod(_nums(geom.findtext("box/size"), path, "box size")))
    if geom.find("cylinder/radius") is not None:
        r = _num(geom.findtext("cylinder/radius"), path, "radius")
        return math.pi * r * r * _num(geom.findtext("cylinder/length"), path, "length")
    return None


def read_gz_sdf(path, legacy_quadratic: str = "abs", link_name: str | None = None
                ) -> SimulatorModel:
    """A gz-sim SDF (model or world) with a Hydrodynamics plugin → its model, FLU, signed
    as written."""
    path = str(path)
    root, raw = _xml(path)
    plugins = [p for p in root.iter("plugin")
               if (p.get("name") or "").endswith("Hydrodynamics")]
    if not plugins:
        raise ParseError("no Hydrodynamics plugin in the file", path,
                         hint="an SDF with <plugin name=\"gz::sim::systems::Hydrodynamics\">")
    plugin = plugins[0] if link_name is None else next(
        (p for p in plugins if p.findtext("link_name") == link_name), None)
    if plugin is None:
        raise ParseError(f"no Hydrodynamics plugin acts on link '{link_name}'", path)
    link = plugin.findtext("link_name") or "base_link"
    lin, quad, ma = np.zeros((6, 6)), np.zeros((6, 6)), np.zeros((6, 6))
    notes, seen_ma, legacy = [], False, []
    for e in plugin:
        m = TERM.match(e.tag)
        if not m:
            continue
        i, j = AXES.index(m.group(1)), VELS.index(m.group(3))
        value = _num(e.text, path, f"<{e.tag}>", raw)
        if m.group(2):                               # xDotU: legacy added mass
            if m.group(5):
                continue
            ma[i, j], seen_ma = value, True
        elif m.group(5) is None:                     # xU: linear
            lin[i, j] = value
        else:
            k = VELS.index(m.group(5))
            if m.group(4) is None:                   # xUU: legacy name
                legacy.append(e.tag)
                if legacy_quadratic != "abs":
                    raise ParseError(f"<{e.tag}> read as a product u*u is not a damping term "
                                     "the spec can hold", path, _line_of(raw, f"<{e.tag}>"),
                                     hint="read it as u|u| (legacy_quadratic abs), the "
                                          "plugin's meaning before gz-sim PR #1784")
            if k != j:
                notes.append(f"<{e.tag}> ({e.text}) multiplies |{VELS[k]}|*{VELS[j]}: not a "
                             "term of the spec's law (D_Q(i, j) multiplies |v_j| v_j); "
                             "not imported")
                continue
            quad[i, j] = value
    if legacy:
        notes.append(f"legacy quadratic names {', '.join(legacy)} read as u|u| (the file's "
                     "intent; gz-sim >= 7 reads them as u*u and warns; write <xUabsU>)")
    model_el = next((mo for mo in root.iter("model") if mo.find(f"link[@name='{link}']")
                     is not None), None)
    link_el = None if model_el is None else model_el.find(f"link[@name='{link}']")
    not_found, mass, r_g, inertia, fam = [], None, None, None, None
    volume, cob = None, None
    if link_el is None:
        not_found.append(f"link '{link}' (mass, CG, inertia, collisions: the file only "
                         "refers to it)")
    else:
        inertial = link_el.find("inertial")
        if inertial is not None and inertial.find("mass") is not None:
            mass = _num(inertial.findtext("mass"), path, "<mass>", raw)
            pose = _nums(inertial.findtext("pose") or "0 0 0 0 0 0", path, "<pose>", raw)
            r_g = np.array(pose[:3], float)
            it = inertial.find("inertia")
            if it is not None:
                g = {k: _num(it.findtext(k) or "0", path, k, raw) for k in
                     ("ixx", "ixy", "ixz", "iyy", "iyz", "izz")}
                inertia = np.array([[g["ixx"], g["ixy"], g["ixz"]],
                                    [g["ixy"], g["iyy"], g["iyz"]],
                                    [g["ixz"], g["iyz"], g["izz"]]])
        f = None if inertial is None else inertial.find("fluid_added_mass")
        if f is not None:
            fam = np.zeros((6, 6))
            for key, (a, b) in zip(FLUID_KEYS, zip(*np.triu_indices(6))):
                fam[a, b] = fam[b, a] = _num(f.findtext(key) or "0", path, key, raw)
        vols, centres = [], []
        for c in link_el.findall("collision"):
            v = _shape_volume(c.find("geometry"), path) if c.find("geometry") is not None \
                else None
            if v is not None:
                vols.append(v)
                centres.append(_nums(c.findtext("pose") or "0 0 0", path, "<pose>", raw)[:3])
        if vols:                    # as the Buoyancy system: Σ V and the weighted centre
            volume = float(sum(vols))
            cob = np.average(np.array(centres), axis=0, weights=vols)
    if mass is None:
        not_found.append("mass and inertia")
    if volume is None:
        not_found.append("displaced volume and centre of buoyancy (no collision)")
    rho = None
    for p in root.iter("plugin"):
        if (p.get("name") or "").endswith("Buoyancy") and p.findtext("uniform_fluid_density"):
            rho = _num(p.findtext("uniform_fluid_density"), path, "uniform_fluid_density", raw)
    if rho is None:
        not_found.append("fluid density (no Buoyancy system with uniform_fluid_density)")
    if fam is not None and seen_ma and np.any(ma):
        notes.append("both <fluid_added_mass> and plugin added mass: the fluid one is taken")
    m_a, m_a_sign = (fam, "positive") if fam is not None else (
        (ma, "derivative") if seen_ma else (None, "positive"))
    if m_a is None:
        not_found.append("added mass")
    return SimulatorModel("gz-sdf", path, "FLU", "derivative", lin, quad, m_a, m_a_sign,
                          mass, r_g, inertia, volume, cob, "link origin", rho, link,
                          None if model_el is None else model_el.get("name"),
                          not_found=tuple(not_found), notes=tuple(notes))


# --- UUV Simulator xacro and params.yaml ----------------------------------------------------

_OPS = {ast.Add: operator.add, ast.Sub: operator.sub, ast.Mult: operator.mul,
        ast.Div: operator.truediv, ast.Pow: operator.pow, ast.USub: operator.neg,
        ast.UAdd: operator.pos}


def _evaluate(expr: str, props: dict, path: str):
    """A ``${...}`` expression of numbers, properties and + − * / ** (no calls)."""
    def ev(n):
        if isinstance(n, ast.Constant) and isinstance(n.value, (int, float)):
            return n.value
        if isinstance(n, ast.Name) and n.id in props:
            return props[n.id]
        if isinstance(n, ast.BinOp) and type(n.op) in _OPS:
            return _OPS[type(n.op)](ev(n.left), ev(n.right))
        if isinstance(n, ast.UnaryOp) and type(n.op) in _OPS:
            return _OPS[type(n.op)](ev(n.operand))
        raise ValueError
    try:
        return ev(ast.parse(expr.strip(), mode="eval").body)
    except (ValueError, SyntaxError, KeyError):
        return None


def _resolve(text: str, props: dict, path: str, macro_args: dict) -> str:
    def sub(m):
        expr = m.group(1).strip()
        if expr in macro_args:
            return str(macro_args[expr])
        v = _evaluate(expr, props, path)
        if v is None:
            raise ParseError(f"cannot resolve ${{{expr}}} from the file's xacro:property "
                             "elements", path)
        return str(v)
    return re.sub(r"\$\{([^}]*)\}", sub, text)


def read_uuv_xacro(path, namespace: str | None = None) -> SimulatorModel:
    """A UUV Simulator description with ``<hydrodynamic_model type="fossen">`` (xacro or
    URDF) → its model, FRD, negative damping, positive M_A, cob FLU from the CG."""
    path = str(path)
    root, raw = _xml(path)
    xa = "{http://www.ros.org/wiki/xacro}"
    props = {}
    for p in root.iter(f"{xa}property"):
        value = p.get("value", "")
        num = _evaluate(value, props, path)
        props[p.get("name")] = num if num is not None else value
    args = {"namespace": namespace or ""}
    link = next((el for el in root.iter("link") if el.find("hydrodynamic_model") is not None),
                None)
    if link is None:
        raise ParseError("no <link> with a <hydrodynamic_model> in the file", path,
                         hint="a UUV Simulator underwater-object plugin block")
    hm = link.find("hydrodynamic_model")
    kind = (hm.findtext("type") or "").strip()
    if kind != "fossen":
        raise ParseError(f"hydrodynamic model type '{kind}', not 'fossen'", path,
                         _line_of(raw, "<type>"))

    def get(el, tag, n=None):
        text = el.findtext(tag)
        if text is None:
            return None
        vals = _nums(_resolve(text, props, path, args), path, f"<{tag}>", raw)
        if n is not None and len(vals) not in n:
            raise ParseError(f"<{tag}> has {len(vals)} values, expected "
                             f"{' or '.join(map(str, n))}", path, _line_of(raw, f"<{tag}>"))
        return vals

    def square(v):
        return None if v is None else (np.diag(v) if len(v) == 6 else
                                       np.array(v, float).reshape(6, 6))
    ma = get(hm, "added_mass", (36,))
    lin = square(get(hm, "linear_damping", (6, 36)))
    quad_raw = square(get(hm, "quadratic_damping", (6, 36)))
    notes, not_found = [], ["mass, CG and inertia (not in the plugin block)"]
    quad = None if quad_raw is None else np.diag(np.diag(quad_raw))
    if quad_raw is not None and np.any(quad_raw - np.diag(np.diag(quad_raw))):
        notes.append("off-diagonal quadratic_damping ignored, as the plugin ignores it")
    fwd = square(get(hm, "linear_damping_forward_speed", (6, 36)))
    if fwd is not None and np.any(fwd):
        notes.append("linear_damping_forward_speed not imported (the spec has no "
                     "forward-speed damping)")
    vol = get(link, "volume", (1,))
    cob = get(link, "center_of_buoyancy", (3,))
    box = link.find("box")
    dims = None
    if box is not None:
        w, ln, h = (get(box, k, (1,)) for k in ("width", "length", "height"))
        if w and ln and h:
            dims = (ln[0], w[0], h[0])
    neutral = (link.findtext("neutrally_buoyant") or "0").strip() in ("1", "true")
    plugin = next((p for p in root.iter("plugin") if p.find("link") is not None), None)
    rho = None if plugin is None or plugin.findtext("fluid_density") is None else _num(
        _resolve(plugin.findtext("fluid_density"), props, path, args), path, "fluid_density", raw)
    if rho is None:
        not_found.append("fluid density (no <fluid_density>: the plugin's default is 1028)")
    if vol is None and not neutral:
        not_found.append("volume")
    if cob is None:
        not_found.append("center_of_buoyancy")
    if ma is None:
        not_found.append("added mass")
    name = _resolve(link.get("name", ""), props, path, args)
    return SimulatorModel("uuv-xacro", path, "FRD", "derivative", lin, quad,
                          None if ma is None else np.array(ma, float).reshape(6, 6),
                          "positive", None, None, None, None if vol is None else vol[0],
                          None if cob is None else np.array(cob, float), "cg", rho, name,
                          root.get("name"), neutral, dims, tuple(not_found), tuple(notes))


def read_uuv_params(path) -> SimulatorModel:
    """A UUV controller ``params.yaml`` (``uuv_control_interfaces/vehicle.py``)."""
    from .yamlfile import load
    path = str(path)
    doc = load(path)
    d = doc.data or {}
    if not isinstance(d, dict):
        raise ParseError("is not a mapping of parameters (mass: ..., Ma: ...)", path, 1,
                         hint="is this a UUV params.yaml?")

    def array(v, *keys):
        try:
            a = np.asarray(v, float)
        except (TypeError, ValueError):
            raise doc.error(f"'{'.'.join(map(str, keys))}' must hold numbers", *keys,
                            hint="write a list of numbers") from None
        if not (np.abs(a) <= LARGEST).all():      # non-finite, or overflowing the checks
            raise doc.error(f"'{'.'.join(map(str, keys))}' holds a non-finite number or one "
                            "beyond any physical value", *keys, hint="repair the value")
        return a

    def number(key, within=d):
        v = within.get(key)
        if v is None:
            return None
        if isinstance(v, bool) or not isinstance(v, (int, float)):
            raise doc.error(f"'{key}' must be a number, not {type(v).__name__}", key)
        return float(array(v, key))

    def sq(key):
        if d.get(key) is None:
            return None
        a = array(d[key], key)
        if a.shape == (6,):
            return np.diag(a)
        if a.size != 36:
            raise doc.error(f"'{key}' must hold 6 or 36 numbers, not {a.size}", key)
        return a.reshape(6, 6)

    def vector3(key):
        if d.get(key) is None:
            return None
        a = array(d[key], key)
        if a.shape != (3,):
            raise doc.error(f"'{key}' must be 3 numbers [x, y, z]", key)
        return a
    it = d.get("inertial")
    if it is not None and not isinstance(it, dict):
        raise doc.error("'inertial' must be a mapping (ixx: ..., iyy: ...)", "inertial")
    inertia = None if not it else array(
        [[it.get("ixx", 0), it.get("ixy", 0), it.get("ixz", 0)],
         [it.get("ixy", 0), it.get("iyy", 0), it.get("iyz", 0)],
         [it.get("ixz", 0), it.get("iyz", 0), it.get("izz", 0)]], "inertial")
    not_found = [k for k in ("mass", "inertial", "cog", "cob", "volume", "density", "Ma")
                 if d.get(k) is None]
    dims = tuple(number(k) for k in ("length", "width", "height")) if all(
        d.get(k) is not None for k in ("length", "width", "height")) else None
    base_link = d.get("base_link")
    return SimulatorModel("uuv-params", path, "FLU-positions", "derivative",
                          sq("linear_damping"), sq("quad_damping"),
                          sq("Ma"), "positive", number("mass"), vector3("cog"),
                          inertia, number("volume"), vector3("cob"),
                          "link origin", number("density"),
                          None if base_link is None else str(base_link), None, False,
                          dims, tuple(not_found))


def _sniff_tag(*needles):
    def sniff(lines):
        text = "\n".join(lines)
        return 1.0 if all(n in text for n in needles) else 0.0
    return sniff


register_format("gz-sdf", (".sdf", ".world"), read_gz_sdf,
                _sniff_tag("<sdf", "Hydrodynamics"),
                description="gz-sim SDF with the Hydrodynamics plugin (import)",
                family="simulator-model")
register_format("uuv-xacro", (".xacro", ".urdf"), read_uuv_xacro,
                _sniff_tag("<hydrodynamic_model"),
                description="UUV Simulator fossen hydrodynamic model, xacro or URDF (import)",
                family="simulator-model")
register_format("uuv-params", (".yaml", ".yml"), read_uuv_params,
                lambda lines: 1.0 if any(x.startswith("Ma:") for x in lines) and any(
                    x.startswith(("linear_damping:", "quad_damping:")) for x in lines) else 0.0,
                description="UUV Simulator controller params.yaml (import)",
                family="simulator-model")
