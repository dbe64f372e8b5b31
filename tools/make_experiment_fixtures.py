#!/usr/bin/env python3
"""Write the experiment fixtures: fixtures/pool/ (bollard-thrust table and camera-timing
logs), fixtures/decay/ (free-decay rig files and marker tracks) and the experiment bad
inputs fixtures/bad/pool-*.csv, fixtures/bad/track-*.* with fixtures/bad/README_experiments.md.

Usage, from the repository root (after tools/make_fixtures.py, which empties fixtures/bad/)::

    python tools/make_experiment_fixtures.py

Every file is synthetic and byte-for-byte deterministic: the pool files are literal text,
the tracks are a closed-form damped pendulum rounded to fixed decimals (no random draws).
Only the standard library is used.
"""
from __future__ import annotations

import math
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
POOL = ROOT / "fixtures" / "pool"
DECAY = ROOT / "fixtures" / "decay"
BAD = ROOT / "fixtures" / "bad"

# --- pool: bollard thrust (shape of seed 000 Fig. 11, commands 30..120) -----------------------
COMMANDS = [30, 40, 50, 60, 70, 80, 90, 100, 110, 120]
THRUST = {   # column -> values at COMMANDS; reverse 65-83 % of forward
    "surge+ (N)": "0.20 0.65 1.30 2.05 2.90 3.80 4.75 5.70 6.60 7.40",
    "surge- (N)": "0.14 0.45 0.89 1.40 1.97 2.55 3.15 3.75 4.30 4.80",
    "sway+ (N)": "0.30 0.95 1.85 2.90 4.05 5.30 6.60 7.85 9.00 10.05",
    "sway- (N)": "0.22 0.70 1.35 2.10 2.95 3.85 4.80 5.70 6.55 7.30",
    "heave+ (N)": "0.35 1.10 2.15 3.35 4.70 6.10 7.55 8.95 10.30 11.50",
    "heave- (N)": "0.27 0.84 1.62 2.50 3.50 4.55 5.60 6.65 7.65 8.55",
    "yaw+ (N.m)": "0.06 0.19 0.37 0.58 0.81 1.06 1.32 1.57 1.81 2.03",
    "yaw- (N.m)": "0.05 0.15 0.29 0.45 0.63 0.83 1.03 1.23 1.42 1.59",
}


def thrust_table() -> str:
    rows = ["# Synthetic CISCREA-like bollard thrust table (shape of seed 000 Fig. 11)",
            "# thrust_deduction: 0.10",
            "command," + ",".join(THRUST)]
    cols = [v.split() for v in THRUST.values()]
    for i, c in enumerate(COMMANDS):
        rows.append(",".join([str(c)] + [col[i] for col in cols]))
    return "\n".join(rows) + "\n"


TIMING_RUNS = """\
# Synthetic pool runs, CISCREA-like (4 m x 4 m pool, marks 2.50 m apart)
run,dof,direction,command,thrust,fps,fps_true,frame_start,frame_end,distance,laps,frame_thrust_on,runup,notes
s1,surge,+1,80,,15,,45,123,2.50,,0,0.60,top camera
s2,surge,-1,80,,15,,60,170,2.50,,12,,"reverse, cable on the left"
s3,surge,+1,120,,25,24.98,00:00:03:10,00:00:07:15,2.50,,,0.80,underwater camera timecodes
w1,sway,+1,100,,15,,30,102,2.00,,,0.50,
y1,yaw,+1,,0.80,25,,100,350,,2,,,thrust given directly [N.m]
y2,yaw,-1,90,,25,,40,390,,2,,,
"""

TIMING_SECONDS = """\
run,dof,direction,thrust (N),t_start,t_end,distance (cm),notes
h1,heave,+1,4.70,2.40,8.65,150,stopwatch from the video player
h2,heave,-1,3.50,1.10,9.10,150,
"""

TIMING_EVENTS = """\
# auvmodel timing log v1
# video=run07.mp4 fps_nominal=25 fps_true=24.98 pool_length_m=2.50
# run=run07 dof=surge direction=+1 command=80
# run=run08 direction=-1 thrust_nm=0.63
run_id,event,frame,note
run07,thrust_on,40,
run07,start_line,112,
run07,end_line,243,
run08,start_line,00:00:10:00,yaw from the heading mark
run08,lap,00:00:16:05,lap 1
run08,lap,00:00:22:12,lap 2
"""

# --- bad pool logs: (file, text); the defect line is in README_experiments.md ----------------
HEAD = "run,dof,direction,command,fps,frame_start,frame_end,distance,notes\n"
BAD_POOL = {
    "pool-end-before-start.csv": HEAD + "s1,surge,+1,80,15,45,123,2.50,\n"
                                        "s2,surge,+1,80,15,170,60,2.50,frames swapped\n",
    "pool-fps-zero.csv": HEAD + "s1,surge,+1,80,15,45,123,2.50,\n"
                                "s2,surge,-1,80,15,60,170,2.50,\n"
                                "s3,sway,+1,100,0,30,102,2.00,fps not filled in\n",
    "pool-missing-distance.csv": HEAD + "s1,surge,+1,80,15,45,123,2.50,\n"
                                        "s2,surge,-1,80,15,60,170,,distance forgotten\n",
    "pool-unknown-dof.csv": HEAD + "s1,surge,+1,80,15,45,123,2.50,\n"
                                   "s2,surge,-1,80,15,60,170,2.50,\n"
                                   "s3,forward,+1,80,15,60,170,2.50,not a DOF name\n",
    "pool-command-outside.csv": HEAD + "s1,surge,+1,80,15,45,123,2.50,\n"
                                       "s2,surge,+1,130,15,40,95,2.50,above the table (max 120)\n",
    "pool-timecode-frame.csv": HEAD + "s1,surge,+1,80,25,00:00:03:10,00:00:07:25,2.50,FF 25 at "
                                      "25 fps\n",
}

# --- decay: a damped pendulum seen by Tracker ------------------------------------------------
L_MARK = 0.50            # m, pivot to marker
THETA0 = 0.20            # rad
PERIOD = 1.50            # s, damped period
ZETA = 0.04              # damping ratio
FPS = 30.0               # 1/s
N_ROWS = 91              # 3 s


def pendulum(k: int) -> tuple[float, float, float]:
    """(t [s], x [m], y [m], y up) of frame k; pivot at the origin."""
    t = k / FPS
    wd = 2.0 * math.pi / PERIOD
    wn = wd / math.sqrt(1.0 - ZETA ** 2)
    theta = THETA0 * math.exp(-ZETA * wn * t) * math.cos(wd * t)
    return t, L_MARK * math.sin(theta), -L_MARK * math.cos(theta)


def tracker_tab() -> str:
    rows = ["mass_A", "t\tx\ty"]
    for k in range(N_ROWS):
        t, x, y = pendulum(k)
        rows.append(f"{t:.4f}\t{x:.5f}\t{y:.5f}")
    return "\n".join(rows) + "\n"


def tracker_de() -> str:
    """Tracker 'unformatted' numbers on a German machine: semicolons, decimal commas, CRLF."""
    def de(v: float) -> str:
        return f"{v:.9E}".replace("E+0", "E").replace("E-0", "E-").replace("E+", "E") \
            .replace(".", ",")
    rows = ["mass_A", "frame;t;x;y"]
    for k in range(N_ROWS):
        t, x, y = pendulum(k)
        rows.append(";".join([str(k), de(t), de(x), de(y)]))
    return "\r\n".join(rows) + "\r\n"


def tracker_multi() -> str:
    rows = ["#multi:", "\tmass A\t\tcm B\t", "t\tx\ty\tx\ty"]
    for k in range(8):
        t, x, y = pendulum(k)
        b = "\t" if k == 3 else f"{x / 2:.5f}\t{y / 2:.5f}"       # mass B lost on row 4
        rows.append(f"{t:.4f}\t{x:.5f}\t{y:.5f}\t{b}")
    return "\n".join(rows) + "\n"


def yaw_plain() -> str:
    """A torsion-rig yaw test from above: a marker 200 px from the spin axis at (320, 240),
    image y down; frames 0..29, frame 12 not digitised."""
    rows = ["# y_up: false", "frame,x (px),y (px)"]
    for k in range(30):
        psi = 0.5 * math.exp(-0.3 * k / FPS) * math.cos(2.0 * math.pi * k / 24.0)
        if k == 12:
            rows.append(f"{k},NaN,NaN")
            continue
        rows.append(f"{k},{320 + 200 * math.cos(psi):.2f},{240 + 200 * math.sin(psi):.2f}")
    return "\n".join(rows) + "\n"


SETUP_SURGE = """\
auvmodel_decay_setup: 1
dof: surge
rig: pendulum
fluid: {rho: 998.2, name: fresh water 20 C}
frame_rate: 30.0              # [1/s]
track: {file: surge_tracker.txt, name: mass_A}
y_up: true
scale: {factor: 1.0}          # Tracker calibrated the track in metres
pivot: [0.0, 0.0]             # [m] Tracker origin put on the pivot
rod: {length: "500 mm", mass: 0.050, inertia: 0.00417, cg_from_pivot: 0.25}
model:
  mass: 1.600                 # [kg]
  inertia: 0.0012             # [kg m^2] about its CG
  displaced_volume: 5.5e-4    # [m^3]
  cg_from_pivot: 0.30         # [m]
  cb_from_pivot: 0.30         # [m]
tank: {length: 0.60, width: 0.40, depth: 0.50, clearances: {bottom: 0.10, wall: 0.08}}
notes: synthetic, see README.md
"""

SETUP_YAW = """\
auvmodel_decay_setup: 1
dof: yaw
rig: torsion
fluid: {rho: 1025.0}
frame_rate: 30.0
track: {file: yaw_track.csv}
scale: {points: [[120.0, 440.0], [520.0, 440.0]], distance: 0.40}   # [px], [m]
spring: {torsion_constant: 0.31}      # [N m/rad]
model: {mass: 0.600, inertia: 0.0035}
"""

POOL_README = """\
# Pool-test fixtures (synthetic)

**Synthetic data**, CISCREA-like: not measured. The shapes follow seed 000 (Yang et al.
2015, Fig. 11 bollard thrust vs input signal 30–120; pool 4 m × 4 m × 3.5 m; a 15 fps camera
on top and a 25 fps camera under water), the numbers are invented. Regenerate with
`python tools/make_experiment_fixtures.py`; do not edit by hand.

## `thrust_ciscrea.csv` — bollard-thrust table

Commands 30…120 (the thruster input, no unit); forces [N] for surge, sway and heave, torque
[N·m] for yaw, per direction (`+` and `-`); reverse thrust is 65–83 % of forward.
`# thrust_deduction: 0.10` (t, recorded as a bias: T_at_speed = 0.9 · T_bollard).
Table values at the commands used below: surge+ 80 → 3.80 N, surge- 80 → 2.55 N,
surge+ 120 → 7.40 N, sway+ 100 → 7.85 N, yaw- 90 → 1.03 N·m.

## `timing_runs.csv` — one run per row (frames), marks 2.50 m apart

Speed U = distance / ((frame_end − frame_start) / rate), rate = fps_true if given, else fps;
yaw rate r = 2π·laps / Δt. Hand-computed:

| run | DOF, dir | command / thrust | frames (Δf) | rate [1/s] | Δt [s] | U or r |
|---|---|---|---|---|---|---|
| s1 | surge +1 | 80 | 45 → 123 (78) | 15 | 5.2 | 0.480769 m/s |
| s2 | surge −1 | 80 | 60 → 170 (110) | 15 | 7.33333 | 0.340909 m/s |
| s3 | surge +1 | 120 | 00:00:03:10 → 00:00:07:15 = 85 → 190 (105) | 24.98 (fps 25) | 4.203363 | 0.594762 m/s |
| w1 | sway +1 | 100 | 30 → 102 (72), distance 2.00 m | 15 | 4.8 | 0.416667 m/s |
| y1 | yaw +1 | thrust 0.80 N·m | 100 → 350 (250), 2 laps | 25 | 10.0 | 1.256637 rad/s |
| y2 | yaw −1 | 90 | 40 → 390 (350), 2 laps | 25 | 14.0 | 0.897598 rad/s |

Frame quantisation: each crossing ±½ frame, σ_Δt = 1/(√6·fps): 0.0272 s at 15 fps,
0.0163 s at 25 fps. Line of each run: s1 3 … y2 8 (line 1 is a comment, line 2 the header).
s1 has frame_thrust_on 0 and runup 0.60 m; s2 frame_thrust_on 12; s3 runup 0.80 m.

## `timing_seconds.csv` — times in seconds, units in the header

`thrust (N)`, `distance (cm)`: h1 heave +1, 4.70 N, 2.40 → 8.65 s, 150 cm = 1.50 m →
U = 1.50 / 6.25 = 0.24 m/s; h2 heave −1, 3.50 N, 1.10 → 9.10 s → 0.1875 m/s.

## `timing_events.csv` — one event per row (cfd_exports.md §4.4)

Metadata lines: fps_nominal 25, fps_true 24.98, pool_length_m 2.50; run07 surge +1 command
80; run08 direction −1, thrust 0.63 N·m (its lap events make it a yaw run).
run07: thrust_on 40, start_line 112, end_line 243 → Δf 131, Δt = 131/24.98 = 5.244195 s,
U = 0.476718 m/s (first event line 6). run08: 00:00:10:00 = frame 250, laps at
00:00:16:05 = 405 and 00:00:22:12 = 562 → 2 laps, Δf 312, Δt 12.489992 s,
r = 4π / 12.489992 = 1.006115 rad/s (first event line 9).
"""

DECAY_README = f"""\
# Free-decay fixtures (synthetic)

**Synthetic data**: a closed-form damped pendulum, not a recording. Regenerate with
`python tools/make_experiment_fixtures.py`; do not edit by hand.

## Pendulum (`setup_surge.yaml`, `surge_tracker*.txt`, `multi_tracker.txt`)

Marker {L_MARK} m below the pivot (the Tracker origin), y up, metres (Tracker's calibrated
units, not written in the file). θ(t) = θ0·exp(−ζ·ωn·t)·cos(ωd·t), θ0 = {THETA0} rad,
T_d = {PERIOD} s (ωd = 4.18879 rad/s), ζ = {ZETA}, {FPS:g} fps, frames 0…{N_ROWS - 1}
(3 s, two periods). x = L·sin θ, y = −L·cos θ.

* frame 0: t = 0, x = 0.5·sin 0.2 = 0.09933 m, y = −0.5·cos 0.2 = −0.49003 m.
* frame 45 (t = 1.5 s, one period): θ = 0.2·exp(−0.04·4.19215·1.5) = 0.15552 rad
  (ωn = ωd/√(1−ζ²) = 4.19215 rad/s), x = 0.07745 m, y = −0.49397 m.

`surge_tracker.txt`: Tracker export, line 1 `mass_A`, line 2 `t⇥x⇥y`, 91 rows with 4–5
decimals (rows are frames 0…90). `surge_tracker_de.txt`: the same motion as Tracker's
"unformatted" numbers on a German machine (`;` delimiter, decimal comma, `E` exponents,
CRLF) with a `frame` column. `multi_tracker.txt`: a `#multi:` block, tracks "mass A"
(the pendulum) and "cm B" (half its coordinates), cm B lost on data row 4 (empty cells,
file line 7), 8 rows.

`setup_surge.yaml`: pendulum rig, fresh water ρ = 998.2 kg/m³, rod 500 mm (written with
its unit; the marker is at its end), 0.050 kg, 0.00417 kg·m² about the pivot; model
1.600 kg, 0.0012 kg·m² about its CG, 5.5e-4 m³, CG and CB 0.30 m below the pivot; tank
0.60 × 0.40 × 0.50 m. The rig and the motion agree: K = g(1.6·0.30 − 998.2·5.5e-4·0.30
+ 0.05·0.25) = 3.2146 N·m/rad, dry inertia I = 0.00417 + 0.0012 + 1.6·0.30² = 0.14937 kg·m²,
ωn² = 17.5741 (rad/s)², so I + m_a·l² = K/ωn² = 0.18292 with l = 0.30 m: **m_a ≈ 0.373 kg**
and linear damping b₁ = 2ζ√(K·(I + m_a l²))/l² ≈ **0.682 N·s/m** (b₂ = 0; the closed form is
the small-angle pendulum, so a fit of the full sin θ equation is within about 1 % of these).

## Torsion yaw (`setup_yaw.yaml`, `yaw_track.csv`)

A marker 200 px from the spin axis at (320, 240) px seen from above, image y down
(`# y_up: false`), ψ(k) = 0.5·exp(−0.3·k/30)·cos(2πk/24), frames 0…29, frame 12 not
digitised (NaN, line 15). Frame 0: x = 320 + 200·cos 0.5 = 495.52 px, y = 240 + 200·sin 0.5
= 335.89 px. Scale from two points 400 px apart that are 0.40 m apart: 0.001 m/px.
Torsion spring 0.31 N·m/rad, sea water ρ = 1025 kg/m³; model inertia 0.0035 kg·m². The
motion has ωd = 2π/0.8 s and σ = 0.3 /s, so ωn² = ωd² + σ² = 61.775 and I + m_a = 0.31/61.775
= 0.0050182: **m_a ≈ 0.00152 kg·m²**, linear damping 2σ(I + m_a) ≈ 0.00301 N·m·s/rad.
"""

BAD_README = """\
# Malformed experiment inputs

One file per failure mode of the experiment readers (`parsers/thrust.py`,
`parsers/timing.py`, `parsers/tracks.py`). Each is refused with an error naming the file
and the **1-based line** below (physical lines, header = line 1 unless a comment comes
first). Regenerate with `python tools/make_experiment_fixtures.py` (run it after
`tools/make_fixtures.py`, which empties this folder); do not edit by hand.

| File | Defect | Expected error line | What the user should do |
|---|---|---|---|
| `pool-end-before-start.csv` | run s2: frame_end 60 before frame_start 170 | 3 | swap or fix the frame numbers |
| `pool-fps-zero.csv` | run s3: fps 0 | 4 | write the camera's frame rate (> 0) |
| `pool-missing-distance.csv` | run s2: empty distance cell | 3 | give the distance between the marks [m] |
| `pool-unknown-dof.csv` | run s3: DOF `forward` | 4 | use surge, sway, heave, roll, pitch or yaw |
| `pool-command-outside.csv` | run s2: command 130, above `fixtures/pool/thrust_ciscrea.csv` (30–120); the log reads, the error comes from the thrust table's lookup and names the log's line | 3 | measure the thrust at that command or log the thrust directly |
| `pool-timecode-frame.csv` | run s1: timecode 00:00:07:25 has frame 25 at 25 fps (FF must be < fps) | 2 | fix the timecode |
| `track-too-few.csv` | plain frame,x,y track with 2 finite points (a third row is NaN) | 2 (the header; a comment is line 1) | digitise more frames |
| `track-only-nan.csv` | DLTdv xypts with one point, every cell NaN | 1 (the header) | digitise the point, or choose another |
"""

BAD_TRACKS = {
    "track-too-few.csv": "# y_up: true\nframe,x,y\n0,0.10,-0.49\n1,0.09,-0.49\n2,NaN,NaN\n",
    "track-only-nan.csv": "pt1_cam1_X,pt1_cam1_Y\n" + "NaN,NaN\n" * 5,
}


def write(path: Path, text: str) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_bytes(text.encode("utf-8"))


def main() -> None:
    files = {
        POOL / "thrust_ciscrea.csv": thrust_table(),
        POOL / "timing_runs.csv": TIMING_RUNS,
        POOL / "timing_seconds.csv": TIMING_SECONDS,
        POOL / "timing_events.csv": TIMING_EVENTS,
        POOL / "README.md": POOL_README,
        DECAY / "surge_tracker.txt": tracker_tab(),
        DECAY / "surge_tracker_de.txt": tracker_de(),
        DECAY / "multi_tracker.txt": tracker_multi(),
        DECAY / "yaw_track.csv": yaw_plain(),
        DECAY / "setup_surge.yaml": SETUP_SURGE,
        DECAY / "setup_yaw.yaml": SETUP_YAW,
        DECAY / "README.md": DECAY_README,
        BAD / "README_experiments.md": BAD_README,
    }
    files.update({BAD / name: text for name, text in BAD_POOL.items()})
    files.update({BAD / name: text for name, text in BAD_TRACKS.items()})
    for path, text in files.items():
        write(path, text)
    print(f"wrote {len(files)} files under fixtures/pool, fixtures/decay and fixtures/bad")


if __name__ == "__main__":
    main()
