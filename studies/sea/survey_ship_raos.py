"""Write the illustrative survey-ship RAO table scenarios/examples/survey_ship_raos.csv.

ILLUSTRATIVE, not a real ship's data: a ~80 m survey vessel (beam 16 m, draught 5 m) whose
displacement RAOs follow from textbook long-wave limits times a one-degree-of-freedom
dynamic factor, so that the table has the right shapes (heave -> 1 and pitch, roll -> the
wave slope in long waves; resonances at the ship's natural periods; attenuation in waves
shorter than the hull). Use a diffraction code's or the owner's RAOs for real planning.

For a wave eta = a cos(omega t - k (x cos b + y sin b)) travelling at b from the bow towards
port (OrcaFlex axes: x forward, y port, z up):
  surge, sway = the surface particles' horizontal motion: a cos b, a sin b, lagging 90 deg;
  heave = eta at the origin;
  roll = the slope towards port d(eta)/dy, pitch (bow down) = -d(eta)/dx;
each times exp(-k draught) * |sinc(k L cos b / 2) sinc(k B sin b / 2)| (the hull averages
short waves out) and, for heave, roll and pitch, the factor 1 / (1 - r^2 + 2 i zeta r),
r = omega / omega_n. The table is written in OrcaFlex's conventions: phases as lags in
degrees, rotations in degrees per metre of wave amplitude, directions 0..345 deg.

    python studies/sea/survey_ship_raos.py
"""

import math
from pathlib import Path

import numpy as np

OUT = Path(__file__).resolve().parents[2] / "scenarios" / "examples" / "survey_ship_raos.csv"
LENGTH, BEAM, DRAUGHT, G = 80.0, 16.0, 5.0, 9.81
NATURAL = {"heave": (7.0, 0.25), "roll": (11.0, 0.08), "pitch": (6.5, 0.30)}  # Tn [s], zeta
PERIODS = [3.0, 4.0, 5.0, 5.5, 6.0, 6.5, 7.0, 7.5, 8.0, 9.0, 10.0, 11.0, 12.0, 13.0, 14.0]
PERIODS += [16.0, 18.0, 20.0, 25.0, 30.0]
DIRECTIONS = np.arange(0.0, 360.0, 15.0)


def raos(period: float, direction_deg: float) -> dict[str, complex]:
    """Complex RAOs (OrcaFlex axes; response = Re(H a exp(i omega t))) [m/m, rad/m]."""
    omega = 2 * math.pi / period
    k = omega**2 / G
    b = math.radians(direction_deg)
    hull = math.exp(-k * DRAUGHT) * abs(
        np.sinc(k * LENGTH * math.cos(b) / (2 * math.pi))
        * np.sinc(k * BEAM * math.sin(b) / (2 * math.pi))
    )
    lag90 = -1j  # cos(omega t - 90 deg) = Re(-i exp(i omega t))

    def dynamic(dof):
        tn, zeta = NATURAL[dof]
        r = omega * tn / (2 * math.pi)
        return 1 / (1 - r**2 + 2j * zeta * r)

    return {
        "surge": math.cos(b) * lag90 * math.exp(-k * DRAUGHT),
        "sway": math.sin(b) * lag90 * math.exp(-k * DRAUGHT),
        "heave": hull * dynamic("heave"),
        "roll": k * math.sin(b) * lag90 * hull * dynamic("roll"),  # d(eta)/dy
        "pitch": -k * math.cos(b) * lag90 * hull * dynamic("pitch"),  # -d(eta)/dx
        "yaw": 0.1 * k * math.sin(2 * b) * lag90 * hull,  # small, illustrative
    }


def main():
    dofs = ("surge", "sway", "heave", "roll", "pitch", "yaw")
    header = ["direction_deg", "period_s"] + [
        f"{d}_{p}" for d in dofs for p in ("amp", "phase_deg")
    ]
    lines = [
        "# ILLUSTRATIVE survey-ship RAOs written by studies/sea/survey_ship_raos.py (not real data)",
        ",".join(header),
    ]
    for direction in DIRECTIONS:
        for period in PERIODS:
            h = raos(period, direction)
            row = [f"{direction:g}", f"{period:g}"]
            for d in dofs:
                value = h[d] * (180 / math.pi if d in ("roll", "pitch", "yaw") else 1.0)
                lag = (-math.degrees(np.angle(value))) % 360.0  # response lags by this
                row += [f"{abs(value):.5f}", f"{lag:.2f}"]
            lines.append(",".join(row))
    OUT.write_text("\n".join(lines) + "\n")
    print(f"wrote {OUT}")


if __name__ == "__main__":
    main()
