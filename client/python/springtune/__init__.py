"""springtune: the Python client of the springtune daemon (springtuned).

>>> import springtune
>>> c = springtune.Client("http://127.0.0.1:8080")
>>> job = c.submit("examples/table2_sea_j1.json")
>>> res = c.wait(job.id)
>>> res.stiffness, res.savings_vs_rigid, res.comparison["rigid"]["indices"]["J1"]

HTTP and Server-Sent Events use the standard library alone; numpy (result arrays), matplotlib
(:mod:`springtune.plot`) and tqdm (the progress bar) are used when installed.
"""

from . import plot
from .client import Client, inline_urdf_file, load_task
from .errors import ApiError, ConnectionFailed, JobFailed, Timeout
from .result import Execution, Job, Result, Telemetry, Trajectory

__version__ = "0.1.0"

__all__ = [
    "ApiError", "Client", "ConnectionFailed", "Execution", "Job", "JobFailed", "Result",
    "Telemetry", "Timeout", "Trajectory", "inline_urdf_file", "load_task", "plot",
]
