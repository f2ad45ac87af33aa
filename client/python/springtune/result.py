"""The daemon's documents as Python objects: a job, its result (the contract's result document,
sample arrays as numpy arrays when numpy is installed), an execution on an arm and its telemetry.
Each keeps the document it came from as ``.raw``."""

from typing import Any, Dict, List, Optional, Sequence, Union

try:
    import numpy as _np
except ImportError:  # arrays stay lists of lists
    _np = None

Array = Any  # numpy.ndarray when numpy is installed, else a (nested) list of floats


def as_array(value: Any) -> Array:
    """``value`` (a list, or a list of per-joint lists) as a float numpy array when numpy is
    installed (``None`` entries become NaN), else unchanged."""
    if _np is None or value is None:
        return value
    try:
        return _np.array(value, dtype=float)
    except (TypeError, ValueError):
        return _np.array([_np.array(v, dtype=float) for v in value], dtype=object)


def _full(x: Any) -> str:
    """A number as ``%.17g`` (the CLI's CSV cells), empty for anything else."""
    if isinstance(x, bool) or not isinstance(x, (int, float)):
        return ""
    return "%.17g" % float(x)


def joint_columns(names: Any, n: int) -> List[str]:
    """Column suffixes per joint as the CLI writes them: ``1..n`` for a planar arm (joint names
    ``joint1``, ``joint2``, ...), else ``_`` and the URDF joint name."""
    columns: List[str] = []
    generic = True
    for j in range(n):
        name = names[j] if isinstance(names, list) and j < len(names) and isinstance(
            names[j], str) else ""
        if name != f"joint{j + 1}":
            generic = False
        columns.append(name)
    return [str(j + 1) if generic or not c else "_" + c for j, c in enumerate(columns)]


def series_csv(t: Sequence[Any], series: Sequence[Any], joints: Sequence[str]) -> str:
    """Joint-major sample arrays as CSV columns after ``t`` (the CLI's SeriesCsv): ``series`` is
    ``[(prefix, rows), ...]``; empty or missing rows are left out."""
    header = ["t"]
    columns: List[Sequence[Any]] = []
    for prefix, rows in series:
        if not isinstance(rows, list) or not rows:
            continue
        for j, row in enumerate(rows):
            header.append(prefix + (joints[j] if j < len(joints) else str(j + 1)))
            columns.append(row)
    lines = [",".join(header)]
    for k in range(len(t) if isinstance(t, list) else 0):
        cells = [_full(t[k])]
        for column in columns:
            cells.append(_full(column[k]) if isinstance(column, list) and k < len(column) else "")
        lines.append(",".join(cells))
    return "\n".join(lines) + "\n"


class Job:
    """A job as the daemon reports it: ``.id``, ``.status``, ``.progress`` (the latest solver
    iteration, ``{}`` before the first), ``.error`` (when failed), ``.raw`` (the document)."""

    def __init__(self, raw: Dict[str, Any]) -> None:
        self.raw: Dict[str, Any] = raw or {}

    @property
    def id(self) -> str:
        """The job's id."""
        return str(self.raw.get("id", ""))

    @property
    def status(self) -> str:
        """``queued``, ``running``, ``succeeded``, ``failed`` or ``cancelled``."""
        return str(self.raw.get("status", ""))

    @property
    def progress(self) -> Dict[str, Any]:
        """``{"harmonics", "iteration", "objective", "infeasibility"}`` or ``{}``."""
        return self.raw.get("progress") or {}

    @property
    def error(self) -> Optional[Dict[str, Any]]:
        """The job's error ``{"code", "message", "path"}`` when it failed, else ``None``."""
        return self.raw.get("error")

    def __repr__(self) -> str:
        return f"Job(id={self.id!r}, status={self.status!r})"


class Trajectory:
    """The result's uniform samples of one period: ``period`` (s), ``t`` (N), and joint-major
    ``q``, ``qd``, ``qdd``, ``theta`` (the motor angle), ``tau`` (the motor torque), each
    ``(joints, N)``; numpy arrays when numpy is installed."""

    def __init__(self, raw: Dict[str, Any]) -> None:
        self.raw: Dict[str, Any] = raw or {}
        self.period: Optional[float] = self.raw.get("period")
        self.t: Array = as_array(self.raw.get("t"))
        self.q: Array = as_array(self.raw.get("q"))
        self.qd: Array = as_array(self.raw.get("qd"))
        self.qdd: Array = as_array(self.raw.get("qdd"))
        self.theta: Array = as_array(self.raw.get("theta"))
        self.tau: Array = as_array(self.raw.get("tau"))

    @property
    def joints(self) -> int:
        """The number of joints."""
        return len(self.raw.get("q") or [])

    def __repr__(self) -> str:
        return f"Trajectory(joints={self.joints}, samples={len(self.raw.get('t') or [])})"


class Result:
    """A solved job's result document (contract.md "Result document").

    ``stiffness`` / ``preload`` (per joint at the optimum; ``preload`` ``None`` for SEA),
    ``indices`` (``{"J1", "J2", "JT"}`` of the whole arm), ``savings_vs_rigid``,
    ``comparison`` (a dict by label: ``optimal``, ``rigid``, ``stiffness_min``,
    ``stiffness_max``, ``catalogue``, ``sinusoid`` where present), ``trajectory``
    (:class:`Trajectory`), ``joint_names``, ``warnings``, ``solver``, ``raw`` (the document).
    """

    def __init__(self, raw: Dict[str, Any], job_id: Optional[str] = None) -> None:
        self.raw: Dict[str, Any] = raw or {}
        self.job_id = job_id
        self.trajectory = Trajectory(self.raw.get("trajectory") or {})
        self.comparison: Dict[str, Dict[str, Any]] = {
            e.get("label"): e for e in self.raw.get("comparison") or [] if isinstance(e, dict)}

    @property
    def stiffness(self) -> List[Optional[float]]:
        """The optimal stiffness per joint, N·m/rad (``None``: rigid)."""
        return self.raw.get("stiffness")  # type: ignore[return-value]

    @property
    def preload(self) -> Optional[List[float]]:
        """The optimal preload per joint (PEA), rad; ``None`` for a SEA."""
        return self.raw.get("preload")

    @property
    def indices(self) -> Dict[str, Optional[float]]:
        """J1 (W²·s), J2 (N²·m²·s) and JT (J) of the whole arm at the optimum."""
        return self.raw.get("indices") or {}

    @property
    def savings_vs_rigid(self) -> Optional[float]:
        """1 − J(optimal)/J(rigid) for the optimised index."""
        return self.raw.get("savings_vs_rigid")

    @property
    def joint_names(self) -> List[str]:
        """The joints' names (URDF names, or ``joint1``, ``joint2``, ... for a planar arm)."""
        names = self.raw.get("joint_names")
        if isinstance(names, list):
            return names
        return [f"joint{j + 1}" for j in range(self.trajectory.joints)]

    @property
    def warnings(self) -> List[str]:
        """What looks implausible in the task or the result (possibly empty)."""
        return self.raw.get("warnings") or []

    @property
    def solver(self) -> Dict[str, Any]:
        """The solver's summary: ``status``, ``iterations``, ``time_ms``, ..."""
        return self.raw.get("solver") or {}

    @property
    def stiffness_sweep(self) -> List[Dict[str, Array]]:
        """Per joint, J(K) on a log grid of K: ``{"stiffness", "J1", "J2", "JT"}`` as arrays
        (the paper's Fig. 3), empty when the task asked for none."""
        return [{k: as_array(v) for k, v in joint.items()}
                for joint in self.raw.get("stiffness_sweep") or []]

    def csv(self) -> str:
        """The trajectory as CSV text, the columns of ``springtune ... --format csv``:
        ``t,q1..qn,qd1..qdn,qdd1..qddn,theta1..thetan,tau1..taun`` (URDF robots: ``q_NAME``)."""
        traj = self.raw.get("trajectory") or {}
        q = traj.get("q")
        joints = joint_columns(self.raw.get("joint_names"), len(q) if isinstance(q, list) else 0)
        return series_csv(traj.get("t"), [(p, traj.get(p)) for p in
                                          ("q", "qd", "qdd", "theta", "tau")], joints)

    def to_csv(self, path: Union[str, Any]) -> None:
        """Writes :meth:`csv` to ``path``."""
        with open(path, "w", encoding="utf-8", newline="") as f:
            f.write(self.csv())

    def __repr__(self) -> str:
        return (f"Result(stiffness={self.stiffness}, savings_vs_rigid={self.savings_vs_rigid}, "
                f"indices={self.indices})")


class Execution:
    """A run of a job on an arm (``GET /v1/executions/{eid}``): ``.id``, ``.job``, ``.driver``,
    ``.status`` (``dispatched``, ``running``, ``completed``, ``refused``, ``aborted``),
    ``.reason``, ``.report`` (``measured``/``predicted`` indices, ``i_rms``, ... once
    completed), ``.springs`` (the set it ran), ``.predicted``, ``.raw``."""

    def __init__(self, raw: Dict[str, Any], client: Optional[Any] = None) -> None:
        self.raw: Dict[str, Any] = raw or {}
        self._client = client

    def telemetry(self) -> "Telemetry":
        """The execution's telemetry, read from the daemon it came from
        (:meth:`Client.telemetry`)."""
        if self._client is None:
            raise ValueError("this Execution was not read from a daemon: use "
                             "Client.telemetry(execution_id)")
        return self._client.telemetry(self.id)  # type: ignore[no-any-return]

    @property
    def id(self) -> str:
        """The execution's id."""
        return str(self.raw.get("id", ""))

    @property
    def job(self) -> str:
        """The job it runs."""
        return str(self.raw.get("job", ""))

    @property
    def driver(self) -> str:
        """The arm's name."""
        return str(self.raw.get("driver", ""))

    @property
    def status(self) -> str:
        """``dispatched``, ``running``, ``completed``, ``refused`` or ``aborted``."""
        return str(self.raw.get("status", ""))

    @property
    def reason(self) -> Optional[str]:
        """Why it was refused or aborted (starts with the driver's code)."""
        return self.raw.get("reason")

    @property
    def report(self) -> Optional[Dict[str, Any]]:
        """The arm's report once completed (``measured``, ``predicted``, ``i_rms``,
        ``tracking_error``, ``waypoint_distance``), else ``None``."""
        return self.raw.get("report")

    @property
    def measured(self) -> Dict[str, Optional[float]]:
        """The measured ``{"J1", "J2", "JT"}`` (``{}`` before the report)."""
        return (self.report or {}).get("measured") or {}

    @property
    def predicted(self) -> Dict[str, Optional[float]]:
        """The predicted ``{"J1", "J2", "JT"}`` for the springs it ran."""
        return self.raw.get("predicted") or (self.report or {}).get("predicted") or {}

    @property
    def springs(self) -> Dict[str, Any]:
        """``{"set": "optimal" | "rigid" | ... | "custom", "springs": [...]}``."""
        return self.raw.get("springs") or {}

    def csv(self) -> str:
        """Measured against predicted as CSV, as ``springtune execution EID --format csv``:
        ``index,measured,predicted`` and a row each for J1, J2 and JT."""
        report = self.report or {}
        measured = report.get("measured") or {}
        predicted = self.raw.get("predicted") or {}
        rows = ["index,measured,predicted"] + [
            f"{k},{_full(measured.get(k))},{_full(predicted.get(k))}" for k in ("J1", "J2", "JT")]
        return "\n".join(rows) + "\n"

    def __repr__(self) -> str:
        return f"Execution(id={self.id!r}, status={self.status!r}, driver={self.driver!r})"


class Telemetry:
    """An execution's telemetry: ``t`` and joint-major ``q``, ``theta``, ``current``, ``q_d``,
    ``theta_d``, ``tau_d``, ``tau`` (numpy arrays when numpy is installed; the reference arrays
    are empty where the arm did not send them), ``.raw``."""

    FIELDS = ("q", "theta", "current", "q_d", "theta_d", "tau_d", "tau")

    def __init__(self, raw: Dict[str, Any]) -> None:
        self.raw: Dict[str, Any] = raw or {}
        self.execution: str = str(self.raw.get("execution", ""))
        self.t: Array = as_array(self.raw.get("t") or [])
        self.q: Array = as_array(self.raw.get("q") or [])
        self.theta: Array = as_array(self.raw.get("theta") or [])
        self.current: Array = as_array(self.raw.get("current") or [])
        self.q_d: Array = as_array(self.raw.get("q_d") or [])
        self.theta_d: Array = as_array(self.raw.get("theta_d") or [])
        self.tau_d: Array = as_array(self.raw.get("tau_d") or [])
        self.tau: Array = as_array(self.raw.get("tau") or [])

    def csv(self) -> str:
        """The samples as CSV, as ``springtune telemetry EID --csv``:
        ``t,q1..,theta1..,current1..,q_d1..,theta_d1..,tau_d1..,tau1..`` (empty series left out)."""
        q = self.raw.get("q") or []
        joints = [str(j + 1) for j in range(len(q))]
        return series_csv(self.raw.get("t") or [], [(f, self.raw.get(f)) for f in self.FIELDS],
                          joints)

    def __repr__(self) -> str:
        return f"Telemetry(execution={self.execution!r}, samples={len(self.raw.get('t') or [])})"
