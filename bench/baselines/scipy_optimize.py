#!/usr/bin/env python3
"""Baseline for bench_optimize: the trajectory/spring co-optimisation (physics.md §5) written
the way a lab student would, in plain numpy + scipy (Debian's python3-scipy).

Formulation (the same problem springtune solves, SEA arm, index J2):
  * q_j(t) = B_j + sum_k a_jk cos(k W t) + b_jk sin(k W t), H harmonics, W = 2 pi / T;
    the decision vector holds [B_j, a_j1..a_jH, b_j1..b_jH] for every joint j;
  * a uniform grid of M samples t_i = i T / M over one period; q, q', q'' analytic;
  * f(q, q', q'') by recursive Newton-Euler of the planar arm, vectorised over the grid;
  * f' and f'' by spectral (FFT) differentiation of the sampled f along t;
  * per joint a = Jm q'' + f, b = Jm f'', F = int b^2, G = 2 int ab, H = int a^2 (periodic
    trapezoidal rule), u = clamp(-G / (2F), 1/K_max, 1/K_min), J = H + G u + F u^2;
    the objective is the sum over the joints (the optimal spring inside the objective);
  * waypoint equalities q(t_i) = q_i, and q'(t_i) = 0 where the waypoint is a rest;
  * scipy.optimize.minimize(method="SLSQP") with its default finite-difference gradients
    (no jac given), started from the best sinusoid (H = 1 least-squares fit through the
    waypoints, higher harmonics zero).

Usage:  scipy_optimize.py TASK.json [--harmonics H] [--samples M] [--maxiter N] [--ftol X]
        scipy_optimize.py --selftest
TASK.json is a springtune task document whose trajectory is {"optimize": {...}} with
joint-space waypoints ({"time", "q": [...], "rest": bool}). Prints one JSON object on stdout:
  {"time_ms", "wall_ms", "iterations", "evaluations", "objective", "sinusoid_objective",
   "constraint_violation", "fourier": {"period", "joints": [{"offset", "cos", "sin"}]},
   "success", "message"}
time_ms covers only the optimisation (initial guess + minimize), not start-up or imports;
wall_ms is the time since the interpreter started (read from /proc, Linux only; else null).
"""

import time

_T_IMPORT = time.perf_counter()

import argparse  # noqa: E402
import json  # noqa: E402
import math  # noqa: E402
import os  # noqa: E402
import sys  # noqa: E402

import numpy as np  # noqa: E402
from scipy.optimize import minimize  # noqa: E402

GRAVITY = 9.81


def process_age_ms():
    """Milliseconds since this process started (Linux /proc), or None."""
    try:
        with open("/proc/self/stat") as fh:
            fields = fh.read().rsplit(")", 1)[1].split()
        start_ticks = float(fields[19])  # field 22 of stat, counted after the comm field
        with open("/proc/uptime") as fh:
            uptime = float(fh.read().split()[0])
        return 1000.0 * (uptime - start_ticks / os.sysconf("SC_CLK_TCK"))
    except (OSError, ValueError, IndexError):
        return None

# ------------------------------------------------------- shared with sympy_optimize.py

def best_sinusoid(n, harmonics, omega, waypoints):
    """H = 1 least-squares fit through the waypoints, per joint, padded with zeros."""
    x = np.zeros((n, 2 * harmonics + 1))
    for j in range(n):
        rows, rhs = [], []
        for wp in waypoints:
            arg = omega * wp["time"]
            rows.append([1.0, math.cos(arg), math.sin(arg)])
            rhs.append(wp["q"][j])
            if wp.get("rest", False):
                rows.append([0.0, -omega * math.sin(arg), omega * math.cos(arg)])
                rhs.append(0.0)
        sol = np.linalg.lstsq(np.array(rows), np.array(rhs), rcond=None)[0]
        x[j, 0], x[j, 1], x[j, 1 + harmonics] = sol
    return x.ravel()


def fourier_document(c, period, harmonics):
    """The contract's Fourier form of joint-major coefficients c (n x (2H + 1))."""
    return {"period": period,
            "joints": [{"offset": float(c[j, 0]),
                        "cos": [float(v) for v in c[j, 1:1 + harmonics]],
                        "sin": [float(v) for v in c[j, 1 + harmonics:]]}
                       for j in range(c.shape[0])]}



# ----------------------------------------------------------------------------- the model

class Arm:
    def __init__(self, links, vertical):
        self.n = len(links)
        self.l = np.array([lk["length"] for lk in links], dtype=float)
        self.m = np.array([lk["mass"] for lk in links], dtype=float)
        self.c = np.array([lk["com"] for lk in links], dtype=float)
        self.inertia = np.array([lk["inertia"] for lk in links], dtype=float)
        self.d = np.array([lk.get("damping", 0.0) for lk in links], dtype=float)
        self.g = GRAVITY if vertical else 0.0

    def inverse_dynamics(self, q, qd, qdd):
        """f(q, q', q'') for arrays of shape (n, M): recursive Newton-Euler in the plane."""
        n = self.n
        phi = np.cumsum(q, axis=0)      # absolute link angles
        w = np.cumsum(qd, axis=0)       # absolute angular velocities
        al = np.cumsum(qdd, axis=0)     # absolute angular accelerations
        cph, sph = np.cos(phi), np.sin(phi)
        # forward: acceleration of each joint origin and of each centre of mass; the base
        # accelerates upward at g, which puts gravity on every link
        acc_joint = np.zeros((2,) + q.shape[1:])
        acc_joint[1] += self.g
        acc_com = []
        for j in range(n):
            e = np.array([cph[j], sph[j]])              # unit vector along link j
            e_perp = np.array([-sph[j], cph[j]])        # z x e
            rel = al[j] * e_perp - w[j] ** 2 * e        # acceleration of a point at r = 1
            acc_com.append(acc_joint + self.c[j] * rel)
            acc_joint = acc_joint + self.l[j] * rel
        # backward: force and moment each joint transmits
        f_next = np.zeros_like(acc_joint)   # force link j+1 exerts... taken from link j
        n_next = np.zeros(q.shape[1:])
        tau = np.empty_like(q)
        for j in range(n - 1, -1, -1):
            e = np.array([cph[j], sph[j]])
            ma = self.m[j] * acc_com[j]
            # moment about joint j: I alpha + r_c x (m a_c) + r_l x F_{j+1} + n_{j+1}
            n_j = (self.inertia[j] * al[j]
                   + self.c[j] * (e[0] * ma[1] - e[1] * ma[0])
                   + self.l[j] * (e[0] * f_next[1] - e[1] * f_next[0])
                   + n_next)
            f_next = f_next + ma
            n_next = n_j
            tau[j] = n_j + self.d[j] * qd[j]
        return tau


def two_link_closed_form(arm, q, qd, qdd):
    """physics.md §1's n = 2 formulas, for the self-test."""
    l1 = arm.l[0]
    m1, m2 = arm.m
    c1, c2 = arm.c
    i1, i2 = arm.inertia
    g = arm.g
    h = m2 * l1 * c2
    cq2, sq2 = np.cos(q[1]), np.sin(q[1])
    m11 = i1 + i2 + m1 * c1 ** 2 + m2 * (l1 ** 2 + c2 ** 2 + 2 * l1 * c2 * cq2)
    m12 = i2 + m2 * (c2 ** 2 + l1 * c2 * cq2)
    m22 = i2 + m2 * c2 ** 2
    f1 = (m11 * qdd[0] + m12 * qdd[1] - h * sq2 * (2 * qd[0] * qd[1] + qd[1] ** 2)
          + arm.d[0] * qd[0] + (m1 * c1 + m2 * l1) * g * np.cos(q[0])
          + m2 * c2 * g * np.cos(q[0] + q[1]))
    f2 = (m12 * qdd[0] + m22 * qdd[1] + h * sq2 * qd[0] ** 2 + arm.d[1] * qd[1]
          + m2 * c2 * g * np.cos(q[0] + q[1]))
    return np.array([f1, f2])


# ------------------------------------------------------------------------ the formulation

class Problem:
    def __init__(self, arm, jm, kmin, kmax, period, waypoints, harmonics, samples):
        self.arm = arm
        self.n = arm.n
        self.H = harmonics
        self.M = samples
        self.T = period
        self.W = 2.0 * math.pi / period
        self.jm = np.asarray(jm, dtype=float)
        self.u_lo = 1.0 / np.asarray(kmax, dtype=float)   # 1/inf = 0: rigid allowed
        with np.errstate(divide="ignore"):
            self.u_hi = 1.0 / np.asarray(kmin, dtype=float)  # 1/0 = inf: no lower bound on K
        self.waypoints = waypoints
        t = np.arange(samples) * period / samples
        k = np.arange(1, harmonics + 1)
        kw = k * self.W
        arg = np.outer(t, kw)
        cs, sn = np.cos(arg), np.sin(arg)
        ones = np.ones((samples, 1))
        zeros = np.zeros((samples, 1))
        # basis matrices (M x (2H+1)) of q, q', q'' in the coefficients [B, a_1..a_H, b_1..b_H]
        self.P0 = np.hstack([ones, cs, sn])
        self.P1 = np.hstack([zeros, -sn * kw, cs * kw])
        self.P2 = np.hstack([zeros, -cs * kw ** 2, -sn * kw ** 2])
        # spectral differentiation of a real periodic signal sampled on the grid
        freq = np.fft.rfftfreq(samples, d=period / samples) * 2.0 * math.pi
        iw = 1j * freq
        self.D1 = iw.copy()
        self.D2 = iw ** 2
        if samples % 2 == 0:   # the Nyquist bin has no well-defined odd derivative
            self.D1[-1] = 0.0
        self.wq = period / samples   # periodic trapezoidal rule
        self.nfev = 0

    def unpack(self, x):
        return x.reshape(self.n, 2 * self.H + 1)

    def kinematics(self, x):
        c = self.unpack(x)
        return c @ self.P0.T, c @ self.P1.T, c @ self.P2.T

    def per_joint(self, x):
        """F, G, H and the optimal u of every joint."""
        q, qd, qdd = self.kinematics(x)
        f = self.arm.inverse_dynamics(q, qd, qdd)
        f_hat = np.fft.rfft(f, axis=1)
        fdd = np.fft.irfft(f_hat * self.D2, n=self.M, axis=1)
        a = self.jm[:, None] * qdd + f
        b = self.jm[:, None] * fdd
        F = self.wq * np.sum(b * b, axis=1)
        G = 2.0 * self.wq * np.sum(a * b, axis=1)
        Hq = self.wq * np.sum(a * a, axis=1)
        with np.errstate(divide="ignore", invalid="ignore"):
            u = np.where(F > 1e-300, -G / (2.0 * F), -np.inf)
        u = np.clip(u, self.u_lo, self.u_hi)
        return F, G, Hq, u

    def objective(self, x):
        self.nfev += 1
        F, G, Hq, u = self.per_joint(x)
        return float(np.sum(Hq + G * u + F * u * u))

    def waypoint_residuals(self, x):
        c = self.unpack(x)
        res = []
        k = np.arange(1, self.H + 1)
        for wp in self.waypoints:
            arg = k * self.W * wp["time"]
            cs, sn = np.cos(arg), np.sin(arg)
            row0 = np.concatenate([[1.0], cs, sn])
            res.extend(c @ row0 - np.asarray(wp["q"], dtype=float))
            if wp.get("rest", False):
                row1 = np.concatenate([[0.0], -sn * k * self.W, cs * k * self.W])
                res.extend(c @ row1)
        return np.asarray(res)

    def best_sinusoid(self):
        return best_sinusoid(self.n, self.H, self.W, self.waypoints)

    def fourier_json(self, x):
        return fourier_document(self.unpack(x), self.T, self.H)


def load_problem(path, harmonics, samples):
    with open(path) as fh:
        task = json.load(fh)
    robot = task["robot"]
    arm = Arm(robot["links"], robot.get("plane", "horizontal") == "vertical")
    act = task["actuator"]
    if act.get("type", "sea") != "sea":
        raise SystemExit("scipy_optimize.py: only SEA actuators are supported")
    if task.get("index", "J2") != "J2":
        raise SystemExit("scipy_optimize.py: only the J2 index is supported")
    joints = act["joints"]
    jm = [jt["motor_inertia"] for jt in joints]
    kmin = [jt.get("stiffness", {}).get("min", 0.0) for jt in joints]
    kmax = [jt.get("stiffness", {}).get("max", math.inf) for jt in joints]
    opt = task["trajectory"]["optimize"]
    waypoints = opt["waypoints"]
    for i, wp in enumerate(waypoints):
        if "q" not in wp:
            raise SystemExit(f"scipy_optimize.py: waypoint {i} has no joint-space q")
    return Problem(arm, jm, kmin, kmax, float(opt["period"]), waypoints, harmonics, samples)


def selftest():
    rng = np.random.default_rng(1)
    links = [{"length": 0.1, "mass": 0.2, "com": 0.05, "inertia": 1.7e-4, "damping": 0.01},
             {"length": 0.13, "mass": 0.35, "com": 0.04, "inertia": 3e-4, "damping": 0.02}]
    worst = 0.0
    for vertical in (False, True):
        arm = Arm(links, vertical)
        q, qd, qdd = rng.normal(size=(3, 2, 50))
        diff = arm.inverse_dynamics(q, qd, qdd) - two_link_closed_form(arm, q, qd, qdd)
        worst = max(worst, float(np.max(np.abs(diff))))
    # spectral f'' of a known periodic signal
    prob = Problem(Arm(links, False), [0.01, 0.01], [0.05, 0.05], [0.82, 0.82], 2.0,
                   [], 3, 64)
    t = np.arange(64) * 2.0 / 64
    s = np.exp(np.sin(math.pi * t))
    sdd = np.fft.irfft(np.fft.rfft(s) * prob.D2, n=64)
    exact = s * (math.pi ** 2 * np.cos(math.pi * t) ** 2 - math.pi ** 2 * np.sin(math.pi * t))
    spec = float(np.max(np.abs(sdd - exact)))
    ok = worst < 1e-12 and spec < 1e-8
    print(json.dumps({"dynamics_max_error": worst, "spectral_max_error": spec, "ok": ok}))
    return 0 if ok else 1


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("task", nargs="?")
    ap.add_argument("--harmonics", type=int, default=6)
    ap.add_argument("--samples", type=int, default=96)
    ap.add_argument("--maxiter", type=int, default=1000)
    ap.add_argument("--ftol", type=float, default=1e-10,
                    help="SLSQP's ftol (scipy's default 1e-6 stops far from the optimum on "
                         "the small J2 values of these tasks)")
    ap.add_argument("--selftest", action="store_true")
    args = ap.parse_args()
    if args.selftest:
        return selftest()
    if not args.task:
        ap.error("a task file is required")
    prob = load_problem(args.task, args.harmonics, args.samples)

    t0 = time.perf_counter()
    x0 = prob.best_sinusoid()
    sinusoid_objective = prob.objective(x0)
    res = minimize(prob.objective, x0, method="SLSQP",
                   constraints=[{"type": "eq", "fun": prob.waypoint_residuals}],
                   options={"maxiter": args.maxiter, "ftol": args.ftol})
    t1 = time.perf_counter()

    violation = float(np.max(np.abs(prob.waypoint_residuals(res.x)))) if prob.waypoints else 0.0
    age = process_age_ms()
    out = {
        "time_ms": 1000.0 * (t1 - t0),
        "wall_ms": age,
        "import_ms": 1000.0 * (t0 - _T_IMPORT),
        "iterations": int(res.nit),
        "evaluations": int(prob.nfev),
        "objective": float(res.fun),
        "sinusoid_objective": sinusoid_objective,
        "constraint_violation": violation,
        "stiffness": [float(1.0 / u) if u > 0 else None for u in prob.per_joint(res.x)[3]],
        "fourier": prob.fourier_json(res.x),
        "success": bool(res.success) and violation < 1e-6,
        "message": str(res.message),
    }
    json.dump(out, sys.stdout)
    sys.stdout.write("\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
