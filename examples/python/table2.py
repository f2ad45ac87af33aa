#!/usr/bin/env python3
"""The paper's Table II (§VI-A): the two-link SEA arm on its sinusoidal trajectory, springs
optimised for J1 and for J2; per spring set (K̂, the catalogue's K*, K_min, K_max, rigid) the
stiffness and each joint's index. Saves table2_J1.png and table2_J2.png (springtune.plot.result).

    python3 examples/python/table2.py --server http://127.0.0.1:8080 --out figures
"""

import os

from _common import arguments, fmt, springtune, task_file

ROWS = [("optimal", "K̂ (optimal)"), ("catalogue", "K* (catalogue)"),
        ("stiffness_min", "K_min"), ("stiffness_max", "K_max"), ("rigid", "rigid")]


def main() -> None:
    args = arguments(__doc__.split("\n")[0])
    c = springtune.Client(args.server, token=args.token)
    for index, name in (("J1", "table2_sea_j1.json"), ("J2", "table2_sea_j2.json")):
        job = c.submit(task_file(name))
        res = c.wait(job.id, progress=not args.no_progress)
        print(f"\nTable II, springs optimised for {index} (job {job.id})")
        print(f"{'springs':16} {'K1':>8} {'K2':>8} {index + ' j1':>10} {index + ' j2':>10} "
              f"{index + ' total':>10}")
        for label, title in ROWS:
            entry = res.comparison.get(label)
            if entry is None:
                continue
            k = entry.get("stiffness") or [None, None]
            per_joint = [j.get(index) for j in entry.get("per_joint") or [{}, {}]]
            print(f"{title:16} {fmt(k[0]):>8} {fmt(k[1]):>8} {fmt(per_joint[0]):>10} "
                  f"{fmt(per_joint[1]):>10} {fmt(entry['indices'][index]):>10}")
        print(f"saving of K̂ vs rigid: {100 * res.savings_vs_rigid:.1f} %")
        fig = springtune.plot.result(res, index=index,
                                     title=f"Table II: springs optimised for {index}")
        path = os.path.join(args.out, f"table2_{index}.png")
        fig.savefig(path, dpi=100)
        print(f"figure: {path}")


if __name__ == "__main__":
    main()
