#!/usr/bin/env python3
"""MoorDyn cross-check of stratotether's lumped-mass tether dynamics.

A configuration both codes can model: one fluid of uniform density (air at sea level, 1.225 kg/m³),
a uniform horizontal current, a 1 km 12 mm DM20 cable anchored at the ground, and a buoyant end
body (a 2,000 m³ superpressure balloon, 300 kg of envelope and 340 kg of helium) on its top end. The
system starts at rest on its static solution in still air; at t = 0 the current steps to 10 m/s
and the tensions at both ends and the body's position are recorded for 120 s. MoorDyn (the PyPI
`moordyn` package, MoorDyn v2's C++ core) computes the same transient from its own input file; its
result is committed as tests/data/moordyn/balloon_step.csv, which tests/it/dynamics.rs
(`moordyn_current_step_tension_agrees`) compares with stratotether's. The parameters are written
into the CSV's `# param:` lines and the test builds stratotether's model from them.

Mapping (stratotether → MoorDyn):
  tether: d, λ, EA, C_n                → LineType Diam, Mass/m, EA, Cd (normal); Ca = CdAx = CaAx = 0
      Mass/m is λ + ρ·π·d²/4 so that the cable's weight in the fluid equals stratotether's (which
      neglects the cable's own buoyancy and added mass: 0.15 % of λ here, stated in docs/model.md).
  internal damping BA = ζ·l·√(2·EA·λ), ζ = 0.5, l = L/N     → BA (N·s) of the line type
  balloon: V, m = envelope + helium     → Free point: Volume V, Mass m (buoyancy ρ·V·g − m·g)
  balloon drag ½·ρ·C_bd·V^(2/3)·|w−v|·(w−v)               → CdA = C_bd·V^(2/3)
  balloon added mass C_a·ρ·V, C_a = 0.5 → point Ca = 0.5
  current: WaveKin 1 (kinematics through the API), u = 10 m/s, ∂u/∂t = 0 at every node.
Where the models differ (and why the test's tolerance is not tighter):
  - MoorDyn applies drag and added mass at the nodes with the mean tangent of the two segments;
    stratotether applies drag at segment midpoints and has no cable added mass.
  - MoorDyn's points have no fluid-inertia (Froude–Krylov) force (its Point.cpp marks it TODO);
    stratotether's balloons do, (1 + C_a)·ρ·V·∂w/∂t. The check uses a field with ∂w/∂t = 0 (a step
    that is not an acceleration of the fluid), so that term is switched off on our side.
  - Time schemes: MoorDyn RK2 at dtM = 0.5 ms; stratotether symplectic Euler at its Courant step
    (1.6 ms on these 25 m segments).

Setup (nothing to install system-wide; a venv under /tmp):
  python3 -m venv /tmp/moordyn-venv && /tmp/moordyn-venv/bin/pip install moordyn==2.7.2 numpy
  /tmp/moordyn-venv/bin/python tools/moordyn_crosscheck.py            # writes the CSV
  /tmp/moordyn-venv/bin/python tools/moordyn_crosscheck.py --check    # exit 1 if it would change
then `cargo test --release --test it moordyn` compares stratotether with it.
"""

import math
import os
import sys
import tempfile
from pathlib import Path

import moordyn

ROOT = Path(__file__).resolve().parent.parent
OUT = ROOT / "tests" / "data" / "moordyn" / "balloon_step.csv"

G = 9.80665
RHO = 1.225  # kg/m³, uniform
TEMPERATURE_K = 288.15
PRESSURE_PA = 101325.0
DIAMETER_M = 0.012
LAMBDA_KG_M = 0.090  # DM20 12 mm, 90 g/m
EA_N = 60e9 * LAMBDA_KG_M / 970.0  # stratotether's default: 60 GPa braid over the fibre section
CN = 1.17
LENGTH_M = 1000.0
SEGMENTS = 40
ZETA = 0.5
VOLUME_M3 = 2000.0
ENVELOPE_KG = 300.0
HELIUM_KG = 340.0
CBD = 0.53
CA = 0.5
CURRENT_M_S = 10.0
DURATION_S = 120.0
EVERY_S = 0.5
DEPTH_M = 3000.0  # the anchor's depth below MoorDyn's still-water level (no surface effects on points)
DT_M = 0.0005


def params():
    seg = LENGTH_M / SEGMENTS
    return {
        "density_kg_m3": RHO,
        "temperature_k": TEMPERATURE_K,
        "pressure_pa": PRESSURE_PA,
        "diameter_m": DIAMETER_M,
        "linear_density_kg_m": LAMBDA_KG_M,
        "axial_stiffness_n": EA_N,
        "normal_drag_coefficient": CN,
        "tether_length_m": LENGTH_M,
        "segments": SEGMENTS,
        "damping_ratio": ZETA,
        "internal_damping_n_s": ZETA * seg * math.sqrt(2.0 * EA_N * LAMBDA_KG_M),
        "volume_m3": VOLUME_M3,
        "envelope_mass_kg": ENVELOPE_KG,
        "helium_mass_kg": HELIUM_KG,
        "drag_coefficient": CBD,
        "added_mass_coefficient": CA,
        "current_m_s": CURRENT_M_S,
        "duration_s": DURATION_S,
        "every_s": EVERY_S,
        "moordyn_dt_s": DT_M,
    }


def input_file(p, height_m):
    mass_per_m = LAMBDA_KG_M + RHO * math.pi * DIAMETER_M**2 / 4.0
    cda = CBD * VOLUME_M3 ** (2.0 / 3.0)
    return f"""--------------------- MoorDyn Input File ------------------------------------
stratotether cross-check: a buoyant body on a cable anchored at the ground, uniform current step
----------------------- LINE TYPES ------------------------------------------
TypeName   Diam    Mass/m     EA         BA/-zeta    EI         Cd     Ca     CdAx    CaAx
(name)     (m)     (kg/m)     (N)        (N-s/-)     (N-m^2)    (-)    (-)    (-)     (-)
cable      {DIAMETER_M}  {mass_per_m:.9f}  {EA_N:.6e}  {p['internal_damping_n_s']:.6e}  0  {CN}  0.0  0.0  0.0
---------------------- POINT PROPERTIES --------------------------------
ID    Type      X       Y       Z       Mass   Volume  CdA    Ca
(#)   (-)       (m)     (m)     (m)     (kg)   (m^3)   (m^2)  (-)
1     Fixed     0       0       {-DEPTH_M}    0      0       0      0
2     Free      0       0       {-DEPTH_M + height_m:.6f}  {ENVELOPE_KG + HELIUM_KG}  {VOLUME_M3}  {cda:.6f}  {CA}
---------------------- LINES ----------------------------------------
ID   LineType   AttachA  AttachB  UnstrLen  NumSegs  LineOutputs
(#)   (name)     (#)      (#)       (m)       (-)     (-)
1     cable      1        2         {LENGTH_M}    {SEGMENTS}      -
---------------------- OPTIONS -----------------------------------------
0             writeLog      no log file
{DT_M}        dtM           time step (s)
RK2           tScheme       time scheme
{RHO}         WtrDnsty      fluid density (kg/m^3)
{DEPTH_M}     WtrDpth       depth of the anchor (m)
{G}           g             gravity (m/s^2)
1.0           dtIC          IC convergence interval (s)
600.0         TmaxIC        max time for IC generation (s)
1e-6          threshIC      IC convergence threshold (-)
1             WaveKin       kinematics through the API
------------------------- need this line --------------------------------------
"""


def static_height_m():
    """Height of the body over the anchor at rest in still fluid: T(s) = T₀ − w·s from the top with
    T₀ the body's net lift, stretched length ∫(1 + T/EA) ds."""
    w = LAMBDA_KG_M * G
    t0 = (RHO * VOLUME_M3 - ENVELOPE_KG - HELIUM_KG) * G
    return LENGTH_M + (t0 * LENGTH_M - 0.5 * w * LENGTH_M**2) / EA_N


def run():
    p = params()
    with tempfile.TemporaryDirectory() as folder:
        path = os.path.join(folder, "balloon.txt")
        with open(path, "w") as f:
            f.write(input_file(p, static_height_m()))
        system = moordyn.Create(path)
        moordyn.ExternalWaveKinInit(system)
        coords = moordyn.ExternalWaveKinGetCoordinates(system)
        zero = [[0.0, 0.0, 0.0] for _ in coords]
        moordyn.ExternalWaveKinSet(system, zero, zero, 0.0)
        moordyn.Init(system, [], [])
        line = moordyn.GetLine(system, 1)
        body = moordyn.GetPoint(system, 2)
        rows = []
        t = 0.0

        def record(t):
            pos = moordyn.GetPointPos(body)
            top = moordyn.GetLineNodeTen(line, SEGMENTS)
            bottom = moordyn.GetLineNodeTen(line, 0)
            rows.append((t, math.hypot(*top), math.hypot(*bottom), pos[0], pos[2] + DEPTH_M))

        record(t)
        current = [[CURRENT_M_S, 0.0, 0.0] for _ in coords]
        steps = round(DURATION_S / EVERY_S)
        for k in range(steps):
            moordyn.ExternalWaveKinSet(system, current, zero, t)
            moordyn.Step(system, [], [], t, EVERY_S)
            t = (k + 1) * EVERY_S
            record(t)
        moordyn.Close(system)
    lines = [
        "# MoorDyn (PyPI moordyn %s) result of tools/moordyn_crosscheck.py: a buoyant body on a cable" % moordyn_version(),
        "# anchored at the ground, uniform fluid, current stepping from 0 to current_m_s at t = 0.",
        "# Tensions are |T| at the body's end node and at the anchor's end node (MoorDyn GetLineNodeTen).",
    ]
    lines += ["# param: %s = %r" % (k, v) for k, v in p.items()]
    lines.append("time_s,top_tension_n,anchor_tension_n,body_x_m,body_z_m")
    lines += ["%.3f,%.3f,%.3f,%.4f,%.4f" % r for r in rows]
    return "\n".join(lines) + "\n"


def moordyn_version():
    try:
        from importlib.metadata import version

        return version("moordyn")
    except Exception:  # pragma: no cover
        return "unknown"


def main():
    text = run()
    if "--check" in sys.argv:
        if not OUT.exists() or OUT.read_text() != text:
            print(f"{OUT} would change", file=sys.stderr)
            return 1
        print(f"{OUT} is up to date")
        return 0
    OUT.parent.mkdir(parents=True, exist_ok=True)
    OUT.write_text(text)
    print(f"wrote {OUT}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
