"""The vehicle manifest's schema: one table that both checks a manifest and prints itself.

Every key ``build`` reads is a :class:`Key` row here (type, required or not, default,
meaning, unit); ``validate`` walks a document against :data:`ROOT` and ``describe`` prints
the same rows for ``auvmodel build --schema``.  Each section also says how the messages of
the command it stands for (``--rho``, ``--model NAME``) read in manifest words.
"""
from __future__ import annotations

from auvmodel.parsers import schema
from auvmodel.parsers.plausibility import check_density
from auvmodel.parsers.yamlfile import Located

from auvmodel.pipeline.exports import KINDS as EXPORT_KINDS

from dataclasses import dataclass

from auvmodel.pipeline.build.manifest_actuators import ACTUATORS          # thrusters
from auvmodel.pipeline.build.manifest_types import (Bool, Choice, DofMap, Dof, Int, Key,
                                                    ListOf, Num, Section, Sources, Str, Type,
                                                    Units, Vec, label)

EXPORTS = tuple(EXPORT_KINDS)          # the one table of export kinds
MODELS = ("both", "linear", "quadratic", "auto")
AXES = ("x-forward", "x-aft", "fossen")
POS, NONNEG = Num("> 0"), Num(">= 0")
XYZ = Vec(3, "x, y, z")
PATH = Str("path")
LOAD = "N or N m"


def _one_of(a: str, b: str, what: str):
    def check(doc: Located, raw: dict, out: dict, keys: tuple) -> None:
        given = [k for k in (a, b) if raw.get(k) is not None]
        if len(given) != 1:
            raise doc.error(f"{label(keys)} gives {' and '.join(given) or f'neither {a} nor {b}'}",
                            *keys, *given[1:], hint=f"give exactly one of `{a}:` and `{b}:` "
                                                    f"({what})")
    return check


def _limit_or_period(doc, raw, out, keys):
    if raw.get("limit") is not None and raw.get("period") is not None:
        raise doc.error(f"{label(keys)} gives both limit and period", *keys, "period",
                        hint="give `limit:` (zero | infinite) or `period:` [s], not both")


def _compensator(doc, raw, out, keys):
    _one_of("target_linear", "target_margin", "the artificial linear damping D_LA, or the "
            "margin it is sized for")(doc, raw, out, keys)
    _one_of("model", "model_coeffs", "a damping source of the DOF by name, or [linear, "
            "quadratic] coefficients")(doc, raw, out, keys)


FLUID = Section("fluid", (
    Key("rho", POS, "density of the fluid the spec is for", "kg/m^3"),
    Key("g", POS, "acceleration of gravity (weight and buoyancy)", "m/s^2"),
    Key("allow_density", Bool(), "accept densities outside water (990-1050 kg/m^3) here and "
        "on the sources (another fluid); refused otherwise", default=False),
), "the spec's fluid; a mesh source inherits rho")

REFERENCE = Section("reference_point", (
    Key("name", Str(), "name of the point", default="origin"),
    Key("position", XYZ, "position of the point in body axes", "m", default=[0.0, 0.0, 0.0]),
), "the point every matrix and moment is taken about")

RB_TOLERANCES = Section("rigid_body.tolerances", (
    Key("mass_percent", NONNEG, "uncertainty of the mass (±)", "%", shown="0: exact"),
    Key("inertia_percent", NONNEG, "uncertainty of each principal moment about the CG (±)",
        "%", shown="0: exact"),
    Key("cg", Vec(3, "dx, dy, dz", NONNEG), "uncertainty of the CG position (±)", "m",
        shown="0: exact"),
    Key("cb", Vec(3, "dx, dy, dz", NONNEG), "uncertainty of the CB position (±)", "m",
        shown="0: exact"),
), "intervals of the rigid-body numbers, sampled by the uncertainty study",
    command="rigid-body")

RIGID_BODY = Section("rigid_body", (
    Key("mass", POS, "mass of the vehicle", "kg", required=True),
    Key("cg", XYZ, "centre of gravity relative to the reference point", "m",
        default=[0.0, 0.0, 0.0]),
    Key("inertia", Vec(3, "Ix, Iy, Iz", POS), "principal moments of inertia", "kg m^2",
        required=True),
    Key("products", Vec(3, "Ixy, Ixz, Iyz"), "products of inertia", "kg m^2",
        default=[0.0, 0.0, 0.0]),
    Key("products_sign", Choice(("fossen", "tensor")), "fossen: the products are integrals "
        "entered negated; tensor: the tensor's entries as printed", default="fossen"),
    Key("about", Choice(("cg", "co")), "point the inertia is given about (CG or the "
        "reference point)", default="cg"),
    Key("volume", POS, "displaced volume (buoyancy)", "m^3"),
    Key("cb", XYZ, "centre of buoyancy relative to the reference point", "m"),
    Key("dimensions", Vec(3, "length, width, height", POS), "overall size (UUV Simulator's "
        "<box>)", "m"),
), "mass, CG and inertia (M_RB; W and B with fluid.g)", command="rigid-body",
    flags={"--products-sign": "`products_sign:`", "--rho": "`fluid.rho`",
           "--g": "`fluid.g`"})

AM_FILE = Section("added_mass[] (file)", (
    Key("file", PATH, "WAMIT .1 or MCC matrix file", required=True),
    Key("source", Str(), "name of the source in the spec", shown="the file's name"),
    Key("format", Str("format name"), "input format (see `auvmodel formats`)",
        shown="detected"),
    Key("rho", POS, "density the WAMIT values are redimensionalised with (MCC: of per-rho "
        "units)", "kg/m^3", shown="from `out:`"),
    Key("length", POS, "WAMIT length scale ULEN", "m", shown="from `out:`"),
    Key("out", PATH, "the WAMIT run's .out (rho, ULEN, bodies)"),
    Key("axes", Choice(AXES), "axes of the matrix (x-forward, x-aft: z up as WAMIT; an MCC file must state "
        "them or be given them)",
        shown="x-forward (WAMIT)"),
    Key("units", Choice(("si", "per-rho")), "MCC units when the file does not state them"),
    Key("negative", Bool(), "MCC matrix in derivative form (X_udot < 0)", default=False),
    Key("limit", Choice(("zero", "infinite")), "WAMIT frequency limit used", default="zero"),
    Key("period", POS, "WAMIT period used instead of a limit", "s"),
    Key("bodies", Int(), "number of bodies in the WAMIT file", shown="from the file"),
    Key("body", Int(), "which body of the file", default=1),
    Key("origin_at", XYZ, "the file's origin relative to the reference point (none: the matrix stays about "
        "the file's origin)", "m",
        shown="none"),
    Key("symmetrize", Bool(), "keep (M + M^T)/2 and report what was dropped", default=False),
    Key("uncertainty_percent", NONNEG, "stated uncertainty of every entry of this source "
        "(±, percent of the entry), widening the span of the sources", "%", shown="0"),
), "a matrix file", _limit_or_period, "added-mass",
    {"in a second command": "as another source"})

AM_MESH = Section("added_mass[] (mesh)", (
    Key("mesh", PATH, "hull mesh solved with the embedded BEM (GDF, STL, Nemoh .dat, meshio)",
        required=True),
    Key("mesh_units", Str("length unit"), "length unit of a mesh without one (m, mm, ...; required but for GDF)",
        shown="GDF: the file's"),
    Key("mesh_axes", Choice(AXES), "axes of the mesh", default="x-forward"),
    Key("symmetry", Choice(("detect", "none")), "use mirror or rotation symmetry found in the "
        "mesh", default="detect"),
    Key("rho", POS, "density of the fluid", "kg/m^3", shown="fluid.rho"),
    Key("origin_at", XYZ, "the mesh origin relative to the reference point", "m",
        shown="none"),
    Key("source", Str(), "name of the source in the spec", shown="bem"),
    Key("uncertainty_percent", NONNEG, "stated uncertainty of every entry of this source "
        "(±, percent of the entry), widening the span of the sources", "%", shown="0"),
), "a hull mesh (extra `bem`)", command="added-mass",
    flags={"--rho": "`rho:` on the source or `fluid.rho`, which a mesh source inherits"})

AM_PRIMITIVES = Section("added_mass[] (primitives)", (
    Key("primitives", PATH, "SHAPES.yaml of spheres, spheroids and cylinders", required=True),
    Key("source", Str(), "name of the source in the spec", shown="primitives"),
    Key("uncertainty_percent", NONNEG, "stated uncertainty of every entry of this source "
        "(±, percent of the entry), widening the span of the sources", "%", shown="0"),
), "a first guess from primitive shapes", command="added-mass")

_DAMPING_FLAGS = {"--spec-rho": "`fluid.rho`", "--input-rho": "`rho:` in the sweep file",
                  "--rho": "`fluid.rho`", "--reference-point": "`reference_point:`",
                  "--force-unconverged": "`force: true` on the run in the sweep file"}

DAMPING_FILE = Section("damping[] (file)", (
    Key("file", PATH, "sweep table (STAR-CCM+, CFX, Fluent, CSV), sweep file or published "
        "fits", required=True),
    Key("source", Str(), "name of the source in the spec", shown="the file's"),
    Key("weight", NONNEG, "weight of the source in the nominal mean", shown="1"),
    Key("dof", Dof(), "DOF to read (when the columns do not say, or to pick one)",
        shown="the file's"),
    Key("column", Str("column name"), "column holding the force or moment",
        shown="named after the DOF"),
    Key("format", Str("format name"), "input format (see `auvmodel formats`)",
        shown="detected"),
    Key("units", Units(), "units of columns that carry none"),
    Key("x_kind", Choice(("speed", "angular_rate", "iteration", "time")), "what the first "
        "column holds, when its name and unit do not say", shown="from the header"),
    Key("model", Choice(MODELS), "terms fitted", default="both"),
    Key("rho", POS, "density of the input's fluid (scaled to fluid.rho)", "kg/m^3",
        shown="the file's"),
    Key("kind", Choice(("cfd", "experiment")), "what the source is", shown="the file's or cfd"),
    Key("velocity", Choice(("body", "inflow")), "sign convention of the speed", shown="body"),
    Key("force", Choice(("resisting", "on-body")), "sign convention of the force",
        shown="resisting"),
    Key("axes", Str("three letters"), "CFD x, y, z as body directions (FRD, FLU, ...)",
        shown="FRD"),
    Key("moment_point", XYZ, "point the CFD moments are about", "m",
        shown="the reference point"),
), "a sweep or published fits", command="fit-damping", flags=_DAMPING_FLAGS)

DAMPING_POOL = Section("damping[] (pool)", (
    Key("pool", PATH, "pool camera-timing log", required=True),
    Key("thrust_table", PATH, "bollard thrust table the log's commands are looked up in"),
    Key("source", Str(), "name of the source in the spec", default="pool"),
    Key("weight", NONNEG, "weight of the source in the nominal mean", shown="1"),
    Key("model", Choice(MODELS), "terms fitted", default="both"),
    Key("deduction", Bool(), "apply the thrust table's thrust deduction", default=False),
    Key("transient", Bool(), "correct runs that did not reach steady speed (needs M + M_A)",
        default=False),
    Key("inertia", DofMap(POS), "M + M_A per DOF for the transient correction",
        "kg or kg m^2", shown="the spec's M + M_A"),
    Key("tether_quadratic", NONNEG, "tether drag coefficient subtracted", "N s^2/m^2",
        default=0.0),
    Key("rho", POS, "density of the pool water", "kg/m^3"),
), "a pool experiment", command="experiment pool",
    flags={**_DAMPING_FLAGS, "--inertia DOF=VALUE": "`inertia: {DOF: VALUE}` on the source",
           "--inertia": "`inertia: {DOF: VALUE}` on the source"})

COMPENSATOR = Section("compensator", (
    Key("dof", Dof(), "DOF the compensator is for", required=True),
    Key("range", Vec(2, "low, high", ordered=True), "speed range it must hold over",
        "m/s or rad/s", required=True),
    Key("target_linear", POS, "artificial linear damping D_LA (or target_margin)",
        "N s/m or N m s/rad"),
    Key("target_margin", POS, "margin D_LA is sized for (or target_linear)", "%"),
    Key("model", Str("source name"), "damping source of the DOF it cancels with "
        "(or model_coeffs)"),
    Key("model_coeffs", Vec(2, "linear, quadratic", NONNEG), "coefficients it cancels with "
        "(or model)"),
    Key("limit", POS, "thruster limit checked over the range", LOAD),
    Key("x0", Num(), "speed of the tangent linearisation", "m/s or rad/s", default=0.0),
    Key("warn_limits", Bool(), "keep a D_LA beyond the thruster limit, with a warning",
        default=False),
    Key("use_intervals", Bool(), "bound delta with the nominal's intervals", default=True),
), "the nonlinear compensator (Yang et al. 2015)", _compensator, "compensate",
    {"--range LOW HIGH": "`range: [LOW, HIGH]`",
     "--model-coeffs LIN QUAD": "`model_coeffs: [LIN, QUAD]`",
     "--source NAME": "`model: NAME`", "--model NAME": "`model: NAME`",
     "--torque-limit": "`limit:`",
     "pass --warn-limits": "set `warn_limits: true`",
     "--nominal-coeffs LIN QUAD": "a damping nominal of the DOF"})

OVERRIDE = Section("overrides.damping.DOF", (
    Key("linear", NONNEG, "nominal linear coefficient", "N s/m or N m s/rad", required=True),
    Key("quadratic", NONNEG, "nominal quadratic coefficient", "N s^2/m^2 or N m s^2/rad^2",
        required=True),
    Key("reason", Str(), "why (recorded in the provenance)", shown="manifest"),
), "an explicit nominal", command="merge")

OVERRIDES = Section("overrides", (
    Key("damping", DofMap(OVERRIDE), "explicit damping nominals per DOF"),
), "numbers the sources cannot give, visible in the provenance", command="merge")

MERGE_METHODS = ("weighted", "mean", "median", "inverse-variance")
MERGE = Section("merge", (
    Key("method", Choice(MERGE_METHODS), "how every DOF's nominal is formed from its "
        "sources", default="weighted"),
    Key("methods", DofMap(Choice(MERGE_METHODS)), "the method for some DOFs",
        shown="`method`"),
    Key("floor_percent", NONNEG, "least 95 % uncertainty of a source's force in the "
        "disagreement test", "%", default=5.0),
), "merge statistics of the damping sources", command="merge")

UNCERTAINTY = Section("uncertainty", (
    Key("samples", Int(), "sampled vehicles (Latin hypercube)", default=200),
    Key("design", Choice(("lhs", "sobol")), "sampling design", default="lhs"),
    Key("seed", NONNEG, "seed of the design", default=0.0),
    Key("duration", POS, "length of each step response", "s", default=10.0),
    Key("dt", POS, "RK4 step", "s", default=0.05),
    Key("steps", DofMap(POS), "thrust steps per DOF", LOAD,
        shown="each DOF with damping, to half its fitted range"),
    Key("pid", DofMap(Vec(3, "kp, ki, kd")), "PID loops on a DOF's position or angle",
        shown="none"),
    Key("sensitivity_samples", NONNEG, "base samples of the Sobol indices (0: none)",
        default=32.0),
    Key("measure_next", NONNEG, "parameters re-run with a halved interval", default=3.0),
    Key("added_mass", Choice(("all", "diagonal", "none")), "added-mass entries sampled",
        default="all"),
), "an uncertainty study in the report (auvmodel uncertainty)", command="uncertainty")

GATES = Section("gates", (
    Key("max_margin_percent", NONNEG, "largest linear or quadratic margin of any DOF "
        "(a compensated DOF: of the plant D_LA + delta the controller sees)", "%"),
    Key("max_linear_margin_percent", NONNEG, "largest linear margin of any DOF", "%"),
    Key("max_quadratic_margin_percent", NONNEG, "largest quadratic margin of any DOF", "%"),
    Key("max_force_spread_percent", NONNEG, "largest spread of the sources' forces",
        "%"),
    Key("max_birge_ratio", POS, "largest Birge ratio of the disagreement test (1: the "
        "sources agree within their uncertainty)"),
    Key("min_sources", Int(), "fewest damping sources of any DOF (one source: spread not "
        "measured)"),
    Key("max_rmse", POS, "largest fit RMSE of any source and direction", LOAD),
    Key("operating_range", DofMap(Vec(2, "low, high", ordered=True)), "speeds per DOF the "
        "fits must cover", "m/s or rad/s"),
    Key("positive_definite", Bool(), "M_RB + M_A must be positive definite (M_A alone may "
        "be semi-definite): the exporters' rule",
        shown="false"),
), "quality gates: a failed one makes the build exit 3")


def _link(doc, raw, out, keys):
    if raw.get("link_at") is not None and raw.get("link_origin") is not None:
        raise doc.error(f"{label(keys)} gives both link_at and link_origin", *keys,
                        "link_origin", hint="give one: `link_at: cg | reference` or "
                                            "`link_origin: [x, y, z]`")


EXPORT = Section("exports[] (with options)", (
    Key("kind", Choice(EXPORTS), "export kind", required=True),
    Key("file", Str("file name"), "file written in the outdir", shown="NAME + the kind's"),
    Key("gz_version", Choice(("fortress", "garden", "harmonic")), "gz-sim release targeted",
        shown="harmonic"),
    Key("added_mass", Choice(("fluid", "legacy")), "gz-sim: <fluid_added_mass> (DART) or "
        "the plugin's <xDotU> terms", shown="fluid where the target has it"),
    Key("link_at", Choice(("cg", "reference")), "link origin at the CG or the reference "
        "point", shown="gz-sim: reference; uuv: cg"),
    Key("link_origin", XYZ, "link origin relative to the reference point", "m"),
    Key("link_name", Str(), "name of the link", shown="base_link"),
    Key("model_name", Str(), "name of the model / robot", shown="the vehicle's"),
    Key("namespace", Str(), "gz-sim plugin namespace; uuv: the link is NAMESPACE/LINK"),
    Key("neutrally_buoyant", Bool(), "without a volume, take mass / rho instead of refusing",
        shown="false"),
    Key("dimensions", Vec(3, "length, width, height", POS), "uuv: the <box>", "m",
        shown="rigid_body.dimensions"),
    Key("drop_quadratic_cross", Bool(), "uuv: drop off-diagonal D_Q instead of refusing",
        shown="false"),
), "an export with its options", _link, "export",
    {"auvmodel rigid-body --volume V --cb X Y Z": "`rigid_body: {volume: V, cb: [X, Y, Z]}`",
     "--legacy-added-mass": "`added_mass: legacy`", "--link-origin X Y Z":
     "`link_origin: [X, Y, Z]`", "--neutrally-buoyant": "`neutrally_buoyant: true`",
     "--drop-quadratic-cross": "`drop_quadratic_cross: true`",
     "--gz-version harmonic": "`gz_version: harmonic`"})


@dataclass(frozen=True)
class ExportItem(Type):
    """An export: its kind's name, or a mapping with the kind and its options."""
    text = "kind | {kind: KIND, option: value}"

    def check(self, doc, value, keys):
        if isinstance(value, dict):
            return EXPORT.check(doc, value, keys)
        return Choice(EXPORTS).check(doc, value, keys)


COUPLING = Section("damping_matrix[]", (
    Key("force", Dof(), "DOF of the force or moment (row)", required=True),
    Key("velocity", Dof(), "DOF of the velocity (column); not the force's own", required=True),
    Key("linear", Num(), "D_L(force, velocity), positive-D convention (the SNAME derivative's "
        "negative)", "N s/m .. N m s/rad"),
    Key("quadratic", Num(), "D_Q(force, velocity), multiplying |v| v of that velocity",
        "N s^2/m^2 .. N m s^2/rad^2"),
    Key("reason", Str(), "where the number comes from (recorded)"),
), "one coupling damping term", command="build")


def _densities(doc, out) -> None:
    """Every density of the manifest within water's range, unless fluid.allow_density."""
    fluid = out.get("fluid") or {}
    allow = bool(fluid.get("allow_density"))
    switch = "`allow_density: true` under `fluid:`"
    check_density(fluid.get("rho"), "fluid.rho", doc.path, doc.line("fluid", "rho"), allow,
                  switch)
    for section in ("added_mass", "damping"):
        for i, item in enumerate(out.get(section) or []):
            check_density(item.get("rho"), f"{section}[{i}].rho", doc.path,
                          doc.line(section, i, "rho"), allow, switch)


def _root(doc, raw, out, keys):
    _densities(doc, out)
    rho = (out.get("fluid") or {}).get("rho")
    for i, item in enumerate(out.get("added_mass") or []):
        if "mesh" in item and item.get("rho") is None and rho is None:
            raise doc.error(f"added_mass[{i}] (a mesh) needs the fluid density", "added_mass",
                            i, hint="give `rho:` on the source or `fluid.rho`, which a mesh "
                                    "source inherits")


ROOT = Section("manifest", (
    Key("auvmodel_manifest", Int(), "manifest format version (only 1)", required=True),
    Key("name", Str(), "vehicle name (names the output files)", required=True),
    Key("fluid", FLUID, "fluid density and gravity"),
    Key("reference_point", REFERENCE, "the spec's reference point",
        shown="origin (assumed)"),
    Key("rigid_body", RIGID_BODY, "mass, CG, inertia, volume, CB"),
    Key("added_mass", Sources((AM_FILE, AM_MESH, AM_PRIMITIVES)), "added-mass sources, merged "
        "as the mean matrix"),
    Key("damping", Sources((DAMPING_FILE, DAMPING_POOL)), "damping sources, merged per DOF"),
    Key("overrides", OVERRIDES, "explicit nominals with their reason"),
    Key("actuators", ACTUATORS, "the thrusters (layout file) and their gates"),
    Key("compensator", COMPENSATOR, "one DOF's nonlinear compensator"),
    Key("damping_matrix", ListOf(COUPLING), "coupling (off-diagonal) damping terms"),
    Key("merge", MERGE, "merge method per DOF and the disagreement test's floor"),
    Key("uncertainty", UNCERTAINTY, "an uncertainty study shown in the report",
        shown="none"),
    Key("exports", ListOf(ExportItem()), "simulator files to write (only when every gate "
        "passes, unless build --force-exports)"),
    Key("gates", GATES, "quality gates"),
    Key("plots", Bool(), "write the damping plot", default=True),
    Key("allow_negative", Bool(), "keep a fitted added mass or damping that comes out "
        "negative (refused otherwise)", default=False),
), "a vehicle manifest", _root)

SECTIONS = (ROOT, FLUID, REFERENCE, RIGID_BODY, AM_FILE, AM_MESH, AM_PRIMITIVES,
            DAMPING_FILE, DAMPING_POOL, OVERRIDES, OVERRIDE, COMPENSATOR, COUPLING, EXPORT,
            GATES, RB_TOLERANCES, MERGE, UNCERTAINTY)
SECTIONS += (ACTUATORS,)                                          # thrusters


def validate(doc: Located) -> dict:
    """The manifest's data, checked against :data:`ROOT`, numbers as floats, defaults in."""
    schema.version(doc, "auvmodel_manifest")
    return ROOT.check(doc, doc.data, ())


def section_at(data: dict, keys: tuple) -> Section:
    """The deepest section a key path of a checked manifest lies in (for error wording)."""
    here, value, found = ROOT, data, ROOT
    for k in keys:
        if isinstance(here, Section):
            key = next((x for x in here.keys if x.name == k), None)
            if key is None:
                break
            here, value = key.type, value.get(k) if isinstance(value, dict) else None
        elif isinstance(here, Sources):
            ok = isinstance(value, list) and isinstance(k, int) and k < len(value)
            value = value[k] if ok else {}
            here = here.kind_of(value) or here.kinds[0]
        elif isinstance(here, (DofMap, ListOf)):
            here, value = here.item, value.get(k) if isinstance(value, dict) else None
            here = EXPORT if isinstance(here, ExportItem) else here
        else:
            break
        if isinstance(here, Section):
            found = here
    return here.kinds[0] if isinstance(here, Sources) else found


def describe() -> str:
    """The schema, key by key, for ``auvmodel build --schema``."""
    head = ("SECTION", "KEY", "TYPE", "REQUIRED", "DEFAULT", "UNIT", "MEANING")
    rows = {s.name: [(s.name, k.name, k.type.text, "required" if k.required else "optional",
                      k.default_text, k.unit or "-", k.meaning) for k in s.keys]
            for s in SECTIONS}
    every = [head] + [r for group in rows.values() for r in group]
    widths = [max(len(r[i]) for r in every) for i in range(len(head) - 1)]

    def line(r):
        return "  ".join(c.ljust(w) for c, w in zip(r, widths)) + "  " + r[-1]
    out = ["The vehicle manifest (auvmodel_manifest: 1): paths are relative to the manifest, "
           "unknown keys are refused, errors name the manifest's line.", "", line(head)]
    for s in SECTIONS:
        out += ["", f"# {s.name}: {s.meaning}"] + [line(r) for r in rows[s.name]]
    return "\n".join(out) + "\n"
