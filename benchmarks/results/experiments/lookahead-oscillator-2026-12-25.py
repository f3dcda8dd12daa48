"""(Experiment record, 2026-12-25, eleventh session.)  The step's time integration on a linear oscillator, the model of
a sloshing mode: a' = -omega^2 a, the restoring force read where the step's operators see the liquid.  One step:

    v^{n+1} = v^n - dt omega^2 (a^n + theta dt v^n)          (the operators at r^n + theta dt u*)
    a^{n+1} = a^n + dt ((1 - mu) v^{n+1} + mu v^n)           (mu = 0: the end velocity; 1/2: the mean velocity)

theta = 1 is numerics.operator_positions = 'predicted' (r*), 0 'current' (r^n), 1/2 'midpoint'.  The determinant of
the step's matrix is the factor by which the oscillator's phase-space area, and on average its energy, changes a step:
1 - theta h^2 (mu = 0) and 1 + (1/2 - theta) h^2 (mu = 1/2), h = omega dt.  So the numerical damping ratio is
zeta = -ln(det) / (2 h): theta h / 2 with the end velocity, (theta - 1/2) h / 2 with the mean velocity.  This prints it
from the eigenvalues for the half-full cylinder's first mode (f1 = 1.1973 Hz) at the defaults' step, dt = 0.1 l0.
usage: python lookahead-oscillator-2026-12-25.py"""
import math

import numpy as np

OMEGA = 2 * math.pi * 1.1973113948314467


def damping_ratio(theta: float, mu: float, dt: float, omega: float = OMEGA) -> float:
    h2 = (omega * dt) ** 2
    step = np.array([[1 - (1 - mu) * h2, dt * (1 - (1 - mu) * theta * h2)],
                     [-dt * omega ** 2, 1 - theta * h2]])
    lam = np.linalg.eigvals(step)
    return float(-math.log(abs(lam[0])) / (omega * dt))


if __name__ == "__main__":
    print("| l0 [m] | dt [s] | predicted, end velocity | midpoint, end | current, end | current, mean | midpoint, mean |")
    print("| --- | --- | --- | --- | --- | --- | --- |")
    for l0 in (0.02, 0.015, 0.01, 0.0075, 0.005, 0.0025):
        dt = 0.1 * l0
        cells = [100 * damping_ratio(th, mu, dt) for th, mu in ((1, 0), (0.5, 0), (0, 0), (0, 0.5), (0.5, 0.5))]
        print(f"| {l0:g} | {dt:g} | " + " | ".join(f"{c:+.3f} %" for c in cells) + " |")
    for dt in (2e-3, 5e-4, 2.5e-4, 1.25e-4):
        print(f"l0 = 0.01 at dt = {dt:g} s, predicted / end velocity: {100 * damping_ratio(1, 0, dt):.3f} %")
