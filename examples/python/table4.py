#!/usr/bin/env python3
"""The paper's Table IV (§VI-C) on an arm: the Table II job (springs for J1) run on a connected
arm with its optimal springs and, from the same job, the rigid, K_min, K_max and catalogue sets
and 3× and 0.4× the optimal ones; per run the measured J1 against the predicted and the motor
currents. With a simulated arm:

    springtune-sim-arm --server http://127.0.0.1:8080 --name arm-1 --arm examples/table2_sea_j1.json &
    python3 examples/python/table4.py --server http://127.0.0.1:8080 --driver arm-1 --out figures

Saves table4.png (measured vs predicted J1 per spring set) and table4_optimal.png (the optimal
run: springtune.plot.execution with its telemetry).
"""

import os
import sys

from _common import arguments, fmt, springtune, task_file


def main() -> None:
    args = arguments(__doc__.split("\n")[0], driver=True)
    c = springtune.Client(args.server, token=args.token)
    if not any(d.get("name") == args.driver for d in c.drivers()):
        sys.exit(f"table4: no arm {args.driver!r} is connected to {args.server} "
                 f"(start one: springtune-sim-arm --server {args.server} --name {args.driver} "
                 f"--arm examples/table2_sea_j1.json)")
    job = c.submit(task_file("table2_sea_j1.json"))
    res = c.wait(job.id, progress=not args.no_progress)
    sets = [("optimal", "optimal"), ("catalogue", "catalogue"), ("rigid", "rigid"),
            ("K_min", "stiffness_min"), ("K_max", "stiffness_max"),
            ("3x", [3 * k for k in res.stiffness]), ("0.4x", [0.4 * k for k in res.stiffness])]
    runs = []
    print(f"\nTable IV (job {job.id} on {args.driver}, {args.cycles} cycles each): J1 in W²·s")
    print(f"{'springs':10} {'K1':>8} {'K2':>8} {'measured':>10} {'predicted':>10} {'diff':>8} "
          f"{'I_RMS [A]':>10}")
    for label, springs in sets:
        ex = c.wait_execution(c.dispatch(job.id, driver=args.driver, cycles=args.cycles,
                                         springs=springs).id)
        if ex.status != "completed":
            sys.exit(f"table4: the {label} run {ex.status}: {ex.reason}")
        k = [s.get("stiffness") for s in ex.springs.get("springs", [])]
        measured, predicted = ex.measured["J1"], ex.predicted["J1"]
        i_rms = sum(ex.report.get("i_rms") or [])
        print(f"{label:10} {fmt(k[0]):>8} {fmt(k[1]):>8} {fmt(measured):>10} "
              f"{fmt(predicted):>10} {100 * (measured / predicted - 1):+7.2f}% {i_rms:10.5f}")
        runs.append((label, ex))

    from matplotlib.figure import Figure
    import numpy as np
    fig = Figure(figsize=(9, 4.5), layout="constrained")
    ax = fig.add_subplot(1, 1, 1)
    x = np.arange(len(runs))
    ax.bar(x - 0.2, [ex.predicted["J1"] for _, ex in runs], 0.4, label="predicted")
    ax.bar(x + 0.2, [ex.measured["J1"] for _, ex in runs], 0.4, label="measured")
    ax.set_xticks(x)
    ax.set_xticklabels([label for label, _ in runs])
    ax.set_yscale("log")
    ax.set_ylabel("J1 [W²·s]")
    ax.set_title(f"Table IV: one job, seven spring sets on {args.driver}")
    ax.legend()
    path = os.path.join(args.out, "table4.png")
    fig.savefig(path, dpi=100)
    print(f"figure: {path}")
    optimal = runs[0][1]
    fig = springtune.plot.execution(optimal, c.telemetry(optimal.id),
                                    title="Table IV: the optimal springs' run")
    path = os.path.join(args.out, "table4_optimal.png")
    fig.savefig(path, dpi=100)
    print(f"figure: {path}")


if __name__ == "__main__":
    main()
