#!/usr/bin/env python3
"""Write the CISCREA CFD fixtures (fixtures/ciscrea/) and the malformed-input
fixtures (fixtures/bad/).

Usage, from the repository root::

    python tools/make_fixtures.py

Both folders are deleted and rewritten completely.  The output is byte-for-byte
deterministic: every random draw comes from a PCG64 stream keyed by a fixed seed
and the file's path, the convergence shapes are built with plain IEEE
arithmetic recurrences (no libm calls inside the loops), and all derived
constants are rounded to short decimals before use.

Numbers come from Yang et al. 2015, "Modeling of a Complex-Shaped Underwater
Vehicle for Robust Control Scheme", J Intell Robot Syst (shared seed 000):
Table 7 (CFD forces and moment), Table 8 (CFX/STAR-CCM+ fits) and Table 9
(pool-experiment fits).  Every iteration history is a synthetic shape whose
last-100-sample mean equals the converged value of Table 7.

Only numpy and the standard library are used.
"""

from __future__ import annotations

import math
import shutil
import zlib
from decimal import Decimal, localcontext
from fractions import Fraction
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
OUT_CISCREA = ROOT / "fixtures" / "ciscrea"
OUT_BAD = ROOT / "fixtures" / "bad"

SEED = 20150109          # fixed seed of every random stream
WINDOW = 100             # convergence window: the last 100 samples
MAX_FLAT = 0.3e-2        # (max - min) / |mean| over the window
MAX_DRIFT = 0.05e-2      # |slope * WINDOW| / |mean| over the window
MEAN_RTOL = 1e-9         # window mean vs. the published value
RHO = "1023.0"           # kg/m^3, seed 000 Table 6

# ---------------------------------------------------------------------------
# Published numbers (strings exactly as printed in seed 000)
# ---------------------------------------------------------------------------
SPEEDS = ["0.1", "0.2", "0.3", "0.4", "0.5"]                       # m/s
STAR = {  # Table 7, "CCM+" rows, N
    "surge": ["0.273", "1.06", "2.39", "4.253", "6.539"],
    "sway": ["0.5077", "2.011", "4.4531", "8.0222", "12.2759"],
    "heave": ["0.8393", "3.298", "7.43", "12.974", "20.745"],
}
CFX = {  # Table 7, "CFX" rows, N
    "surge": ["0.287", "1.146", "2.577", "4.579", "7.222"],
    "sway": ["0.537", "2.14", "4.815", "8.561", "13.382"],
    "heave": ["0.51", "3.319", "7.47", "13.28", "20.751"],
}
YAW_RATES = ["0.5", "1", "1.5", "2", "2.5", "3", "3.5", "4"]      # rad/s
YAW_MOMENT = ["0.038", "0.149", "0.338", "0.593", "0.932", "1.33", "1.792", "2.381"]  # N m

# Table 8 (CFX column) and Table 9 (experiment column): (linear, quadratic, rmse)
TABLE8_CFX = {
    "surge": ("0.0089", "28.6", "0.01773"),
    "sway": ("0.0", "53.52", "0.00188"),
    "heave": ("0.0", "83.42", "0.103"),
}
TABLE8_STAR = {  # printed for comparison in the README only
    "surge": ("0.2406", "25.75", "0.02294"),
    "sway": ("0.4512", "48.39", "0.0595"),
    "heave": ("0", "82.44", "0.1144"),
    "yaw": ("0.001328", "0.1479", "0.009881"),
}
# (dof, direction, linear, quadratic, rmse, speed_min, speed_max, note)
TABLE9_EXP = [
    ("surge", None, "10.75", "21.4", "0.214", "0.0", "0.5", ""),
    ("sway", None, "9.775", "61.39", "0.3817", "0.0", "0.5", ""),
    ("heave", None, "0.0", "83.42", "0.5924", "0.0", "0.5", "dive"),
    ("yaw", -1, "0.0321", "0.3513", "0.119", "0.0", "4.0", "left"),
    ("yaw", +1, "0.1081", "0.3338", "0.117", "0.0", "4.0", "right"),
]

STAR_HEADERS = {
    "surge": ["Iteration", "Drag Monitor: Drag Monitor (N)", "Side Force Monitor: Force (N)"],
    "sway": ["Iteration", "Fy Monitor: Force (N)"],
    "heave": ["Iteration", "Fz Monitor: Force (N)"],
}
STAR_COLUMN = {"surge": "Drag Monitor", "sway": "Fy Monitor", "heave": "Fz Monitor"}
CFX_HEADER = ('"ACCUMULATED TIMESTEP","USER POINT,Drag X [N]",'
              '"USER POINT,Pressure Probe,""Default Domain"",'
              '""x= 1.00E+00,y= 0.00E+00,z= 0.00E+00"",Pressure [Pa]"')

KNOT = Fraction(1852, 3600)                 # m/s per knot (exact)
LBF = Fraction("4.4482216152605")           # N per lbf (exact by definition)
FURLONG_PER_FORTNIGHT = Fraction("201.168") / 1209600   # m/s

# ---------------------------------------------------------------------------
# Number formatting
# ---------------------------------------------------------------------------


def java_double(x: float) -> str:
    """Java ``Double.toString``: shortest round-trip digits; plain notation for
    1e-3 <= |x| < 1e7, otherwise ``d.dddE<exp>`` with no '+' sign."""
    x = float(x)
    if math.isnan(x):
        return "NaN"
    if math.isinf(x):
        return "Infinity" if x > 0 else "-Infinity"
    if x == 0.0:
        return "-0.0" if math.copysign(1.0, x) < 0 else "0.0"
    sign = "-" if x < 0 else ""
    d = Decimal(repr(abs(x))).normalize()
    _, digits_t, exp = d.as_tuple()
    digits = "".join(map(str, digits_t))
    e10 = len(digits) - 1 + exp                # scientific exponent
    if 1e-3 <= abs(x) < 1e7:
        if e10 >= 0:
            ip = digits[: e10 + 1].ljust(e10 + 1, "0")
            fp = digits[e10 + 1:] or "0"
        else:
            ip = "0"
            fp = "0" * (-e10 - 1) + digits
        return f"{sign}{ip}.{fp}"
    return f"{sign}{digits[0]}.{digits[1:] or '0'}E{e10}"


def cfx_num(x: float) -> str:
    """cfx5mondata style: 9 significant digits, lower-case signed exponent."""
    return "%.8e" % x


def post_num(x: float) -> str:
    """CFD-Post table style."""
    return "%.6e" % x


def sig10(q: Fraction) -> str:
    """Exact rational -> 10 significant digits, plain notation."""
    with localcontext() as ctx:
        ctx.prec = 10
        d = Decimal(q.numerator) / Decimal(q.denominator)
    s = format(d, "f")
    return s


def rnd(x: float, nd: int) -> float:
    """Round a derived constant to a short decimal literal (platform-proof)."""
    return float(f"{x:.{nd}f}")


# ---------------------------------------------------------------------------
# Random streams and convergence shapes
# ---------------------------------------------------------------------------


def stream(name: str) -> np.random.Generator:
    key = zlib.crc32(name.encode("utf-8"))
    return np.random.Generator(np.random.PCG64(np.random.SeedSequence([SEED, key])))


class Draw:
    """Uniform draws from one stream, consumed in a fixed order."""

    def __init__(self, name: str):
        self.rng = stream(name)

    def u(self, lo: float, hi: float, nd: int = 6) -> float:
        return rnd(lo + (hi - lo) * float(self.rng.random()), nd)

    def i(self, lo: int, hi: int) -> int:
        return lo + int(float(self.rng.random()) * (hi - lo + 1))

    def gauss(self, n: int) -> list[float]:
        """n approximately standard-normal numbers (Irwin-Hall, 4 uniforms)."""
        u = self.rng.random((n, 4))
        s3 = 1.7320508075688772
        return [(float(a) + float(b) + float(c) + float(d) - 2.0) * s3 for a, b, c, d in u]


def shape(dr: Draw, n: int) -> list[float]:
    """Relative transient (-> 0) of a monitored force, without noise.

    Sum of an initial spike or dip, a damped oscillation and a slow exponential
    approach.  All decay rates scale with the length of the run so that the
    transient is < 1e-6 (relative) inside the last WINDOW samples.  Short runs
    (CFX-like, < 400 samples) get a faster spike and a shorter period.
    """
    k0 = n - WINDOW
    if k0 >= 300:
        period = dr.u(40.0, 130.0, 3)
        tau1 = dr.u(6.0, 18.0, 3)
    else:
        period = dr.u(0.10 * k0, 0.22 * k0, 3)
        tau1 = dr.u(2.0, 5.0, 3)
    a_osc = dr.u(0.15, 0.45, 4)
    phase = dr.u(0.0, 6.283185, 6)
    a_slow = dr.u(0.03, 0.10, 4) * (1 if dr.u(0.0, 1.0) < 0.5 else -1)
    o_prev = rnd(a_osc * math.cos(phase), 9)
    if dr.u(0.0, 1.0) < 0.5:                 # start far above the final value
        start = dr.u(1.5, 4.0, 4)
    else:                                    # or from (almost) nothing
        start = -dr.u(0.95, 1.3, 4)
    a_spike = start - o_prev - a_slow        # so that the first sample is 1 + start
    r1 = rnd(1.0 - 1.0 / tau1, 12)
    rho = math.exp(-14.0 / k0)
    c1 = rnd(2.0 * rho * math.cos(2.0 * math.pi / period), 12)
    c2 = rnd(rho * rho, 12)
    r3 = rnd(math.exp(-12.0 / k0), 12)
    o = rnd(a_osc * rho * math.cos(2.0 * math.pi / period + phase), 9)
    s, sl = a_spike, a_slow
    out = []
    for _ in range(n):
        out.append(s + o_prev + sl)
        s *= r1
        sl *= r3
        o_prev, o = o, c1 * o - c2 * o_prev
    return out


def ar_noise(dr: Draw, n: int, sigma: float, early: list[float] | None = None,
             phi: float = 0.7) -> list[float]:
    """AR(1) noise with marginal std ``sigma``; larger while ``early`` is large."""
    z = dr.gauss(n)
    inn = sigma * rnd(math.sqrt(1.0 - phi * phi), 12)
    e, out = 0.0, []
    for k in range(n):
        boost = 1.0 if early is None else 1.0 + 20.0 * min(1.0, abs(early[k]))
        e = phi * e + inn * boost * z[k]
        out.append(e)
    return out


def converged(name: str, final: float, n: int, *,
              noise_rel: float = 1e-4) -> list[float]:
    """History of length n whose last-WINDOW mean is ``final`` (before printing)."""
    dr = Draw(name)
    rel = shape(dr, n)
    noise = ar_noise(dr, n, noise_rel, early=rel)
    vals = [final * (1.0 + r + e) for r, e in zip(rel, noise)]
    shift = final - math.fsum(vals[-WINDOW:]) / WINDOW
    return [v + shift for v in vals]


def near_zero(name: str, n: int, *, scale: float) -> list[float]:
    """Side force / cross force: small transient, then noise around ~0."""
    dr = Draw(name)
    rel = shape(dr, n)
    mean = dr.u(-2e-4, 2e-4, 7)
    amp = scale * dr.u(0.002, 0.006, 5)
    noise = ar_noise(dr, n, 1.2e-4, phi=0.6)
    return [mean + amp * r + e for r, e in zip(rel, noise)]


def fix_cfx_mean(vals: list[float], target: str) -> list[str]:
    """Format with %.8e, then nudge single last-digit quanta inside the window
    so that the decimal mean of the printed window equals ``target`` exactly."""
    strs = [cfx_num(v) for v in vals]
    tail = list(range(len(vals) - WINDOW, len(vals)))
    exps = {int(strs[i].split("e")[1]) for i in tail}
    assert len(exps) == 1, "window crosses a decade"
    quantum = Decimal(1).scaleb(exps.pop() - 8)
    diff = Decimal(target) * WINDOW - sum(Decimal(strs[i]) for i in tail)
    k = diff / quantum
    assert k == k.to_integral_value(), (target, k)
    k = int(k)
    assert abs(k) <= WINDOW
    resid = {i: Decimal(repr(vals[i])) - Decimal(strs[i]) for i in tail}
    order = sorted(tail, key=lambda i: (-resid[i] if k > 0 else resid[i], i))
    for i in order[: abs(k)]:
        strs[i] = cfx_num(float(Decimal(strs[i]) + (quantum if k > 0 else -quantum)))
    assert sum(Decimal(strs[i]) for i in tail) == Decimal(target) * WINDOW
    return strs


# ---------------------------------------------------------------------------
# Checks on what is printed
# ---------------------------------------------------------------------------


def window_stats(y: list[float]) -> dict:
    w = np.array(y[-WINDOW:], dtype=float)
    mean = float(np.mean(w))
    slope = float(np.polyfit(np.arange(WINDOW, dtype=float), w, 1)[0])
    return {
        "mean": mean,
        "flat": float((w.max() - w.min()) / abs(mean)),
        "drift": abs(slope * WINDOW) / abs(mean),
    }


def check_history(label: str, printed: list[str], target: str,
                  rtol: float = MEAN_RTOL) -> dict:
    y = [float(s) for s in printed]
    st = window_stats(y)
    st["mean_err"] = abs(st["mean"] - float(target)) / float(target)
    assert st["flat"] <= MAX_FLAT, (label, st)
    assert st["drift"] <= MAX_DRIFT, (label, st)
    assert st["mean_err"] <= rtol, (label, st)
    # "start far from the final value"
    assert abs(y[0] - float(target)) > 0.5 * float(target), (label, y[0])
    return st


# ---------------------------------------------------------------------------
# Writers
# ---------------------------------------------------------------------------


def write(path: Path, text: str, *, eol: str = "\n", bom: bool = False,
          final_newline: bool = True) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    lines = text.split("\n")
    if lines and lines[-1] == "":
        lines.pop()
    body = eol.join(lines) + (eol if final_newline else "")
    data = body.encode("utf-8")
    if bom:
        data = b"\xef\xbb\xbf" + data
    path.write_bytes(data)


def quoted(fields: list[str]) -> str:
    return ",".join('"' + f.replace('"', '""') + '"' for f in fields)


AXES = {"surge": "BRU", "sway": "FLU", "heave": "FLU"}
AXES_NOTE = {"surge": "CFD x aft (along the flow), y starboard, z up",
             "sway": "CFD x forward, y port, z up; the flow runs along +y",
             "heave": "CFD x forward, y port, z up; the flow runs along +z"}


def sweep_yaml(*, comment: str, source: str, code: str, dof: str, column: str,
               column_comment: str, runs: list[tuple[str, str]],
               extra: list[str] | None = None) -> str:
    # The fluid runs along +(CFD axis of the DOF) past the fixed body, so the body moves
    # the other way relative to the water: the axes put that direction at +Fossen.
    axes = AXES[dof]
    lines = [
        f"# {comment}",
        "auvmodel_sweep: 1",
        f"source: {source}",
        f"code: {code}",
        f"dof: {dof}",
        f"rho: {RHO}            # kg/m^3, fluid density used in the CFD",
        "conventions:",
        "  velocity: inflow     # the fluid moves past a fixed body",
        "  force: on-body       # the monitor reports the force on the body",
        f"  axes: {axes}            # {AXES_NOTE[dof]}",
        "speed_unit: m/s",
        f"column: {column}{column_comment}",
    ]
    lines += extra or []
    lines.append("runs:")
    lines += [f"  - {{speed: {s}, file: {f}}}" for s, f in runs]
    return "\n".join(lines) + "\n"


def col_comment(column: str) -> str:
    pad = max(1, 15 - len(column))
    return " " * pad + "# which column of each run file holds the force"


# ---------------------------------------------------------------------------
# Fits (numpy only): F = linear * v + quadratic * v|v|, coefficients >= 0,
# zero-speed point included, RMSE = sqrt(SSE / (n - p)), p = free coefficients
# ---------------------------------------------------------------------------


def nnls_fit(x: list[str], y: list[str]) -> dict:
    v = np.array([0.0] + [float(s) for s in x])
    f = np.array([0.0] + [float(s) for s in y])
    cols = np.column_stack([v, v * np.abs(v)])
    best = None
    for active in ([0, 1], [1], [0]):
        a = cols[:, active]
        c = np.linalg.lstsq(a, f, rcond=None)[0]
        if np.any(c < 0):
            continue
        coef = np.zeros(2)
        coef[active] = c
        sse = float(np.sum((cols @ coef - f) ** 2))
        if best is None or sse < best["sse"] - 1e-15:
            best = {"linear": float(coef[0]), "quadratic": float(coef[1]), "sse": sse,
                    "p": int(np.count_nonzero(coef))}
        if active == [0, 1]:
            break          # interior optimum is feasible: it is the NNLS solution
    best["n"] = len(v)
    best["rmse"] = math.sqrt(best["sse"] / (best["n"] - best["p"]))
    return best


def g6(x: float) -> str:
    return f"{x:#.6g}"


# ---------------------------------------------------------------------------
# fixtures/ciscrea
# ---------------------------------------------------------------------------


def make_ciscrea() -> list[tuple]:
    stats = []   # (relative path, n, stats)
    base = OUT_CISCREA

    # --- STAR-CCM+ monitor histories --------------------------------------
    for dof in ("surge", "sway", "heave"):
        runs = []
        for sp, val in zip(SPEEDS, STAR[dof]):
            rel = f"starccm/{dof}/run_{sp}ms.csv"
            n = Draw(rel + "#n").i(800, 1500)
            y = converged(rel, float(val), n)
            printed = [java_double(v) for v in y]
            cols = [printed]
            if dof == "surge":
                side = near_zero(rel + "#side", n, scale=float(val))
                assert max(abs(s) for s in side[-WINDOW:]) < 1e-3
                cols.append([java_double(s) for s in side])
            rows = [quoted(STAR_HEADERS[dof])]
            for k in range(n):
                rows.append(",".join([str(k + 1)] + [c[k] for c in cols]))
            write(base / rel, "\n".join(rows) + "\n",
                  bom=(sp == "0.3"), eol="\r\n" if sp == "0.4" else "\n")
            stats.append((rel, n, val, check_history(rel, printed, val)))
            runs.append((sp, f"{dof}/run_{sp}ms.csv"))
        write(base / "starccm" / f"{dof}.yaml", sweep_yaml(
            comment=f"auvmodel sweep file: STAR-CCM+ {dof} runs of CISCREA (seed 000 Table 7)",
            source="starccm", code="STAR-CCM+", dof=dof, column=STAR_COLUMN[dof],
            column_comment=col_comment(STAR_COLUMN[dof]), runs=runs))

    rows = [quoted(["Angular Velocity (rad/s)", "Yaw Moment Monitor: Moment (N-m)"])]
    rows += [f"{java_double(float(r))},{java_double(float(m))}"
             for r, m in zip(YAW_RATES, YAW_MOMENT)]
    write(base / "starccm" / "yaw_plot.csv", "\n".join(rows) + "\n")
    write(base / "starccm" / "yaw.yaml", "\n".join([
        "# auvmodel sweep file: STAR-CCM+ yaw sweep of CISCREA (seed 000 Table 7), one table",
        "auvmodel_sweep: 1",
        "source: starccm",
        "code: STAR-CCM+ (moving reference frame)",
        "dof: yaw",
        f"rho: {RHO}            # kg/m^3, fluid density used in the CFD",
        "conventions:",
        "  velocity: body       # the body's rotation rate in the moving reference frame",
        "  force: resisting     # the plot shows the moment resisting the rotation",
        "  axes: FRD            # CFD x forward, y starboard, z down",
        "  moment_point: [0.0, 0.0, 0.0]   # m, the rotation axis through the body origin",
        "speed_unit: rad/s",
        "table: yaw_plot.csv   # a sweep table: one row per run",
    ]) + "\n")

    # --- ANSYS CFX: cfx5mondata surge histories + CFD-Post sway/heave -------
    runs = []
    for sp, val in zip(SPEEDS, CFX["surge"]):
        rel = f"cfx/surge/run_{sp}ms.csv"
        n = Draw(rel + "#n").i(180, 300)
        y = converged(rel, float(val), n)
        printed = fix_cfx_mean(y, val)
        # probe 1 m ahead of the body: reference pressure + a small share of q
        q = 0.5 * 1023.0 * float(sp) ** 2
        gauge = converged(rel + "#p", 0.05 * q, n, noise_rel=1e-3)
        pres = [101325.0 + g for g in gauge]
        rows = [CFX_HEADER]
        rows += [f"{k + 1},{printed[k]},{cfx_num(pres[k])}" for k in range(n)]
        write(base / rel, "\n".join(rows) + "\n")
        stats.append((rel, n, val, check_history(rel, printed, val)))
        runs.append((sp, f"surge/run_{sp}ms.csv"))
    write(base / "cfx" / "surge.yaml", sweep_yaml(
        comment="auvmodel sweep file: ANSYS CFX surge runs of CISCREA (seed 000 Table 7)",
        source="cfx", code="ANSYS CFX", dof="surge", column="Drag X",
        column_comment=col_comment("Drag X"), runs=runs))

    rows = ["", "[Name]", "CISCREA sweep", "", "[Data]",
            "Velocity [ m s^-1 ], Sway Force [ N ], Heave Force [ N ]"]
    rows += [", ".join(post_num(float(s)) for s in (sp, sw, hv))
             for sp, sw, hv in zip(SPEEDS, CFX["sway"], CFX["heave"])]
    write(base / "cfx" / "post_sway_heave.csv", "\n".join(rows) + "\n\n")

    # --- ANSYS Fluent (synthetic): heave report files -----------------------
    runs = []
    for sp, val in zip(SPEEDS, STAR["heave"]):
        name = f"fz-{sp}ms-rfile"
        rel = f"fluent/heave/{name}.out"
        n = Draw(rel + "#n").i(400, 900)
        y = converged(rel, float(val), n)
        fx = near_zero(rel + "#fx", n, scale=float(val))
        printed = [repr(v) for v in y]
        rows = ['"fz-rfile"', '"Iteration" "fz etc.."', '("Iteration" "fz" "fx")']
        rows += [f"{k + 1} {printed[k]} {repr(fx[k])}" for k in range(n)]
        write(base / rel, "\n".join(rows) + "\n")
        stats.append((rel, n, val, check_history(rel, printed, val)))
        runs.append((sp, f"heave/{name}.out"))
    write(base / "fluent" / "heave.yaml", sweep_yaml(
        comment=("auvmodel sweep file: ANSYS Fluent heave runs of CISCREA "
                 "(SYNTHETIC: seed 000 has no Fluent runs; values = STAR-CCM+ heave, Table 7)"),
        source="fluent", code="ANSYS Fluent", dof="heave", column="fz",
        column_comment=col_comment("fz"), runs=runs,
        extra=["units: {fz: N, fx: N}  # Fluent report files carry no units"]))

    # --- plain sweep tables --------------------------------------------------
    t = base / "tables"
    rows = ["speed (m/s),surge (N),sway (N),heave (N)"]
    rows += [",".join(r) for r in zip(SPEEDS, STAR["surge"], STAR["sway"], STAR["heave"])]
    write(t / "table7_starccm.csv", "\n".join(rows) + "\n")
    rows = ["speed [m/s];surge [N];sway [N];heave [N]"]
    rows += [";".join(r) for r in zip(SPEEDS, CFX["surge"], CFX["sway"], CFX["heave"])]
    write(t / "table7_cfx_semicolon.csv", "\n".join(rows) + "\n")
    rows = ["rate [ rad s^-1 ]\tyaw [ N m ]"]
    rows += ["\t".join(r) for r in zip(YAW_RATES, YAW_MOMENT)]
    write(t / "table7_yaw_tab.tsv", "\n".join(rows) + "\n")
    rows = ["speed (knot),surge (lbf)"]
    rows += [f"{sig10(Fraction(sp) / KNOT)},{sig10(Fraction(f) / LBF)}"
             for sp, f in zip(SPEEDS, STAR["surge"])]
    write(t / "ftps_kts.csv", "\n".join(rows) + "\n")

    # --- published fits ------------------------------------------------------
    p = base / "published"
    lines = [
        "# Published CFX fits of CISCREA, seed 000 Table 8 (not reproducible from Table 7: see README)",
        "auvmodel_published_fit: 1",
        "source: cfx-published",
        "kind: cfd",
        "reference: Yang et al. 2015, J Intell Robot Syst, Table 8 (ANSYS CFX)",
        f"rho: {RHO}",
        "fits:",
    ]
    lines += [f"  - {{dof: {d}, linear: {a}, quadratic: {b}, rmse: {r}, speed_range: [0.0, 0.5]}}"
              for d, (a, b, r) in TABLE8_CFX.items()]
    write(p / "cfx_table8.yaml", "\n".join(lines) + "\n")

    lines = [
        "# Published pool-experiment fits of CISCREA, seed 000 Table 9 (fluid density not given)",
        "auvmodel_published_fit: 1",
        "source: pool-experiment",
        "kind: experiment",
        "reference: Yang et al. 2015, J Intell Robot Syst, Table 9 (pool experiment)",
        "fits:",
    ]
    for d, direc, a, b, r, lo, hi, note in TABLE9_EXP:
        dpart = "" if direc is None else f"direction: {direc:+d}, "
        cmt = f"  # {note}" if note else ""
        lines.append(f"  - {{dof: {d}, {dpart}linear: {a}, quadratic: {b}, rmse: {r}, "
                     f"speed_range: [{lo}, {hi}]}}{cmt}")
    write(p / "experiment_table9.yaml", "\n".join(lines) + "\n")
    rows = ["dof,direction,linear,quadratic,rmse,speed_min,speed_max"]
    rows += [",".join([d, "" if direc is None else str(direc), a, b, r, lo, hi])
             for d, direc, a, b, r, lo, hi, _ in TABLE9_EXP]
    write(p / "experiment_table9.csv", "\n".join(rows) + "\n")

    write(base / ".gitattributes",
          "# byte-exact fixtures: BOM, CRLF and LF variants are deliberate\n* -text\n")
    write(base / "README.md", ciscrea_readme(stats))
    return stats


def fmt_pct(x: float) -> str:
    return f"{100 * x:.4f}"


def ciscrea_readme(stats: list[tuple]) -> str:
    star = {d: nnls_fit(SPEEDS, STAR[d]) for d in STAR}
    cfx = {d: nnls_fit(SPEEDS, CFX[d]) for d in CFX}
    yaw = nnls_fit(YAW_RATES, YAW_MOMENT)

    def fitrow(label, f, pub=None, x="v"):
        lin = "0 (dropped)" if f["linear"] == 0 else g6(f["linear"])
        quad = "0 (dropped)" if f["quadratic"] == 0 else g6(f["quadratic"])
        s = f"| {label} | {lin} | {quad} | {g6(f['rmse'])} | {f['n']} | {f['p']} |"
        if pub is not None:
            lin_pub = "" if float(pub[0]) == 0 else f" + {pub[0]} {x}"
            s += f" {pub[1]} {x}²{lin_pub}, RMSE {pub[2]} |"
        return s

    hist_rows = "\n".join(
        f"| `{rel}` | {n} | {val} | {fmt_pct(st['flat'])} | {fmt_pct(st['drift'])} | {st['mean_err']:.1e} |"
        for rel, n, val, st in stats)

    return f"""# CISCREA CFD fixtures

Converged drag values of the CISCREA semi-AUV from seed 000 (Yang, Clement,
Mansour, Li, Wu 2015, *Modeling of a Complex-Shaped Underwater Vehicle for
Robust Control Scheme*, J Intell Robot Syst, DOI 10.1007/s10846-015-0186-2),
written in the export formats of STAR-CCM+, ANSYS CFX / CFD-Post and ANSYS Fluent,
plus plain sweep tables and the published fits.

Regenerate with `make fixtures`, which runs `python tools/make_fixtures.py`
from the repository root. The script deletes and rewrites `fixtures/ciscrea/`
and `fixtures/bad/`; the output is byte-for-byte deterministic (fixed seed).
Do not edit these files by hand. `.gitattributes` marks every file `-text` so
that git never rewrites the BOM/CRLF/LF variants.

## Physical setup (seed 000, Tables 6 and 7)

* Fluid density in the CFD: **rho = 1023 kg/m³** (seawater, Table 6).
* Velocities 0.1 … 0.5 m/s (surge, sway, heave); yaw rate 0.5 … 4 rad/s.
* Conventions of every CFD file here (also stated in each sweep YAML):
  * `velocity: inflow` — the vehicle is fixed and the fluid moves past it at
    the given speed;
  * `force: on-body` — the solver reports the force **on** the body, which
    points downstream, so the monitor value is **positive** and equals the
    Table 7 number (the damping force on a moving vehicle is its negative);
  * `axes` — the directions of the CFD x, y, z axes: `BRU` for surge (x aft,
    along the flow from bow to stern, y starboard, z up) and `FLU` for sway and
    heave (x forward, y port, z up; the flow runs along +y from starboard to
    port, or along +z from keel to top). The fluid flows along +axis past the
    fixed body, so the body moves forward, to starboard, or down relative to
    the water: every fit lands in the positive Fossen direction.
* Units: forces in N, yaw moment in N·m, speeds in m/s, yaw rate in rad/s,
  except `tables/ftps_kts.csv` (knot, lbf).

## Files and provenance

All iteration histories are **synthetic shapes** (initial spike or dip, damped
oscillation, exponential approach, AR(1) noise of relative std ~1e-4) placed
around the paper's converged values: the paper publishes only the converged
numbers. In every history the mean of the **last 100 samples, as printed**,
equals the Table 7 value (relative error ≤ 1e-9), the range of those samples
is ≤ 0.3 % of the mean and the linear drift (|slope| × 100 samples / |mean|)
is ≤ 0.05 %.

| Path | Format | Numbers from |
|---|---|---|
| `starccm/surge/run_<v>ms.csv` | STAR-CCM+ monitor export, `"Iteration","Drag Monitor: Drag Monitor (N)","Side Force Monitor: Force (N)"`, Java `Double.toString` numbers | Table 7 CCM+ surge; side force is ~0 (synthetic) |
| `starccm/sway/run_<v>ms.csv` | same, `"Iteration","Fy Monitor: Force (N)"` | Table 7 CCM+ sway |
| `starccm/heave/run_<v>ms.csv` | same, `"Iteration","Fz Monitor: Force (N)"` | Table 7 CCM+ heave |
| `starccm/{{surge,sway,heave}}.yaml` | sweep files (speed → run file, column, conventions, rho) | Table 7 speeds |
| `starccm/yaw_plot.csv` | STAR-CCM+ XY-plot export, one row per run: `"Angular Velocity (rad/s)","Yaw Moment Monitor: Moment (N-m)"` | Table 7 CCM+ yaw, exact |
| `starccm/yaw.yaml` | sweep file pointing at `yaw_plot.csv` (`table:`), with its source name, rho and conventions | — |
| `cfx/surge/run_<v>ms.csv` | `cfx5mondata` CSV (quoted headers with commas and doubled quotes; `%.8e` numbers); 2nd column drag, 3rd a pressure probe (synthetic, ~101325 Pa) | Table 7 CFX surge |
| `cfx/surge.yaml` | sweep file, `column: Drag X` | Table 7 speeds |
| `cfx/post_sway_heave.csv` | CFD-Post table (`[Name]`/`[Data]`, `", "` delimiter, `[ m s^-1 ]` units) | Table 7 CFX sway and heave, exact |
| `fluent/heave/fz-<v>ms-rfile.out` | Fluent report file (`"fz-rfile"`, truncated `"fz etc.."` line, `("Iteration" "fz" "fx")`), space separated | **entirely synthetic**: seed 000 has no Fluent runs; the STAR-CCM+ heave values of Table 7 are reused; `fx` ~0 |
| `fluent/heave.yaml` | sweep file with `units: {{fz: N, fx: N}}` (report files carry no units) | — |
| `tables/table7_starccm.csv` | plain table, `,` | Table 7 CCM+ surge/sway/heave, exact |
| `tables/table7_cfx_semicolon.csv` | plain table, `;`, dot decimals | Table 7 CFX, exact |
| `tables/table7_yaw_tab.tsv` | plain table, tab, `[ rad s^-1 ]`, `[ N m ]` | Table 7 CCM+ yaw, exact |
| `tables/ftps_kts.csv` | plain table in knot and lbf, 10 significant digits | Table 7 CCM+ surge converted with 1 knot = 1852/3600 m/s, 1 lbf = 4.4482216152605 N |
| `published/cfx_table8.yaml` | published-fit file | Table 8, CFX column |
| `published/experiment_table9.yaml`, `.csv` | published-fit file / same as CSV; yaw `direction: -1` = left, `+1` = right; rho unknown (omitted) | Table 9, experiment column |

Deliberate byte-level variants (STAR-CCM+ files, all three DOFs):
`run_0.3ms.csv` starts with a UTF-8 BOM (Excel re-save) and
`run_0.4ms.csv` uses CRLF line endings; all other files are UTF-8 without BOM,
LF, with a final newline (`cfx/post_sway_heave.csv` ends with a blank line,
as CFD-Post writes it).

The CFX drag values are printed with 9 significant digits; single
last-digit units inside the window were adjusted so that the printed window
mean is exactly the Table 7 value (so 1e-9 is met for CFX too).

## Measured convergence of each history (last 100 samples, as printed)

| File | samples | Table 7 value (N) | (max−min)/\\|mean\\| % | drift % | mean rel. error |
|---|---|---|---|---|---|
{hist_rows}

## Expected fits

Model: F = linear · v + quadratic · v|v|, both coefficients ≥ 0 (NNLS), fitted
through the origin with the zero-speed point (0, 0) counted as a sample, so
n = 6 for the translations and n = 9 for yaw. RMSE = sqrt(SSE / (n − p)) where
p is the number of coefficients left non-zero (a coefficient pinned at 0 by
NNLS is not counted). Values to 6 significant digits; tests should allow a
relative tolerance of about 1e-5.

STAR-CCM+ (Table 7 CCM+ rows; also the expected result for the STAR-CCM+
history sweeps, the plain tables, `ftps_kts.csv` after conversion to SI, and
for heave the synthetic Fluent sweep):

| DOF | linear | quadratic | RMSE | n | p | Table 8 STAR-CCM+ (printed) |
|---|---|---|---|---|---|---|
{fitrow("surge (N)", star["surge"], TABLE8_STAR["surge"])}
{fitrow("sway (N)", star["sway"], TABLE8_STAR["sway"])}
{fitrow("heave (N)", star["heave"], TABLE8_STAR["heave"])}
{fitrow("yaw (N·m, x in rad/s)", yaw, TABLE8_STAR["yaw"], x="x")}

CFX refits of Table 7 CFX rows (expected result for `cfx/surge.yaml` and
`cfx/post_sway_heave.csv`), compared with the published CFX fits:

| DOF | linear | quadratic | RMSE | n | p | Table 8 CFX (printed) |
|---|---|---|---|---|---|---|
{fitrow("surge (N)", cfx["surge"], TABLE8_CFX["surge"])}
{fitrow("sway (N)", cfx["sway"], TABLE8_CFX["sway"])}
{fitrow("heave (N)", cfx["heave"], TABLE8_CFX["heave"])}

## Known flaws of the source

* **Table 7 CFX values do not reproduce Table 8's CFX fits.** Refitting the
  Table 7 CFX rows gives surge {g6(cfx["surge"]["quadratic"])} v² (the linear term is
  dropped; an unconstrained fit wants a negative one) instead of
  28.6 v² + 0.0089 v, and heave {g6(cfx["heave"]["quadratic"])} v² instead of 83.42 v²
  (RMSE {g6(cfx["heave"]["rmse"])} vs 0.103). Only the sway coefficient agrees
  ({g6(cfx["sway"]["quadratic"])} vs 53.52), with a slightly different RMSE. No
  variant tried (with or without the zero point, constrained or not) gives all
  three published CFX fits. `published/cfx_table8.yaml` therefore holds the
  printed numbers as published, not something to re-derive.
* The Table 9 heave (dive) experiment fit, 83.42 v², is identical to the
  Table 8 CFX heave fit — possibly a copying slip in the paper; it is stored
  as printed.
* The STAR-CCM+ fits of Table 8 are reproduced to the printed digits for
  surge, sway and heave; the yaw fit is close but not identical
  (0.1479 x² + 0.001328 x, RMSE 0.009881 printed).

## Thrusters (assumed)

The six propellers of Table 1 ("2 vertical and 4 horizontal") and their bollard
thrust are assumptions of the shape of Fig. 11 and Table 10, written by
`tools/make_ciscrea_thrusters.py` into `thrusters/` (its README gives every
number): four horizontal propellers vectored at ±45° at the corners
(±0.15, ±0.15, 0) m, two vertical ones at (0, ∓0.16, 0) m pushing down, all in
the CG's horizontal plane (so T has rank 5 and pitch is not controlled); one
bollard table for all six (forward 10 N at signal 120, reverse 1/√2 of it,
dead band below 25), chosen so that the attainable yaw torque is Table 10's
6 N·m. No thruster time constant is known.
"""


# ---------------------------------------------------------------------------
# fixtures/bad
# ---------------------------------------------------------------------------


def star_rows(rel: str, val: str, n: int) -> list[str]:
    y = converged(rel, float(val), n)
    return [java_double(v) for v in y]


def make_bad() -> list[tuple]:
    b = OUT_BAD
    hdr2 = quoted(["Iteration", "Drag Monitor: Drag Monitor (N)"])
    hdr3 = quoted(STAR_HEADERS["surge"])
    table = []   # (file, defect, line, what to do)

    write(b / "starccm-empty.csv", "", final_newline=False)
    table.append(("starccm-empty.csv", "0 bytes: no header, no data", "1",
                  "re-export the monitor; the file was never written"))

    write(b / "starccm-header-only.csv", hdr2 + "\n")
    table.append(("starccm-header-only.csv",
                  "STAR-CCM+ header line and newline, no data rows",
                  "end of file, line 2",
                  "run the case (or export after at least one iteration) and re-export"))

    n = 150
    y = star_rows("bad/non-numeric", "0.273", n)
    line = 57
    y[line - 2] = "0.27x3"
    rows = [hdr2] + [f"{k + 1},{y[k]}" for k in range(n)]
    assert rows[line - 1] == f"{line - 1},0.27x3"
    write(b / "starccm-non-numeric.csv", "\n".join(rows) + "\n")
    table.append(("starccm-non-numeric.csv",
                  f"drag value `0.27x3` (not a number) in iteration {line - 1}", str(line),
                  "fix or delete that row (file was edited by hand), or re-export"))

    write(b / "plain-one-speed.csv", "speed (m/s),surge (N)\n0.3,2.39\n")
    table.append(("plain-one-speed.csv",
                  "plain sweep table with a single speed: a two-coefficient fit is impossible",
                  "2", "add the other speeds of the sweep (at least two non-zero speeds)"))

    rows = ["speed (furlong/fortnight),surge (N)"]
    rows += [f"{sig10(Fraction(sp) / FURLONG_PER_FORTNIGHT)},{f}"
             for sp, f in zip(SPEEDS, STAR["surge"])]
    write(b / "plain-unknown-unit.csv", "\n".join(rows) + "\n")
    table.append(("plain-unknown-unit.csv",
                  "unknown speed unit `furlong/fortnight` in the header", "1",
                  "use a supported unit in the header (e.g. m/s or knot) or convert the column"))

    for fname, tok, line in (("starccm-nan.csv", "NaN", 40),
                             ("starccm-infinity.csv", "Infinity", 41)):
        y = star_rows("bad/" + fname, "0.273", n)
        y[line - 2] = tok
        rows = [hdr2] + [f"{k + 1},{y[k]}" for k in range(n)]
        assert rows[line - 1].endswith("," + tok)
        write(b / fname, "\n".join(rows) + "\n")
        table.append((fname, f"drag value `{tok}` in iteration {line - 1} (solver diverged "
                      "or report undefined)", str(line),
                      "check the run (divergence, empty report part); re-run or cut the history"))

    y = star_rows("bad/truncated", "0.273", n + 1)
    side = near_zero("bad/truncated#side", n + 1, scale=0.273)
    rows = [hdr3] + [f"{k + 1},{y[k]},{java_double(side[k])}" for k in range(n)]
    cut = f"{n + 1},{y[n][:4]}"
    assert cut == f"{n + 1},0.27"
    rows.append(cut)
    write(b / "starccm-truncated.csv", "\n".join(rows), final_newline=False)
    table.append(("starccm-truncated.csv",
                  f"last line `{cut}` has 2 of 3 fields, cut mid-number, no final newline "
                  "(export interrupted / disk full / partial copy)", str(n + 2),
                  "re-export or copy the file again; or delete the last line"))

    n_unc = 400
    dr = Draw("bad/unconverged")
    rel = shape(dr, n_unc)
    noise = ar_noise(dr, n_unc, 1e-4, early=rel)
    a_slow, tau = 0.32, 300.0
    r = rnd(math.exp(-1.0 / tau), 12)
    final = 2.39
    vals, s = [], a_slow
    for k in range(n_unc):
        # fast transient decays, but a strong slow drift is left
        vals.append(final * (1.0 + 0.02 * rel[k] + s + noise[k]))
        s *= r
    printed = [java_double(v) for v in vals]
    rows = [hdr2] + [f"{k + 1},{printed[k]}" for k in range(n_unc)]
    write(b / "starccm-unconverged.csv", "\n".join(rows) + "\n")
    st = window_stats([float(p) for p in printed])
    w = [float(p) for p in printed[-WINDOW:]]
    drop = (w[0] - w[-1]) / w[0]
    assert st["drift"] > 0.02 and st["flat"] > MAX_FLAT
    unconv_note = (f"drift {100 * st['drift']:.2f} % and range {100 * st['flat']:.2f} % of the "
                   f"mean over the last 100 iterations (first to last of the window: "
                   f"{100 * drop:.2f} % decrease)")
    table.append(("starccm-unconverged.csv",
                  f"{n_unc} iterations, drag still decreasing: {unconv_note}",
                  f"lines {n_unc + 2 - WINDOW}–{n_unc + 1} (the window; no single bad line)",
                  "run more iterations (or accept explicitly with a looser tolerance)"))

    rows = ["speed (m/s),surge (N)"]
    rows += [f"{sp},-{f}" for sp, f in zip(SPEEDS, STAR["surge"])]
    write(b / "plain-wrong-sign.csv", "\n".join(rows) + "\n")
    table.append(("plain-wrong-sign.csv",
                  "positive speeds with all forces negative (damping force on a moving body "
                  "exported without saying so): contradicts inflow/on-body convention",
                  "2 (first offending row; rows 2–6 all wrong)",
                  "if the file really holds the force on a moving body, say so in the sweep conventions or flip the sign of the column; never let the sign be guessed"))

    n_fl = 300
    y = converged("bad/fluent-no-units", 1.06, n_fl)
    rows = ['"drag-rfile"', '"Iteration" "drag"', '("Iteration" "drag")']
    rows += [f"{k + 1} {y[k]!r}" for k in range(n_fl)]
    write(b / "fluent-no-units.out", "\n".join(rows) + "\n")
    check_history("fluent-no-units", [repr(v) for v in y], "1.06")
    table.append(("fluent-no-units.out",
                  "valid Fluent steady report file (converged to 1.06 = STAR surge at 0.2 m/s); "
                  "column `drag` has no unit, as always in Fluent",
                  "3 (column list naming `drag`)",
                  "give the unit in the sweep/config, e.g. `units: {drag: N}`"))

    runs = [("0.1", "../ciscrea/starccm/surge/run_0.1ms.csv"),
            ("0.2", "does-not-exist.csv"),
            ("0.3", "../ciscrea/starccm/surge/run_0.3ms.csv"),
            ("0.4", "../ciscrea/starccm/surge/run_0.4ms.csv"),
            ("0.5", "../ciscrea/starccm/surge/run_0.5ms.csv")]
    text = sweep_yaml(
        comment="auvmodel sweep file: STAR-CCM+ surge runs, second run file missing",
        source="starccm", code="STAR-CCM+", dof="surge", column="Drag Monitor",
        column_comment=col_comment("Drag Monitor"), runs=runs)
    write(b / "sweep-missing-run.yaml", text)
    miss_line = text.split("\n").index("  - {speed: 0.2, file: does-not-exist.csv}") + 1
    table.append(("sweep-missing-run.yaml",
                  "second run names `does-not-exist.csv`, which does not exist "
                  "(paths are relative to the YAML file)", str(miss_line),
                  "fix the path or add the missing run file"))

    write(b / ".gitattributes", "# byte-exact fixtures\n* -text\n")
    write(b / "README.md", bad_readme(table))
    return table


def bad_readme(table: list[tuple]) -> str:
    rows = "\n".join(f"| `{f}` | {d} | {ln} | {todo} |" for f, d, ln, todo in table)
    return f"""# Malformed-input fixtures

One file per failure mode. Each must be refused (or, for `fluent-no-units.out`,
refused unless the unit is supplied) with an error that names the file and the
**1-based line** given below. Line numbers count physical lines of the file as
stored (header = line 1). Regenerate with `make fixtures`
(`python tools/make_fixtures.py`); do not edit by hand.

The 150-row STAR-CCM+ histories (`starccm-non-numeric.csv`, `-nan`,
`-infinity`, `-truncated`; surge 0.1 m/s, converging to 0.273 N) are otherwise
valid and converged, so the listed defect is the only one in each file. The
`0.27x3` row lies inside the last-100 window, the `NaN` and `Infinity` rows
before it: none of them may be skipped silently. `sweep-missing-run.yaml` points its valid runs at
`../ciscrea/starccm/surge/`.

| File | Defect | Expected error line | What the user should do |
|---|---|---|---|
{rows}
"""


# written by hand or by other generators: kept when this one rewrites its folders
KEEP = {OUT_CISCREA / "manifest.yaml", OUT_CISCREA / "published" / "starccm_table8_yaw.yaml",
        OUT_CISCREA / "pool", OUT_CISCREA / "thrusters"}


def _clear(folder) -> None:
    """Delete what this generator writes under ``folder``, keeping the files in KEEP."""
    if not folder.exists():
        return
    for p in sorted(folder.rglob("*"), reverse=True):
        if p in KEEP or any(k in p.parents for k in KEEP):
            continue
        if p.is_file():
            p.unlink()
        elif p.is_dir() and not any(p.iterdir()):
            p.rmdir()


def main() -> None:
    _clear(OUT_CISCREA)
    if OUT_BAD.exists():
        shutil.rmtree(OUT_BAD)          # every bad fixture is regenerated by `make fixtures`
    make_ciscrea()
    make_bad()
    n_files = sum(1 for d in (OUT_CISCREA, OUT_BAD) for p in d.rglob("*") if p.is_file())
    print(f"wrote {n_files} files under {OUT_CISCREA.relative_to(ROOT)} and "
          f"{OUT_BAD.relative_to(ROOT)}")


if __name__ == "__main__":
    main()
