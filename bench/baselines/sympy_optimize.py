#!/usr/bin/env python3
"""Baseline for bench_optimize with exact gradients: the trajectory/spring co-optimisation
(physics.md §5) of scipy_optimize.py, with the derivatives a careful user would derive
symbolically with sympy (Debian's python3-sympy, with numpy and scipy).

Formulation (the same problem as scipy_optimize.py and springtune: SEA arm, index J2):
  * q_j(t) = B_j + sum_k a_jk cos(k W t) + b_jk sin(k W t), H harmonics, W = 2 pi / T;
    the decision vector holds [B_j, a_j1..a_jH, b_j1..b_jH] for every joint j;
  * a uniform grid of M samples t_i = i T / M over one period; q^(r) for r = 0..4 analytic,
    q^(r) = C P_r^T with fixed basis matrices P_r (M x (2H+1));
  * f(q, q', q'') derived once per arm by sympy from the Lagrangian of the planar n-link arm
    (plus viscous joint damping), with the arm's numbers substituted; f' and f'' by the
    chain rule, symbolically, as functions of (q, q', q'', q''', q''''): exact, not FFT;
  * per joint a = Jm q'' + f, b = Jm f'', F = int b^2, G = 2 int ab, H = int a^2 (periodic
    trapezoidal rule, weight T/M), u = clamp(-G / (2F), 1/K_max, 1/K_min), and
    J = sum_j H + G u + F u^2 = sum_j (T/M) sum_m tau_m^2 with tau = a + u b;
  * the exact gradient by the envelope theorem (d/dx min_u J = dJ/dx at u = u^, also on a
    bound): dJ_j/dx = 2 (T/M) sum_m tau_m (da/dx + u^ db/dx), where da_j/dx and db_j/dx
    chain the symbolic Jacobians d f_j / d q_k^(r) (r = 0..2) and d f''_j / d q_k^(r)
    (r = 0..4) through the basis matrices P_r. The Jacobians are contracted with the weights
    tau_j and Jm_j u^_j tau_j inside the symbolic expression (a vector-Jacobian product), so
    one lambdified function returns the n x 5 sample vectors sum_j tau_j dtau_j/dq_k^(r);
  * sympy.lambdify(..., modules="numpy", cse=True): two vectorised functions over the M
    samples, (f, f'') and that product; no Python loop over samples;
  * waypoint equalities q(t_i) = q_i, and q'(t_i) = 0 where the waypoint is a rest: linear,
    given to SLSQP with their exact (constant) Jacobian;
  * scipy.optimize.minimize(method="SLSQP", jac=...), started from the best sinusoid (H = 1
    least-squares fit through the waypoints, higher harmonics zero), as scipy_optimize.py.

The symbolic derivation and lambdify run once per process (nothing is cached on disk); their
time is reported as derive_ms and is NOT part of time_ms, in the way a CasADi or JAX user
builds the expression graph once and then times the solves. wall_ms includes it.

Usage:  sympy_optimize.py TASK.json [--harmonics H] [--samples M] [--maxiter N] [--ftol X]
        sympy_optimize.py --selftest
TASK.json is a springtune task document whose trajectory is {"optimize": {...}} with
joint-space waypoints ({"time", "q": [...], "rest": bool}). Prints one JSON object on stdout:
  {"time_ms", "wall_ms", "import_ms", "derive_ms", "iterations", "evaluations",
   "gradient_evaluations", "objective", "sinusoid_objective", "constraint_violation",
   "stiffness", "fourier": {"period", "joints": [{"offset", "cos", "sin"}]},
   "success", "message"}
time_ms covers only the optimisation (initial guess + minimize); derive_ms the symbolic
derivation and lambdify; import_ms the imports (sympy's included) and reading the task;
wall_ms is the time since the interpreter started (read from /proc, Linux only; else null).
evaluations counts objective calls, gradient_evaluations gradient calls.
--selftest checks the symbolic f against scipy_optimize.py's numeric Newton-Euler (2 and 3
links, horizontal and vertical), the symbolic f'' against spectral differentiation of f on a
fine grid, and the gradient against central finite differences (Table III arm, H = 3, with
the springs inside their bounds and with one on K_max); it prints one JSON line and exits 0
when all pass, 1 otherwise.
"""

import time

_T_IMPORT = time.perf_counter()

import argparse  # noqa: E402
import json  # noqa: E402
import math  # noqa: E402
import os  # noqa: E402
import sys  # noqa: E402

import numpy as np  # noqa: E402
import sympy as sp  # noqa: E402
from scipy.optimize import minimize  # noqa: E402

# The task reading helpers both baselines share live in scipy_optimize.py, beside this file.
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from scipy_optimize import best_sinusoid, fourier_document, process_age_ms  # noqa: E402

GRAVITY = 9.81
ORDERS = 5  # q, q', q'', q''', q'''': what f'' depends on


# ------------------------------------------------------------------ the symbolic model

def lambdify_numpy(args, exprs):
    """sympy.lambdify to numpy, with common-subexpression elimination where sympy has it."""
    try:
        return sp.lambdify(args, exprs, modules="numpy", cse=True)
    except TypeError:   # sympy < 1.9 has no cse argument
        return sp.lambdify(args, exprs, modules="numpy")


class SymbolicArm:
    """The planar n-link arm's inverse dynamics and its derivatives, derived by sympy.

    links: [{"length", "mass", "com", "inertia", "damping"}], joint angles relative, link j's
    centre of mass at distance com along it; vertical: gravity g along -y in the plane.
    After construction:
      values(Q) -> (f, f'')      each (n, M), Q the (n, 5, M) array of q_k^(r) on the grid;
      vjp(Q, s, w) -> (n, 5, M)  sum_j s_j df_j/dq_k^(r) + w_j df''_j/dq_k^(r)  (s, w: (n, M)).
    """

    def __init__(self, links, vertical):
        n = self.n = len(links)
        length = [float(lk["length"]) for lk in links]
        mass = [float(lk["mass"]) for lk in links]
        com = [float(lk["com"]) for lk in links]
        inertia = [float(lk["inertia"]) for lk in links]
        damping = [float(lk.get("damping", 0.0)) for lk in links]
        g = GRAVITY if vertical else 0.0

        # symbols q_k^(r): joint k, time derivative of order r
        Q = [[sp.Symbol(f"q{k}_{r}") for r in range(ORDERS)] for k in range(n)]
        q = [Q[k][0] for k in range(n)]
        qd = [Q[k][1] for k in range(n)]

        def d_dt(expr):
            """Total time derivative by the chain rule along the trajectory."""
            return sp.Add(*[sp.diff(expr, Q[k][r]) * Q[k][r + 1]
                            for k in range(n) for r in range(ORDERS - 1)])

        # Lagrangian. Absolute angle phi_j = q_0 + ... + q_j; the centre of mass of link j is
        # sum_{a<j} l_a e(phi_a) + c_j e(phi_j) with e(phi) = (cos phi, sin phi), so its speed
        # squared is sum_{a,b} r_a r_b phi'_a phi'_b cos(phi_a - phi_b).
        phi = [sp.Add(*q[:j + 1]) for j in range(n)]
        phid = [sp.Add(*qd[:j + 1]) for j in range(n)]
        kinetic, potential = sp.Integer(0), sp.Integer(0)
        for j in range(n):
            r = length[:j] + [com[j]]
            speed2 = sp.Add(*[r[a] * r[b] * phid[a] * phid[b] * sp.cos(phi[a] - phi[b])
                              for a in range(j + 1) for b in range(j + 1)])
            height = sp.Add(*[length[a] * sp.sin(phi[a]) for a in range(j)]) \
                + com[j] * sp.sin(phi[j])
            kinetic += mass[j] * speed2 / 2 + inertia[j] * phid[j] ** 2 / 2
            potential += mass[j] * g * height
        lagrangian = kinetic - potential

        # f_k = d/dt dL/dq'_k - dL/dq_k + d_k q'_k, then f' and f'' by the chain rule
        f = [sp.expand(d_dt(sp.diff(lagrangian, qd[k])) - sp.diff(lagrangian, q[k])
                       + damping[k] * qd[k]) for k in range(n)]
        fdd = [sp.expand(d_dt(d_dt(fk))) for fk in f]

        # the Jacobians, contracted with the weights s_j (of f_j) and w_j (of f''_j)
        s = [sp.Symbol(f"s{j}") for j in range(n)]
        w = [sp.Symbol(f"w{j}") for j in range(n)]
        vjp, self._vjp_rows = [], []
        for k in range(n):
            for r in range(ORDERS):
                expr = sp.Add(*[s[j] * sp.diff(f[j], Q[k][r]) + w[j] * sp.diff(fdd[j], Q[k][r])
                                for j in range(n)])
                if expr != 0:   # e.g. nothing depends on q_0 on a horizontal arm
                    vjp.append(expr)
                    self._vjp_rows.append(k * ORDERS + r)

        args = [sym for row in Q for sym in row]
        self._values = lambdify_numpy(args, f + fdd)
        self._vjp = lambdify_numpy(args + s + w, vjp)

    def values(self, Q):
        """f and f'' on the grid, each (n, M)."""
        n, M = self.n, Q.shape[-1]
        out = np.empty((2 * n, M))
        for i, row in enumerate(self._values(*Q.reshape(n * ORDERS, M))):
            out[i] = row   # a row may come back as a scalar if its expression is constant
        return out[:n], out[n:]

    def vjp(self, Q, s, w):
        """sum_j s_j df_j/dq_k^(r) + w_j df''_j/dq_k^(r), (n, 5, M)."""
        n, M = self.n, Q.shape[-1]
        out = np.zeros((n * ORDERS, M))
        for i, row in zip(self._vjp_rows, self._vjp(*Q.reshape(n * ORDERS, M), *s, *w)):
            out[i] = row
        return out.reshape(n, ORDERS, M)


# ------------------------------------------------------------------------ the formulation

def fourier_basis(times, harmonics, omega, orders):
    """(orders, len(times), 2H+1): d^r/dt^r of [1, cos k W t, sin k W t] at the times."""
    kw = np.arange(1, harmonics + 1) * omega
    arg = np.outer(times, kw)
    basis = np.zeros((orders, len(times), 2 * harmonics + 1))
    basis[0, :, 0] = 1.0
    for r in range(orders):   # d^r cos x = cos(x + r pi/2), the same for sin
        scale = kw ** r
        basis[r, :, 1:1 + harmonics] = scale * np.cos(arg + r * math.pi / 2)
        basis[r, :, 1 + harmonics:] = scale * np.sin(arg + r * math.pi / 2)
    return basis


class Problem:
    def __init__(self, model, jm, kmin, kmax, period, waypoints, harmonics, samples):
        self.model = model
        self.n = model.n
        self.H = harmonics
        self.M = samples
        self.T = period
        self.W = 2.0 * math.pi / period
        self.jm = np.asarray(jm, dtype=float)
        self.u_lo = 1.0 / np.asarray(kmax, dtype=float)   # 1/inf = 0: rigid allowed
        with np.errstate(divide="ignore"):
            self.u_hi = 1.0 / np.asarray(kmin, dtype=float)  # 1/0 = inf: no lower bound on K
        self.waypoints = waypoints
        self.wq = period / samples   # periodic trapezoidal rule
        t = np.arange(samples) * period / samples
        # q^(r) for r = 0..4 in one product: Q = C P^T, P stacked as (5 M, 2H+1)
        self.P = fourier_basis(t, harmonics, self.W, ORDERS).reshape(ORDERS * samples, -1)
        # linear waypoint equalities A x = rhs (x = C.ravel(), joint-major)
        rows, rhs = [], []
        eye = np.eye(self.n)
        for wp in waypoints:
            basis = fourier_basis([wp["time"]], harmonics, self.W, 2)[:, 0, :]
            rows.append(np.kron(eye, basis[0]))
            rhs.extend(float(v) for v in wp["q"])
            if wp.get("rest", False):
                rows.append(np.kron(eye, basis[1]))
                rhs.extend([0.0] * self.n)
        self.A = np.vstack(rows) if rows else np.zeros((0, self.n * (2 * harmonics + 1)))
        self.rhs = np.asarray(rhs)
        self.nfev = 0
        self.ngev = 0
        self._cache_key = None

    def unpack(self, x):
        return x.reshape(self.n, 2 * self.H + 1)

    def evaluate(self, x):
        """Q, the per-joint optimal u, tau = a + u b and J at x (the last x is cached)."""
        key = x.tobytes()
        if key != self._cache_key:
            Q = (self.unpack(x) @ self.P.T).reshape(self.n, ORDERS, self.M)
            f, fdd = self.model.values(Q)
            a = self.jm[:, None] * Q[:, 2] + f
            b = self.jm[:, None] * fdd
            F = self.wq * np.einsum("jm,jm->j", b, b)
            G = 2.0 * self.wq * np.einsum("jm,jm->j", a, b)
            with np.errstate(divide="ignore", invalid="ignore"):
                u = np.where(F > 1e-300, -G / (2.0 * F), -np.inf)
            u = np.clip(u, self.u_lo, self.u_hi)
            tau = a + u[:, None] * b
            J = self.wq * float(np.einsum("jm,jm->", tau, tau))
            self._cache_key, self._cache = key, (Q, u, tau, J)
        return self._cache

    def objective(self, x):
        self.nfev += 1
        return self.evaluate(x)[3]

    def gradient(self, x):
        """Exact dJ/dx by the envelope theorem: 2 (T/M) sum tau (da/dx + u db/dx)."""
        self.ngev += 1
        Q, u, tau, _ = self.evaluate(x)
        g = self.model.vjp(Q, tau, (self.jm * u)[:, None] * tau)
        g[:, 2] += self.jm[:, None] * tau          # a = Jm q'' + f
        return 2.0 * self.wq * (g.reshape(self.n, -1) @ self.P).ravel()

    def per_joint_u(self, x):
        return self.evaluate(x)[1]

    def waypoint_residuals(self, x):
        return self.A @ x - self.rhs

    def waypoint_jacobian(self, x):
        return self.A

    def best_sinusoid(self):
        return best_sinusoid(self.n, self.H, self.W, self.waypoints)

    def fourier_json(self, x):
        return fourier_document(self.unpack(x), self.T, self.H)


def read_task(path):
    with open(path) as fh:
        task = json.load(fh)
    act = task["actuator"]
    if act.get("type", "sea") != "sea":
        raise SystemExit("sympy_optimize.py: only SEA actuators are supported")
    if task.get("index", "J2") != "J2":
        raise SystemExit("sympy_optimize.py: only the J2 index is supported")
    for i, wp in enumerate(task["trajectory"]["optimize"]["waypoints"]):
        if "q" not in wp:
            raise SystemExit(f"sympy_optimize.py: waypoint {i} has no joint-space q")
    return task


def derive_model(task):
    robot = task["robot"]
    return SymbolicArm(robot["links"], robot.get("plane", "horizontal") == "vertical")


def make_problem(task, model, harmonics, samples):
    joints = task["actuator"]["joints"]
    jm = [jt["motor_inertia"] for jt in joints]
    kmin = [jt.get("stiffness", {}).get("min", 0.0) for jt in joints]
    kmax = [jt.get("stiffness", {}).get("max", math.inf) for jt in joints]
    opt = task["trajectory"]["optimize"]
    return Problem(model, jm, kmin, kmax, float(opt["period"]), opt["waypoints"],
                   harmonics, samples)


# ----------------------------------------------------------------------------- self-test

TABLE3_TASK = {
    "robot": {"plane": "horizontal",
              "links": [{"length": 0.1, "mass": 0.2, "com": 0.05,
                         "inertia": 1.6666666666666666e-4, "damping": 0.01}] * 2},
    "actuator": {"type": "sea",
                 "joints": [{"motor_inertia": 0.01,
                             "stiffness": {"min": 1e-4, "max": 10.0}}] * 2},
    "index": "J2",
    "trajectory": {"optimize": {
        "period": 2.0 * math.pi,
        "waypoints": [{"time": 0.0, "q": [1.4, -1.7], "rest": True},
                      {"time": math.pi, "q": [1.6, 1.7], "rest": True}]}},
}

THREE_LINKS = [
    {"length": 0.30, "mass": 1.5, "com": 0.12, "inertia": 0.012, "damping": 0.05},
    {"length": 0.25, "mass": 0.9, "com": 0.10, "inertia": 0.006, "damping": 0.03},
    {"length": 0.15, "mass": 0.4, "com": 0.08, "inertia": 0.001, "damping": 0.02},
]


def selftest():
    sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
    import scipy_optimize  # the numeric recursive Newton-Euler, as an independent reference

    rng = np.random.default_rng(1)
    arms = {"2-link": [{"length": 0.1, "mass": 0.2, "com": 0.05, "inertia": 1.7e-4,
                        "damping": 0.01},
                       {"length": 0.13, "mass": 0.35, "com": 0.04, "inertia": 3e-4,
                        "damping": 0.02}],
            "3-link": THREE_LINKS}
    dyn_err, fdd_err = 0.0, 0.0
    for links in arms.values():
        n = len(links)
        for vertical in (False, True):
            model = SymbolicArm(links, vertical)
            # (1) f against the numeric RNEA on random states
            Q = rng.normal(size=(n, ORDERS, 50))
            f, _ = model.values(Q)
            ref = scipy_optimize.Arm(links, vertical).inverse_dynamics(Q[:, 0], Q[:, 1], Q[:, 2])
            dyn_err = max(dyn_err, float(np.max(np.abs(f - ref))))
            # (1b) f'' against spectral differentiation of f along a random Fourier trajectory
            H, M, period = 3, 512, 2.0
            basis = fourier_basis(np.arange(M) * period / M, H, 2 * math.pi / period, ORDERS)
            C = 0.4 * rng.normal(size=(n, 2 * H + 1))
            Q = np.einsum("jc,rmc->jrm", C, basis)
            f, fdd = model.values(Q)
            omega = 2 * math.pi * np.fft.rfftfreq(M, d=period / M)
            spectral = np.fft.irfft(np.fft.rfft(f, axis=1) * -(omega ** 2), n=M, axis=1)
            fdd_err = max(fdd_err, float(np.max(np.abs(fdd - spectral)) / np.max(np.abs(fdd))))

    # (2) the exact gradient against central differences, Table III arm, H = 3, at the
    # sinusoid and near it; once more with K_max = 0.05, where joint 1's spring sits on it
    model = derive_model(TABLE3_TASK)
    clamped = json.loads(json.dumps(TABLE3_TASK))
    for jt in clamped["actuator"]["joints"]:
        jt["stiffness"]["max"] = 0.05
    grad_err, bound_hit = 0.0, False
    for task in (TABLE3_TASK, clamped):
        prob = make_problem(task, model, 3, 64)
        x0 = prob.best_sinusoid()
        for x in (x0, x0 + 0.05 * rng.normal(size=x0.size)):
            g = prob.gradient(x)
            bound_hit |= bool(np.any(prob.per_joint_u(x) == prob.u_lo))
            fd = np.empty_like(x)
            for i in range(len(x)):
                h = 1e-6 * max(1.0, abs(x[i]))
                e = np.zeros_like(x)
                e[i] = h
                fd[i] = (prob.objective(x + e) - prob.objective(x - e)) / (2 * h)
            grad_err = max(grad_err, float(np.max(np.abs(g - fd)) / np.max(np.abs(g))))

    ok = dyn_err < 1e-10 and fdd_err < 1e-8 and grad_err < 1e-6 and bound_hit
    print(json.dumps({"dynamics_max_error": dyn_err, "fdd_spectral_relative_error": fdd_err,
                      "gradient_relative_error": grad_err, "gradient_checked_on_bound": bound_hit,
                      "ok": ok}))
    return 0 if ok else 1


# ---------------------------------------------------------------------------------- main

def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("task", nargs="?")
    ap.add_argument("--harmonics", type=int, default=6)
    ap.add_argument("--samples", type=int, default=96)
    ap.add_argument("--maxiter", type=int, default=1000)
    ap.add_argument("--ftol", type=float, default=1e-10,
                    help="SLSQP's ftol (as scipy_optimize.py: scipy's default 1e-6 stops far "
                         "from the optimum on the small J2 values of these tasks)")
    ap.add_argument("--selftest", action="store_true")
    args = ap.parse_args()
    if args.selftest:
        return selftest()
    if not args.task:
        ap.error("a task file is required")
    task = read_task(args.task)

    t_derive = time.perf_counter()
    model = derive_model(task)
    prob = make_problem(task, model, args.harmonics, args.samples)

    t0 = time.perf_counter()
    x0 = prob.best_sinusoid()
    sinusoid_objective = prob.objective(x0)
    res = minimize(prob.objective, x0, jac=prob.gradient, method="SLSQP",
                   constraints=[{"type": "eq", "fun": prob.waypoint_residuals,
                                 "jac": prob.waypoint_jacobian}],
                   options={"maxiter": args.maxiter, "ftol": args.ftol})
    t1 = time.perf_counter()

    violation = float(np.max(np.abs(prob.waypoint_residuals(res.x)))) if prob.waypoints else 0.0
    age = process_age_ms()
    out = {
        "time_ms": 1000.0 * (t1 - t0),
        "wall_ms": age,
        "import_ms": 1000.0 * (t_derive - _T_IMPORT),
        "derive_ms": 1000.0 * (t0 - t_derive),
        "iterations": int(res.nit),
        "evaluations": int(prob.nfev),
        "gradient_evaluations": int(prob.ngev),
        "objective": float(res.fun),
        "sinusoid_objective": sinusoid_objective,
        "constraint_violation": violation,
        "stiffness": [float(1.0 / u) if u > 0 else None for u in prob.per_joint_u(res.x)],
        "fourier": prob.fourier_json(res.x),
        "success": bool(res.success) and violation < 1e-6,
        "message": str(res.message),
    }
    json.dump(out, sys.stdout)
    sys.stdout.write("\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
