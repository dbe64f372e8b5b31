"""Write the synthetic CISCREA pool log and thrust table (deterministic).

seed 000 publishes no raw pool data, only its experiment fits (Table 9).  This log is built to
give them: for each DOF and direction, five thruster commands whose bollard thrusts are on the
table, and crossing times at the steady speed the published fit gives for that thrust
(D_L·v + D_Q·v² = T), written in seconds to 6 decimals so that the refit reproduces the fit.
"""
from __future__ import annotations

import math
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
OUT = ROOT / "fixtures" / "ciscrea" / "pool"
# seed 000 Table 9, experiment column: (linear, quadratic) per DOF and direction
FITS = {("surge", 1): (10.75, 21.4), ("sway", 1): (9.775, 61.39), ("heave", 1): (0.0, 83.42),
        ("yaw", -1): (0.0321, 0.3513), ("yaw", 1): (0.1081, 0.3338)}
COMMANDS = (40, 60, 80, 100, 120)
THRUST = {"surge": (0.9, 1.9, 3.3, 5.0, 7.0), "sway": (1.2, 2.6, 4.4, 6.6, 9.2),
          "heave": (1.0, 2.3, 4.0, 6.1, 8.6), "yaw": (0.12, 0.3, 0.55, 0.85, 1.2)}
DISTANCE = {"surge": 2.5, "sway": 2.5, "heave": 2.0, "yaw": 2 * math.pi}


def steady(lin, quad, t):
    return t / lin if quad == 0 else (-lin + math.sqrt(lin * lin + 4 * quad * t)) / (2 * quad)


def main() -> int:
    OUT.mkdir(parents=True, exist_ok=True)
    cols = ["command"] + [f"{d}{'+' if s > 0 else '-'} ({'N.m' if d == 'yaw' else 'N'})"
                          for d in THRUST for s in (1, -1)]
    rows = ["# Synthetic CISCREA bollard thrust (shape of seed 000 Fig. 11); reverse = forward",
            ",".join(cols)]
    for k, c in enumerate(COMMANDS):
        rows.append(",".join([str(c)] + [f"{THRUST[d][k]:g}" for d in THRUST for _ in (1, -1)]))
    (OUT / "ciscrea_thrust.csv").write_text("\n".join(rows) + "\n")
    log = ["# Synthetic CISCREA pool runs built to give seed 000 Table 9's experiment fits",
           "run,dof,direction,command,t_start (s),t_end (s),distance,notes"]
    n = 0
    for (dof, direction), (lin, quad) in FITS.items():
        for k, c in enumerate(COMMANDS):
            v = steady(lin, quad, THRUST[dof][k])
            t0 = 2.0 + 0.5 * k
            dist = DISTANCE[dof]
            log.append(f"p{n:02d},{dof},{direction:+d},{c},{t0:.6f},{t0 + dist / v:.6f},"
                       f"{dist:.6f},synthetic")
            n += 1
    (OUT / "ciscrea_pool_runs.csv").write_text("\n".join(log) + "\n")
    (OUT / "README.md").write_text(
        "# CISCREA pool runs (synthetic)\n\nseed 000 publishes no raw pool data, only its "
        "experiment fits (Table 9). `ciscrea_pool_runs.csv` is built to give them: five "
        "commands per DOF and direction, bollard thrust from `ciscrea_thrust.csv` (invented "
        "numbers of the shape of Fig. 11), and crossing times in seconds at the steady speed "
        "the published fit gives for that thrust (D_L·v + D_Q·v² = T), to 6 decimals. Refitting "
        "gives back surge 21.4 v² + 10.75 v, sway 61.39 v² + 9.775 v, heave 83.42 v², yaw left "
        "0.3513 r² + 0.0321 r and right 0.3338 r² + 0.1081 r. Distances: 2.5 m (surge, sway), "
        "2.0 m (heave), one lap = 2π rad (yaw). Regenerate with `python "
        "tools/make_ciscrea_pool.py` (`make fixtures`).\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
