"""Figures of a result and of an execution, as matplotlib Figures (not pyplot's: nothing global,
any backend; ``fig.savefig("x.png")`` works headless).

:func:`result`: the link angle q, motor angle θ and motor torque τ over the period, each joint's
J(K) with the optimum marked (the paper's Fig. 3), and the comparison of spring sets (Fig. 4).
:func:`execution`: an arm's measured indices against the predicted ones, and its telemetry.
"""

import math
from typing import Any, List, Optional, Sequence

from .result import Execution, Result, Telemetry

_UNITS = {"J1": "W²·s", "J2": "N²·m²·s", "JT": "J"}


def _matplotlib() -> Any:
    try:
        from matplotlib.figure import Figure
    except ImportError:
        raise ImportError(
            "springtune.plot needs matplotlib (and numpy): apt install python3-matplotlib, or "
            "pip install matplotlib numpy") from None
    try:
        import numpy  # noqa: F401
    except ImportError:
        raise ImportError("springtune.plot needs numpy: apt install python3-numpy, or "
                          "pip install numpy") from None
    return Figure


def _figure(Figure: Any, size: Any) -> Any:
    try:
        return Figure(figsize=size, layout="constrained")
    except TypeError:  # matplotlib before 3.5
        return Figure(figsize=size, constrained_layout=True)


def _index_of(res: Result, index: Optional[str]) -> str:
    if index:
        return index
    task_index = res.raw.get("index")
    if isinstance(task_index, str):
        return task_index
    solver_index = res.solver.get("index")
    return solver_index if isinstance(solver_index, str) else "J1"


def result(res: Result, index: Optional[str] = None, title: Optional[str] = None) -> Any:
    """A Figure of ``res``: q, θ and τ over the period (one line per joint), J(K) per joint on a
    log axis with the optimal stiffness marked (when the result carries its
    ``stiffness_sweep``), and bars of the optimised index for each comparison entry (optimal,
    rigid, K_min, K_max, catalogue, sinusoid). ``index`` (``J1``, ``J2``, ``JT``) is the index
    drawn (default: the optimised one when known, else J1)."""
    Figure = _matplotlib()
    import numpy as np

    idx = _index_of(res, index)
    traj = res.trajectory
    sweep = res.stiffness_sweep
    n = traj.joints
    rows = 3
    fig = _figure(Figure, (11, 8.5))
    grid = fig.add_gridspec(rows, 2)
    names = res.joint_names
    t = np.asarray(traj.t, dtype=float)
    for r, (field, label) in enumerate((("q", "q [rad]"), ("theta", "θ [rad]"),
                                        ("tau", "τ [N·m]"))):
        ax = fig.add_subplot(grid[r, 0])
        data = getattr(traj, field)
        for j in range(n):
            ax.plot(t, np.asarray(data[j], dtype=float), label=names[j] if j < len(names)
                    else f"joint {j + 1}")
        ax.set_ylabel(label)
        ax.grid(True, alpha=0.3)
        if r == 0:
            ax.set_title("over one period")
            ax.legend(loc="best", fontsize="small")
        if r == rows - 1:
            ax.set_xlabel("t [s]")
    # J(K) per joint, the optimum marked.
    ax = fig.add_subplot(grid[0:2, 1])
    drawn = False
    for j, joint in enumerate(sweep):
        k = np.asarray(joint.get("stiffness"), dtype=float)
        y = joint.get(idx)
        if y is None or k.size == 0:
            continue
        y = np.asarray(y, dtype=float)
        line, = ax.plot(k, y, label=names[j] if j < len(names) else f"joint {j + 1}")
        drawn = True
        optimum = res.stiffness[j] if res.stiffness and j < len(res.stiffness) else None
        if isinstance(optimum, (int, float)) and math.isfinite(optimum):
            at = float(np.interp(np.log(optimum), np.log(k), y)) if k.size > 1 else float(y[0])
            ax.plot([optimum], [at], "o", color=line.get_color())
            ax.annotate(f"K̂ = {optimum:.3g}", (optimum, at), textcoords="offset points",
                        xytext=(5, 5), fontsize="small")
    if drawn:
        ax.set_xscale("log")
        ax.legend(loc="best", fontsize="small")
    else:
        ax.text(0.5, 0.5, "no stiffness sweep in the result", ha="center", va="center",
                transform=ax.transAxes)
    ax.set_xlabel("K [N·m/rad]")
    ax.set_ylabel(f"{idx} per joint [{_UNITS.get(idx, '')}]")
    ax.set_title(f"{idx}(K) per joint")
    ax.grid(True, which="both", alpha=0.3)
    # The comparison of spring sets.
    ax = fig.add_subplot(grid[2, 1])
    labels: List[str] = []
    values: List[float] = []
    for label, entry in res.comparison.items():
        v = (entry.get("indices") or {}).get(idx)
        if isinstance(v, (int, float)):
            labels.append(label)
            values.append(float(v))
    bars = ax.bar(range(len(values)), values, color=["C2" if lab == "optimal" else "C0"
                                                      for lab in labels])
    ax.set_xticks(range(len(labels)))
    ax.set_xticklabels(labels, rotation=20, fontsize="small")
    ax.set_ylabel(f"{idx} [{_UNITS.get(idx, '')}]")
    ax.set_title("spring sets compared")
    for bar, v in zip(bars, values):
        ax.annotate(f"{v:.3g}", (bar.get_x() + bar.get_width() / 2, v), ha="center",
                    va="bottom", fontsize="x-small")
    saving = res.savings_vs_rigid
    fig.suptitle(title or ("springtune result" + (f": {100 * saving:.1f} % less {idx} than rigid"
                                                  if isinstance(saving, (int, float)) else "")))
    return fig


def execution(ex: Execution, telemetry: Optional[Telemetry] = None,
              title: Optional[str] = None) -> Any:
    """A Figure of an execution: its measured J1, J2 and JT beside the predicted ones (log
    scale) and its telemetry: the measured q against the reference q_d and the motor currents
    over time. ``telemetry`` defaults to the execution's own, read from the daemon it came from
    (an execution that has not run, or one built by hand, shows the indices only)."""
    Figure = _matplotlib()
    import numpy as np

    if telemetry is None and getattr(ex, "_client", None) is not None and ex.status in (
            "completed", "aborted"):
        telemetry = ex.telemetry()

    panels = 3 if telemetry is not None and len(telemetry.raw.get("t") or []) else 1
    fig = _figure(Figure, (11, 3.5 * panels))
    ax = fig.add_subplot(panels, 1, 1)
    keys = [k for k in ("J1", "J2", "JT")
            if isinstance(ex.measured.get(k), (int, float)) or
            isinstance(ex.predicted.get(k), (int, float))]
    x = np.arange(len(keys))
    measured = [_num(ex.measured.get(k)) for k in keys]
    predicted = [_num(ex.predicted.get(k)) for k in keys]
    ax.bar(x - 0.2, predicted, 0.4, label="predicted", color="C0")
    ax.bar(x + 0.2, measured, 0.4, label="measured", color="C1")
    ax.set_xticks(x)
    ax.set_xticklabels([f"{k} [{_UNITS[k]}]" for k in keys])
    if any(v > 0 for v in measured + predicted):
        ax.set_yscale("log")
    ax.legend(loc="best")
    springs = ex.springs.get("set", "")
    ax.set_title(f"execution {ex.id} on {ex.driver}: {ex.status}"
                 + (f", springs {springs}" if springs else ""))
    if panels == 3 and telemetry is not None:
        t = np.asarray(telemetry.t, dtype=float)
        ax = fig.add_subplot(panels, 1, 2)
        for j, q in enumerate(_rows(telemetry.q)):
            line, = ax.plot(t, q, label=f"q{j + 1} measured")
            ref = _rows(telemetry.q_d)
            if j < len(ref) and len(ref[j]) == len(t):
                ax.plot(t, ref[j], "--", color=line.get_color(), label=f"q{j + 1} reference")
        ax.set_ylabel("q [rad]")
        ax.legend(loc="best", fontsize="small", ncol=2)
        ax.grid(True, alpha=0.3)
        ax = fig.add_subplot(panels, 1, 3)
        for j, i in enumerate(_rows(telemetry.current)):
            ax.plot(t, i, label=f"i{j + 1}")
        ax.set_ylabel("current [A]")
        ax.set_xlabel("t [s]")
        ax.legend(loc="best", fontsize="small")
        ax.grid(True, alpha=0.3)
    if title:
        fig.suptitle(title)
    return fig


def _num(v: Any) -> float:
    return float(v) if isinstance(v, (int, float)) else 0.0


def _rows(a: Any) -> Sequence[Any]:
    import numpy as np

    if a is None:
        return []
    return [np.asarray(r, dtype=float) for r in a]
