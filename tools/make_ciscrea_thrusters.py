"""Write the CISCREA thruster layout and propeller bollard table (deterministic).

seed 000 gives the propulsion only in words and one figure: "2 vertical and 4 horizontal
propellers" (Table 1), the bollard thrust of groups of them against an input signal of
30–120 (Fig. 11, no numbers to read off), a yaw torque input of 0–6 N·m (Table 10) and
speeds of 2 knots in surge and 1 knot in sway and heave (Table 1).  The layout and the table
here are assumptions of that shape, stated in the README this script writes.
"""
from __future__ import annotations

import math
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
OUT = ROOT / "fixtures" / "ciscrea" / "thrusters"
COMMANDS = tuple(range(30, 121, 10))
DEAD_BAND = 25.0
FORWARD_MAX = 10.0                       # [N] at command 120
REVERSE_RATIO = 1.0 / math.sqrt(2.0)     # reverse / forward: gives Table 10's 6 N·m of yaw
A, B, Y_V = 0.15, 0.15, 0.16             # [m] horizontal corners, vertical half-spacing


def forward(c: float) -> float:
    return FORWARD_MAX * ((c - DEAD_BAND) / (COMMANDS[-1] - DEAD_BAND)) ** 2


def main() -> int:
    OUT.mkdir(parents=True, exist_ok=True)
    rows = ["# Synthetic CISCREA propeller bollard thrust (shape of seed 000 Fig. 11, see "
            "README.md)", "# propeller: any of the six (identical)",
            f"# dead_band: {DEAD_BAND:g}", "command (signal),forward (N),reverse (N)"]
    rows += [f"{c},{forward(c):.4f},{forward(c) * REVERSE_RATIO:.4f}" for c in COMMANDS]
    (OUT / "propeller_bollard.csv").write_text("\n".join(rows) + "\n")
    h = [("H1", A, B, "1, -1, 0"), ("H2", A, -B, "1, 1, 0"), ("H3", -A, B, "1, 1, 0"),
         ("H4", -A, -B, "1, -1, 0")]
    lines = ["# CISCREA thrusters (seed 000 Table 1: 2 vertical and 4 horizontal propellers);",
             "# positions and directions assumed, see README.md.  Fossen axes about the CG.",
             "auvmodel_thrusters: 1", "vehicle: CISCREA", "defaults:",
             "  bollard: propeller_bollard.csv", "thrusters:"]
    lines += [f"  - {{name: {n}, position: [{x}, {y}, 0.0], direction: [{d}]}}"
              for n, x, y, d in h]
    lines += [f"  - {{name: V1, position: [0.0, {-Y_V}, 0.0], azimuth_deg: 0, "
              "elevation_deg: 90}       # port, pushes down",
              f"  - {{name: V2, position: [0.0, {Y_V}, 0.0], azimuth_deg: 0, "
              "elevation_deg: 90}       # starboard"]
    (OUT / "layout.yaml").write_text("\n".join(lines) + "\n")
    lever = (A + B) / math.sqrt(2.0)
    r_max = round(forward(COMMANDS[-1]) * REVERSE_RATIO, 4)
    (OUT / "README.md").write_text(f"""# CISCREA thrusters (assumed)

seed 000 says "2 vertical and 4 horizontal propellers" (Table 1), shows the bollard thrust of
groups of them against an input signal of 30 to 120 (Fig. 11, no readable numbers), bounds
the yaw torque input at 6 N·m (Table 10) and gives the speeds 2 knots surge, 1 knot sway and
heave (Table 1).  Everything below is assumed to that shape; nothing is measured.

* `layout.yaml` — Fossen axes about the CG (the manifest's reference point), all six in the
  CG's horizontal plane (z = 0).  Horizontal H1–H4 at the corners (±{A}, ±{B}) m, vectored
  at ±45°: H1 (front, starboard) and H4 (rear, port) push along (1, −1, 0)/√2, H2 (front,
  port) and H3 (rear, starboard) along (1, 1, 0)/√2, so all four push forward on a positive
  command.  Vertical V1 (port) and V2 (starboard) at (0, ∓{Y_V}, 0) m push down (+z).  Yaw
  lever of each horizontal one (a + b)/√2 = {lever:.6f} m; the verticals give heave and roll;
  nothing gives pitch: T has rank 5 (surge, sway, heave, roll, yaw).
* `propeller_bollard.csv` — one propeller (all six identical): forward thrust
  {FORWARD_MAX:g}·((c − {DEAD_BAND:g})/95)² N at command c (the Fig. 11 input signal),
  measured at 30, 40, …, 120, dead band below {DEAD_BAND:g}; reverse = forward/√2, which
  makes the attainable yaw torque 4·(a + b)/√2·R_max = 4 × {lever:.6f} × {r_max} =
  {4 * lever * r_max:.4f} N·m, Table 10's 6 N·m.  No time constant is known (none given).
* What follows (rounded): attainable surge +28.28/−20.00 N, sway ±20.00 N, heave
  +20.00/−14.14 N, roll ±2.263 N·m, yaw ±6.000 N·m; with the spec's nominal damping the
  steady speeds are about 0.96 m/s surge (1.9 knots; Table 1: 2 knots), 0.55 m/s sway and
  0.50 m/s heave (1.1 and 0.97 knots; Table 1: 1 knot), 4.86 rad/s yaw (Table 10's range:
  4 rad/s).

Regenerate with `python tools/make_ciscrea_thrusters.py` (`make fixtures`).
""")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
