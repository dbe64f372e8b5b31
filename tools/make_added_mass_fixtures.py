#!/usr/bin/env python3
"""Write the added-mass fixtures: fixtures/wamit/, fixtures/mcc/, the added-mass bad inputs
fixtures/bad/{wamit,mcc}-* and fixtures/bad/README_added_mass.md.

Usage, from the repository root::

    python tools/make_added_mass_fixtures.py

Deterministic (no random numbers), standard library only, and independent of the parsers
it feeds: the WAMIT layout and the scaling A = rho L^k Abar are written out here again so
that a round trip through the reader is a real check.  Only the files named below are
rewritten; fixtures/bad/README.md and the CFD fixtures are left alone.

Numbers: seed 000 (Yang et al. 2015, CISCREA) eq. 12 (WAMIT, MA1) and eq. 13 (MCC, MA2);
seed 002 (Eng, Chin, Lau, RRC ROV) eq. 11.
"""
from __future__ import annotations

from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
WAMIT, MCC, BAD = (ROOT / "fixtures" / d for d in ("wamit", "mcc", "bad"))

RHO = 1025.0          # kg/m^3, stated for the fixture (seed 000 gives none for WAMIT)
ULEN = 0.5            # m, a length scale != 1 so that the L^k factors are exercised
T = (1, -1, -1, 1, -1, -1)     # Fossen <-> WAMIT axes, A_fossen = T A_wamit T

# seed 000 eq. 12 (WAMIT, MA1) and eq. 13 (MCC, MA2), strings as printed [kg, kg m, kg m^2]
MA1 = ["11.985 -0.091 -0.105 0.039 0.308 0.012", "0.149 20.261 -0.147 0.085 -0.013 -0.758",
       "0.111 -0.129 67.141 -0.033 2.530 0.064", "0.122 0.319 -0.056 0.385 0.003 -0.011",
       "0.407 -0.001 2.543 -0.002 0.791 0.002", "-0.003 -0.758 0.064 -0.003 0.004 0.138"]
MA2 = ["11.8 4.08 9.41 0.326 0.349 -0.267", "4.53 17.9 -10.3 0.492 -0.913 0.233",
       "8.6 -12.3 52.7 -2.88 -7.94 1.49", "0.256 0.676 -2.74 0.91 0.573 0.0087",
       "-0.067 -0.628 -9.17 0.655 1.54 0.04", "-0.184 0.162 1.29 -0.0289 -0.0252 0.0854"]
# seed 002 eq. 11: M_A = -[this matrix]; the file holds the derivatives, its negative
RRC = ["21.1403 0 0.0619 0 -0.5748 0", "0 51.7012 0 -2.0928 0 -0.3767",
       "0.0917 0 92.4510 0 0.5871 0", "0 -2.0090 0 3.6191 0 0.0235",
       "-0.5237 0 0.5594 0 2.6427 0", "0 -0.3783 0 0.0275 0 2.3033"]
DOF = ("surge", "sway", "heave", "roll", "pitch", "yaw")


def k(i: int, j: int) -> int:
    """WAMIT's exponent of L: 3 / 4 / 5 (WAMIT manual Ch. 3), 0-based modes."""
    return 3 + (i % 6 >= 3) + (j % 6 >= 3)


def matrix(rows: list[str]) -> list[list[str]]:
    return [r.split() for r in rows]


def write(path: Path, lines: list[str], eol: str = "\n") -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_bytes((eol.join(lines) + eol).encode("utf-8"))


def row1(per: float, i: int, j: int, a: float, b: float | None = None, w: int = 14,
         d: int = 6) -> str:
    s = f"{per:14.6E}{i:6d}{j:6d}{a:{w}.{d}E}"
    return s + (f"{b:{w}.{d}E}" if b is not None else "")


def abar_wamit() -> list[list[float]]:
    """MA1 in WAMIT axes (T A T, T = T^-1), divided by rho L^k."""
    m = matrix(MA1)
    return [[T[i] * T[j] * float(m[i][j]) / (RHO * ULEN ** k(i, j)) for j in range(6)]
            for i in range(6)]


def out_file(name: str, tables: list[list[list[float]]], density: bool) -> list[str]:
    """A minimal WAMIT-style .out: the marker lines the readers use (wamit.md §2.4)."""
    depth = " Water depth:        infinite" + ("       Water density:     1025.00000"
                                               if density else "")
    lines = [" " + "-" * 71, "", "                        WAMIT  Version 7.2 (synthetic test "
             "summary, not WAMIT output)", "", " " + "-" * 71, "",
             " Low-order panel method  (ILOWHI=0)", "",
             " Input from Geometric Data File:         ciscrea.gdf", "",
             f" Gravity:     9.80665                Length scale:        {ULEN:.5f}", depth,
             "", " Symmetries: none", "",
             " XBODY =    0.0000 YBODY =    0.0000 ZBODY =    0.0000 PHIBODY =   0.0", ""]
    for title, a in zip(("Wave period = infinite                  Wavenumber = zero",
                         "Wave period = zero                      Wavenumber = infinite"),
                        tables):
        lines += [" " + "*" * 72, "", " " + title, " " + "-" * 72, "", "",
                  "    ADDED-MASS COEFFICIENTS", "     I     J         A(I,J)", ""]
        lines += [f"{i + 1:6d}{j + 1:6d}{a[i][j]:15.6E}" for i in range(6) for j in range(6)]
        lines += ["", ""]
    return lines + [f" {name}: end of the synthetic summary"]


def make_wamit() -> dict:
    a = abar_wamit()
    header = " WAMIT-style numeric output -- ciscrea_ma1.1 -- seed 000 eq. 12 in WAMIT axes"
    lines = [header]
    for per in (-1.0, 0.0):          # a deeply submerged body: A(0) = A(inf)
        lines += [row1(per, i + 1, j + 1, a[i][j], w=22, d=14) for i in range(6)
                  for j in range(6)]
    write(WAMIT / "ciscrea_ma1.1", lines, eol="\r\n")
    write(WAMIT / "ciscrea_ma1.out", out_file("ciscrea_ma1.out", [a, a], True))
    write(WAMIT / ".gitattributes", ["# byte-exact fixtures (CRLF kept)", "* -text"])
    return {"abar": a}


def small_1(omit: tuple = (), extra: tuple = (), period_b: bool = True,
            limits: tuple = (-1.0, 0.0), n: int = 6) -> list[str]:
    """A small diagonal .1 (limits + one 2 s period); the defect comes from the caller."""
    diag = [9.354146e-02, 1.581346e-01, 5.240273e-01, 1.201951e-02, 2.469463e-02,
            4.308293e-03]
    lines = []
    for per in limits + (2.0,):
        for i in range(n):
            if (per, i + 1) in omit:
                continue
            b = 1.0e-3 * diag[i % 6] if per > 0 else None
            lines.append(row1(per, i + 1, i + 1, diag[i % 6], b))
    return lines


def bad_file(table, name, lines, defect, line, todo, eol="\n"):
    write(BAD / name, lines, eol)
    table.append((name, defect, line, todo))


def make_bad() -> list[tuple]:
    t: list[tuple] = []
    lines = small_1()
    cut = lines.index(row1(2.0, 3, 3, 5.240273e-01, 5.240273e-04))
    lines[cut] = row1(2.0, 3, 3, 5.240273e-01)
    bad_file(t, "wamit-wrong-columns.1", lines, "row `2.0 3 3 A` of the 2 s block has 4 "
             "fields (B missing); a period row has 5", cut + 1, "repair the row or re-export")
    lines = small_1()
    lines.insert(8, row1(0.0, 0, 3, 1.0e-3))
    bad_file(t, "wamit-zero-index.1", lines, "a row with I = 0 (modes are 1 … 6N)", 9,
             "repair the row")
    lines = small_1()
    lines.insert(3, row1(-1.0, 7, 1, 1.0e-3))
    bad_file(t, "wamit-beyond-bodies.1", lines, "I = 7 in a file read with `bodies=1` "
             "(modes 1 … 6); without the option the file reads as 2 bodies and body 2 has "
             "no diagonal", 4, "check the bodies option / the .out, or repair the row")
    lines = small_1(limits=(0.0,))[:6]
    lines.insert(1, row1(0.0, 1, 7, 2.0e-3))
    lines.append(row1(0.0, 7, 1, 2.0e-3))
    bad_file(t, "wamit-body-without-diagonal.1", lines, "two bodies (I, J up to 12) but "
             "body 2 has no diagonal entry: A(7,7) missing from the PER = 0 block, which "
             "ends at the (7,1) row", len(lines), "check IMODE in the POT file or repair")
    lines = small_1(limits=(-1.0,))
    bad_file(t, "wamit-missing-limit.1", lines, "no PER = 0 (infinite-frequency) block, "
             "read with `require=\"both\"` (the error names the last data line)", len(lines),
             "add PER = 0 to the POT list and re-run WAMIT")
    bad_file(t, "wamit-no-rho.1", small_1(), "a valid file read without rho: WAMIT files "
             "are nondimensional; refused with no line (the file has none to blame)",
             "— (path only)", "give rho=… [kg/m^3] or out=RUN.out that prints it")
    out = out_file("wamit-no-density.out", [abar_wamit()] * 2, False)
    depth = next(n for n, s in enumerate(out, 1) if "Water depth" in s)
    bad_file(t, "wamit-no-density.out", out, "a .out without 'Water density' (v7 style), "
             "given as out= for `wamit-no-rho.1`: the error names the 'Water depth' line",
             depth, "give rho=… [kg/m^3]")
    lines = small_1()
    lines[4] = lines[4][:26] + "           NaN"
    bad_file(t, "wamit-nan.1", lines, "A = NaN at the (5,5) limit row", 5,
             "re-run WAMIT (the solve failed) or delete the block")
    bad_file(t, "wamit-higher-order.gdf", [
        "Semisub-like higher-order geometry (patches from a subroutine)",
        "1.0 9.80665 ULEN GRAV", "1 1 ISX ISY", "6 -10 NPATCH IGDEF", "115.0 80.0 21.0"],
        "line 4 holds `NPATCH IGDEF` (two integers): higher order, refused", 4,
        "export low-order panels (ILOWHI=0)")
    block = ["  ".join(f"{float(x):9.4f}" for x in r.split()) for r in MA2]
    bad_file(t, "mcc-no-units.txt", ["# CISCREA added mass from MCC (seed 000 eq. 13)"] +
             block, "a 6x6 block that states no units, read without `units`", 2,
             "add `# kg / kg.m / kg.m^2` or give units='si'")
    nan = ["# kg / kg.m / kg.m^2"] + block
    nan[4] = nan[4].replace(block[3].split()[2], "nan", 1)
    bad_file(t, "mcc-nan.txt", nan, "entry (4,3) is `nan`", 5, "repair it or re-run MCC")
    bad_file(t, "mcc-non-square.txt", ["# kg / kg.m / kg.m^2"] + block[:5],
             "5 rows of 6 values (the yaw row was not pasted)", 6,
             "paste the whole 6x6 matrix")
    neg = ["# RRC ROV added mass, derivative form (seed 002 eq. 11), kg / kg.m / kg.m^2"]
    neg += ["  ".join(f"{-float(x) + 0.0:9.4f}" for x in r.split()) for r in RRC]
    bad_file(t, "mcc-wrong-sign.txt", neg, "derivative-form values (X_udot = -21.14) read "
             "without `negative`: negative diagonal", 2, "pass negative=True")
    return t


def bad_readme(table) -> list[str]:
    rows = [f"| `{f}` | {d} | {ln} | {todo} |" for f, d, ln, todo in table]
    return ["# Malformed added-mass inputs (WAMIT and MCC)", "",
            "One file per failure mode of the added-mass readers (`parsers/wamit.py`,",
            "`parsers/mcc.py`). Each is refused with the error type of",
            "`tests/test_parsers_wamit.py` / `tests/test_parsers_mcc.py`, naming the file and",
            "the **1-based line** below (physical lines as stored). Written by",
            "`python tools/make_added_mass_fixtures.py`; do not edit by hand.",
            "`tools/make_fixtures.py` deletes this folder: run both scripts.", "",
            "| File | Defect | Expected error line | What the user should do |",
            "|---|---|---|---|"] + rows


def make_mcc() -> None:
    cols = "        " + "".join(f"{d:>10s}" for d in DOF)
    block = [f"{d:8s}" + "".join(f"{x:>10s}" for x in r.split()) for d, r in zip(DOF, MA2)]
    write(MCC / "ciscrea_ma2_block.txt", [
        "# CISCREA added-mass matrix MA2 computed by MCC (seed 000, eq. 13)",
        "# units: kg / kg.m / kg.m^2", "", cols] + block)
    lst = ["! CISCREA MA2 (seed 000 eq. 13) as an I J value list",
           "! Mass : kg, Inertia : kg · m2", "   I   J        value"]
    for i, r in enumerate(matrix(MA2)):
        for j, x in enumerate(r):
            mant = f"{float(x):.6E}".replace("E", "D")
            lst.append(f"{i + 1:4d}{j + 1:4d}  {mant}")
    write(MCC / "ciscrea_ma2_list.txt", lst)
    rrc = ["% RRC ROV added mass, hydrodynamic-derivative form (X_udot < 0),",
           "% seed 002 eq. 11, M_A = -[...]; units [kg, kg m, kg m^2]"]
    rrc += [";".join(f"{-float(x) + 0.0:.4f}".replace(".", ",") for x in r.split())
            for r in RRC]
    write(MCC / "rrc_rov_eq11.txt", rrc, eol="\r\n")
    write(MCC / ".gitattributes", ["# byte-exact fixtures (CRLF kept)", "* -text"])


def main() -> None:
    info = make_wamit()
    make_mcc()
    table = make_bad()
    write(BAD / "README_added_mass.md", bad_readme(table))
    a = info["abar"]
    print("Abar (WAMIT axes) diagonal:", " ".join(f"{a[i][i]:.15g}" for i in range(6)))
    print(f"wrote fixtures/wamit, fixtures/mcc and {len(table)} bad fixtures")


if __name__ == "__main__":
    main()
