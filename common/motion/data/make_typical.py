#!/usr/bin/python3
"""Regenerates the shipped typical trajectories (plain Python, no numpy).

thinning_approach.csv: 2.0 s, 1000 samples. From below and in front of the bunch the tool rises
  into the canopy, then turns to approach the cut point along the outward direction (a cubic Bezier
  under a minimum-jerk time law, so it starts and ends at rest).
throw.csv: 5.0 s (thesis tau = 5 s), 1000 samples. Starts low and close to the base, swings up and
  forward over an arc and ends at R = 0.6 m, h = 0.09 m, beta = 0.
Coordinates: robot base frame (mounting surface), metres.
"""
import os

def bezier(p, u):
    a = (1 - u) ** 3
    b = 3 * u * (1 - u) ** 2
    c = 3 * u * u * (1 - u)
    d = u ** 3
    return [a * p[0][i] + b * p[1][i] + c * p[2][i] + d * p[3][i] for i in range(3)]

def min_jerk(u):
    return 10 * u ** 3 - 15 * u ** 4 + 6 * u ** 5

def write(name, ctrl, duration, n):
    here = os.path.dirname(os.path.abspath(__file__))
    with open(os.path.join(here, name), "w") as f:
        f.write("t,x,y,z\n")
        for k in range(n):
            u = k / (n - 1)
            x, y, z = bezier(ctrl, min_jerk(u))
            f.write("%.9f,%.9f,%.9f,%.9f\n" % (duration * u, x, y, z))

# Start below/in front of the bunch, rise 0.3 m, come in along +x to a cut point 1.15 m from the
# shoulder (inside the HP6 reach of about 1.3 m).
write("thinning_approach.csv",
      [(0.45, 0.00, 0.85), (0.45, 0.02, 1.15), (0.60, 0.10, 1.35), (0.85, 0.12, 1.35)], 2.0, 1000)
write("throw.csv",
      [(0.30, 0.00, 0.10), (0.30, 0.00, 0.45), (0.55, 0.00, 0.40), (0.60, 0.00, 0.09)], 5.0, 1000)
