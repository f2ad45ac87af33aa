#!/usr/bin/env python3
"""The paper's Table III (§VI-B): trajectory and springs optimised together for J2 through
q(0) = (1.4, −1.7) rad and q(T/2) = (1.6, 1.7) rad at rest, against the best sinusoid through
the same points with its own optimal springs (the paper reports about 20 % less J2). Saves
table3.png (springtune.plot.result) and table3_trajectories.png (the two motions).

    python3 examples/python/table3.py --server http://127.0.0.1:8080 --out figures
"""

import os

from _common import arguments, fmt, springtune, task_file


def main() -> None:
    args = arguments(__doc__.split("\n")[0])
    c = springtune.Client(args.server, token=args.token)
    job = c.submit(task_file("table3_sea_j2_optimize.json"))
    res = c.wait(job.id, progress=not args.no_progress)
    print(f"\nTable III (job {job.id}): J2 in N²·m²·s")
    print(f"{'trajectory':22} {'K1':>8} {'K2':>8} {'J2':>10}")
    rows = [("optimised", res.comparison["optimal"])]
    if "sinusoid" in res.comparison:
        rows.append(("best sinusoid", res.comparison["sinusoid"]))
    rows.append(("optimised, rigid", res.comparison["rigid"]))
    for title, entry in rows:
        k = entry.get("stiffness") or [None, None]
        print(f"{title:22} {fmt(k[0]):>8} {fmt(k[1]):>8} {fmt(entry['indices']['J2']):>10}")
    if "sinusoid" in res.comparison:
        ratio = res.indices["J2"] / res.comparison["sinusoid"]["indices"]["J2"]
        print(f"optimised vs best sinusoid: {100 * (1 - ratio):.1f} % less J2")
    print(f"harmonics: {res.solver.get('harmonics')}, iterations: {res.solver.get('iterations')}")
    fig = springtune.plot.result(res, index="J2", title="Table III: trajectory and springs for J2")
    path = os.path.join(args.out, "table3.png")
    fig.savefig(path, dpi=100)
    print(f"figure: {path}")

    from matplotlib.figure import Figure
    fig = Figure(figsize=(8, 4), layout="constrained")
    ax = fig.add_subplot(1, 1, 1)
    t = res.trajectory.t
    for j, q in enumerate(res.trajectory.q):
        ax.plot(t, q, label=f"q{j + 1} optimised")
    task = c.task(job.id)
    for w in task["trajectory"]["optimize"]["waypoints"]:
        if "q" in w:
            ax.plot([w["time"]] * len(w["q"]), w["q"], "ko")
    ax.set_xlabel("t [s]")
    ax.set_ylabel("q [rad]")
    ax.legend()
    ax.grid(True, alpha=0.3)
    ax.set_title("Table III: the optimised motion through its waypoints")
    path = os.path.join(args.out, "table3_trajectories.png")
    fig.savefig(path, dpi=100)
    print(f"figure: {path}")


if __name__ == "__main__":
    main()
