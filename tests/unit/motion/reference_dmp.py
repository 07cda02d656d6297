#!/usr/bin/python3
"""Independent reference DMP (plain Python, no numpy) for the C++ parity test.

Reads the JSON that datethin::motion::to_json exports plus a run request, recomputes the basis from
(basis_count, alpha_x, basis_overlap) itself, integrates

    tau z' = alpha_z (beta_z (g - y) - z) - K (g - y0) x + K M s(x),   K = alpha_z beta_z
    tau y' = z,   x(t) = exp(-alpha_x t / tau),   s(x) = x sum(psi_i w_i) / sum(psi_i)

with semi-implicit Euler (z first, then y with the new z), evaluating every basis function (no
truncation), and writes t,x,y,z,vx,vy,vz.

usage: reference_dmp.py PARAMS.json RUN.json OUT.csv
RUN.json: {"start_m": [..], "goal_m": [..], "tau_s": S, "dt_s": S, "steps": N, "initial_velocity_mps": [..]}
"""
import json
import math
import sys


def basis(n, alpha_x, overlap):
    centers = [math.exp(-alpha_x * i / (n - 1)) for i in range(n)]
    widths = []
    for i in range(n):
        gap = centers[i] - centers[i + 1] if i + 1 < n else centers[i - 1] - centers[i]
        widths.append(-4.0 * math.log(overlap) / (gap * gap))
    return centers, widths


def sub(a, b):
    return [a[i] - b[i] for i in range(3)]


def norm(a):
    return math.sqrt(sum(v * v for v in a))


def cross(a, b):
    return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]


def frame(d):
    """Columns: d, normalize(up x d), d x that (up = world z, or world x for vertical d)."""
    up = [0.0, 0.0, 1.0]
    if norm(cross(d, up)) < 1e-6:
        up = [1.0, 0.0, 0.0]
    e2 = cross(up, d)
    n2 = norm(e2)
    e2 = [v / n2 for v in e2]
    e3 = cross(d, e2)
    return [d, e2, e3]  # list of columns


def shape_transform(params, start, goal):
    ident = [[1.0 if i == j else 0.0 for j in range(3)] for i in range(3)]
    if params["shape_scaling"] != "similarity":
        return ident
    dd = sub(params["demo_goal_m"], params["demo_start_m"])
    dn = sub(goal, start)
    nd, nn = norm(dd), norm(dn)
    if nd < 1e-9:
        return ident
    if nn < 1e-9:
        return [[0.0] * 3 for _ in range(3)]
    fa = frame([v / nd for v in dd])
    fb = frame([v / nn for v in dn])
    s = nn / nd
    # M = s * Fb * Fa^T, M[i][j] = s * sum_k fb[k][i] * fa[k][j]
    return [[s * sum(fb[k][i] * fa[k][j] for k in range(3)) for j in range(3)] for i in range(3)]


def run(params, req):
    n = params["basis_count"]
    az, bz, ax = params["alpha_z"], params["beta_z"], params["alpha_x"]
    centers, widths = basis(n, ax, params["basis_overlap"])
    w = params["weights_m"]
    start, goal = req["start_m"], req["goal_m"]
    tau, dt = req["tau_s"], req["dt_s"]
    m = shape_transform(params, start, goal)
    k_spring = az * bz
    y = list(start)
    z = [tau * v for v in req.get("initial_velocity_mps", [0.0, 0.0, 0.0])]
    t = 0.0
    x = 1.0
    rows = [(0.0, y[:], [v / tau for v in z])]
    for _ in range(req["steps"]):
        psi = [math.exp(-widths[i] * (x - centers[i]) ** 2) for i in range(n)]
        total = sum(psi)
        shape = [x * sum(psi[i] * w[i][a] for i in range(n)) / total for a in range(3)]
        mshape = [sum(m[a][b] * shape[b] for b in range(3)) for a in range(3)]
        for a in range(3):
            force = k_spring * (mshape[a] - (goal[a] - start[a]) * x)
            zdot = (az * (bz * (goal[a] - y[a]) - z[a]) + force) / tau
            z[a] += dt * zdot
            y[a] += dt * z[a] / tau
        t += dt
        x = math.exp(-ax * t / tau)
        rows.append((t, y[:], [v / tau for v in z]))
    return rows


def main(argv):
    if len(argv) != 4:
        sys.stderr.write(__doc__)
        return 2
    with open(argv[1]) as f:
        params = json.load(f)
    with open(argv[2]) as f:
        req = json.load(f)
    if params.get("formulation") != "hoffmann2009" or params.get("integrator") != "symplectic_euler":
        sys.stderr.write("unsupported formulation/integrator\n")
        return 3
    with open(argv[3], "w") as f:
        f.write("t,x,y,z,vx,vy,vz\n")
        for t, y, v in run(params, req):
            f.write("%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g\n" % (t, y[0], y[1], y[2], v[0], v[1], v[2]))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
