"""The daemon's HTTP API as Python calls (server/API.md), on the standard library alone.

Every call maps one HTTP request; an error answer raises :class:`ApiError` with the contract's
error document; a daemon that cannot be reached raises :class:`ConnectionFailed` naming the URL.
:meth:`Client.wait` follows the job's Server-Sent Events and shows the solver's progress.
"""

import json
import os
import socket
import sys
import time
import urllib.error
import urllib.parse
import urllib.request
from typing import Any, Callable, Dict, Iterator, List, Optional, Tuple, Union

from .errors import ApiError, ConnectionFailed, JobFailed, Timeout
from .progress import ProgressDisplay
from .result import Execution, Job, Result, Telemetry

TaskLike = Union[Dict[str, Any], str, "os.PathLike[str]"]
SpringsLike = Union[str, List[Any]]

FINAL_JOB_STATES = ("succeeded", "failed", "cancelled")
FINAL_EXECUTION_STATES = ("completed", "refused", "aborted")
_LOOPBACK = ("localhost", "127.0.0.1", "::1")


def load_task(path: Union[str, "os.PathLike[str]"]) -> Dict[str, Any]:
    """Reads a task file as the C++ CLI does: ``"robot": {"urdf_file": PATH}`` (relative to the
    task file's folder) is replaced by the file's text as ``"urdf"``, since the daemon takes only
    inline URDF. Raises :class:`ApiError` (``io_error`` / ``invalid_value`` / ``type_error`` at
    ``/robot/urdf_file``) as the CLI reports them."""
    path = os.fspath(path)
    try:
        with open(path, encoding="utf-8") as f:
            text = f.read()
    except OSError as e:
        raise ApiError(0, "io_error", f"cannot read {path}: {e.strerror}") from e
    try:
        task = json.loads(text)
    except ValueError as e:
        raise ApiError(0, "parse_error", f"{path}: not JSON: {e}") from e
    return inline_urdf_file(task, os.path.dirname(path))


def inline_urdf_file(task: Dict[str, Any], base_dir: str = "") -> Dict[str, Any]:
    """Returns ``task`` with ``/robot/urdf_file`` replaced by ``/robot/urdf`` (the file's text);
    relative paths start at ``base_dir``. A task without one is returned unchanged."""
    where = "/robot/urdf_file"
    robot = task.get("robot") if isinstance(task, dict) else None
    if not isinstance(robot, dict) or "urdf_file" not in robot:
        return task
    file = robot["urdf_file"]
    if not isinstance(file, str):
        raise ApiError(0, "type_error", f"{where}: expected the path of a URDF file (a string)",
                       where)
    if "urdf" in robot:
        raise ApiError(0, "invalid_value", f'{where}: give the URDF either inline ("urdf") or as '
                       'a file ("urdf_file"), not both', where)
    full = file if os.path.isabs(file) or not base_dir else os.path.join(base_dir, file)
    try:
        with open(full, "rb") as f:
            urdf = f.read().decode("utf-8")
    except OSError as e:
        raise ApiError(0, "io_error", f"{where}: cannot read {full}: {e.strerror}", where) from e
    out = dict(task)
    new_robot = {k: v for k, v in robot.items() if k != "urdf_file"}
    new_robot["urdf"] = urdf
    out["robot"] = new_robot
    return out


class Client:
    """A connection to one springtuned.

    ``url`` is the daemon's address (``http://HOST:PORT``, as ``springtuned`` prints it; default
    ``$SPRINGTUNE_SERVER``, else ``http://127.0.0.1:8080``, as the CLI);
    ``token`` the bearer token (default ``$SPRINGTUNE_TOKEN``, none if unset); ``timeout`` the
    seconds one request may take (an event stream's silence may last up to 15 s more: the
    daemon's keep-alive period).
    """

    def __init__(self, url: Optional[str] = None, token: Optional[str] = None,
                 timeout: float = 30) -> None:
        if not url:
            url = os.environ.get("SPRINGTUNE_SERVER") or "http://127.0.0.1:8080"
        if "://" not in url:
            url = "http://" + url
        parts = urllib.parse.urlsplit(url)
        if parts.scheme not in ("http", "https") or not parts.netloc:
            raise ValueError(f"springtune.Client: {url!r} is not an http://HOST:PORT URL")
        self.url = url.rstrip("/")
        self.token = token if token is not None else os.environ.get("SPRINGTUNE_TOKEN") or None
        self.timeout = timeout
        handlers: List[Any] = []
        if parts.hostname in _LOOPBACK or (parts.hostname or "").startswith("127."):
            handlers.append(urllib.request.ProxyHandler({}))  # a proxy never reaches loopback
        self._opener = urllib.request.build_opener(*handlers)

    def __repr__(self) -> str:
        return f"springtune.Client({self.url!r})"

    # --- HTTP -----------------------------------------------------------------------------

    def _open(self, method: str, path: str, body: Optional[bytes] = None,
              headers: Optional[Dict[str, str]] = None, timeout: Optional[float] = None) -> Any:
        request = urllib.request.Request(self.url + path, data=body, method=method)
        request.add_header("Accept", "application/json")
        if body is not None:
            request.add_header("Content-Type", "application/json")
        if self.token:
            request.add_header("Authorization", "Bearer " + self.token)
        for k, v in (headers or {}).items():
            request.add_header(k, v)
        try:
            return self._opener.open(request, timeout=timeout or self.timeout)
        except urllib.error.HTTPError as e:
            raise _api_error(e.code, e.read(), method, path) from None
        except urllib.error.URLError as e:
            reason = e.reason if isinstance(e.reason, str) else _describe(e.reason)
            raise ConnectionFailed(self.url, reason) from None
        except (socket.timeout, TimeoutError) as e:
            raise ConnectionFailed(self.url, f"no answer within {timeout or self.timeout:g} s "
                                   f"({method} {path})") from e
        except (ConnectionError, OSError) as e:
            raise ConnectionFailed(self.url, _describe(e)) from None

    def _request(self, method: str, path: str, document: Any = None, raw_body: bool = False,
                 headers: Optional[Dict[str, str]] = None) -> Any:
        body = None if document is None else json.dumps(document).encode("utf-8")
        with self._open(method, path, body, headers) as response:
            try:
                data = response.read()
            except (socket.timeout, TimeoutError, OSError) as e:
                raise ConnectionFailed(self.url, f"the answer to {method} {path} broke off: "
                                       f"{_describe(e)}") from e
        if raw_body:
            return data
        try:
            return json.loads(data) if data else None
        except ValueError:
            raise ApiError(response.status, "bad_response",
                           f"{method} {path}: the daemon's answer is not JSON") from None

    def request(self, method: str, path: str, document: Any = None) -> Any:
        """Any call of the API: ``method`` and ``path`` (``/v1/...``), an optional JSON body;
        returns the parsed answer. For what this class has no method for."""
        return self._request(method, path, document)

    # --- jobs -----------------------------------------------------------------------------

    def submit(self, task: TaskLike, idempotency_key: Optional[str] = None) -> Job:
        """Submits a task (``POST /v1/jobs``): a task document as a dict, or the path of a task
        file (its ``urdf_file`` inlined, as the CLI does). Returns the queued :class:`Job`
        (``.id``, ``.status``). An invalid task raises :class:`ApiError` (400, with ``code`` and
        ``path`` of the field to blame); nothing is stored then."""
        if isinstance(task, (str, os.PathLike)):
            document = load_task(task)
        elif isinstance(task, dict):
            document = inline_urdf_file(task)
        else:
            raise TypeError("submit: task must be a dict or the path of a task file, not "
                            + type(task).__name__)
        headers = {"Idempotency-Key": idempotency_key} if idempotency_key else None
        return Job(self._request("POST", "/v1/jobs", document, headers=headers))

    def status(self, job_id: str) -> Job:
        """The job's state (``GET /v1/jobs/{id}``): ``.status`` (``queued``, ``running``,
        ``succeeded``, ``failed``, ``cancelled``), ``.progress``, ``.error``, ``.raw``."""
        return Job(self._request("GET", "/v1/jobs/" + _quote(job_id)))

    def result(self, job_id: str) -> Result:
        """The result of a succeeded job as a :class:`Result`. Raises :class:`JobFailed` for a
        failed or cancelled job, and :class:`ApiError` (``code`` ``not_finished``) while it is
        still queued or running (use :meth:`wait`)."""
        job = self.status(job_id)
        return _result_of(job)

    def cancel(self, job_id: str) -> Job:
        """Cancels a queued or running job (``DELETE /v1/jobs/{id}``); returns it ``cancelled``.
        A job already finished raises :class:`ApiError` 409 ``conflict``."""
        return Job(self._request("DELETE", "/v1/jobs/" + _quote(job_id)))

    def jobs(self, limit: int = 50, before: Optional[str] = None) -> List[Dict[str, Any]]:
        """The jobs, newest first (``GET /v1/jobs``): at most ``limit`` (1..1000) summaries
        (``id``, ``status``, ``name``, ``index``, ``savings_vs_rigid``, ...), older than the job
        ``before`` when given (:meth:`jobs_page` also gives the next page's key)."""
        return self.jobs_page(limit, before)["jobs"]

    def jobs_page(self, limit: int = 50, before: Optional[str] = None) -> Dict[str, Any]:
        """One page of the job list as the daemon answers it: ``{"jobs": [...], "next": ID}``
        (``next`` present when a further page may exist: pass it as ``before``)."""
        query = {"limit": str(limit)}
        if before:
            query["before"] = before
        return self._request("GET", "/v1/jobs?" + urllib.parse.urlencode(query))

    def task(self, job_id: str) -> Dict[str, Any]:
        """The task document exactly as it was submitted (``GET /v1/jobs/{id}/task``)."""
        return self._request("GET", "/v1/jobs/" + _quote(job_id) + "/task")

    def events(self, job_id: str, timeout: Optional[float] = None
               ) -> Iterator[Tuple[str, Dict[str, Any]]]:
        """The job's Server-Sent Events (``GET /v1/jobs/{id}/events``) as ``(event, data)``
        pairs: ``state`` (``{"id", "status"}``, with ``error`` when failed) and ``progress``
        (``{"harmonics", "iteration", "objective", "infeasibility"}``). Ends after the final
        state. ``timeout`` bounds the silence between two events (default: the client's plus
        the daemon's 15 s keep-alive)."""
        silence = timeout if timeout is not None else self.timeout + 15
        response = self._open("GET", "/v1/jobs/" + _quote(job_id) + "/events",
                              headers={"Accept": "text/event-stream"}, timeout=silence)
        with response:
            event, data = "message", []  # type: str, List[str]
            while True:
                try:
                    line = response.readline()
                except (socket.timeout, TimeoutError) as e:
                    raise Timeout(f"the event stream of job {job_id} (silent)", silence) from e
                except (OSError, ValueError):
                    return  # the connection broke off: the caller re-reads the job
                if not line:
                    return
                text = line.decode("utf-8").rstrip("\r\n")
                if not text:
                    if data:
                        try:
                            payload = json.loads("\n".join(data))
                        except ValueError:
                            payload = {"text": "\n".join(data)}
                        yield event, payload
                    event, data = "message", []
                elif text.startswith(":"):
                    continue  # keep-alive
                else:
                    field, _, value = text.partition(":")
                    value = value[1:] if value.startswith(" ") else value
                    if field == "event":
                        event = value
                    elif field == "data":
                        data.append(value)

    def wait(self, job_id: str, progress: bool = True, timeout: Optional[float] = None,
             on_event: Optional[Callable[[str, Dict[str, Any]], None]] = None) -> Result:
        """Waits for the job to finish, following its event stream, and returns its
        :class:`Result`. ``progress``: on a terminal (stderr a TTY) a progress bar (tqdm when
        installed, else one updated line) with the iteration and objective. ``timeout``: seconds
        in all (default no limit) before :class:`Timeout`. ``on_event(event, data)`` sees every
        event. A failed or cancelled job raises :class:`JobFailed` with the job's error."""
        deadline = None if timeout is None else time.monotonic() + timeout
        display = ProgressDisplay(job_id) if progress and sys.stderr.isatty() else None
        try:
            while True:
                remaining = None if deadline is None else deadline - time.monotonic()
                if remaining is not None and remaining <= 0:
                    raise Timeout(f"job {job_id}", timeout or 0)
                silence = self.timeout + 15
                if remaining is not None:
                    silence = max(0.1, min(silence, remaining))
                try:
                    for event, data in self.events(job_id, timeout=silence):
                        if on_event is not None:
                            on_event(event, data)
                        if display is not None:
                            display.update(event, data)
                        if event == "state" and data.get("status") in FINAL_JOB_STATES:
                            break
                        if deadline is not None and time.monotonic() >= deadline:
                            raise Timeout(f"job {job_id}", timeout or 0)
                except Timeout:
                    if deadline is not None and time.monotonic() >= deadline:
                        raise Timeout(f"job {job_id}", timeout or 0) from None
                job = self.status(job_id)
                if job.status in FINAL_JOB_STATES:
                    return _result_of(job)
                time.sleep(0.05)  # the stream broke off early: follow it again
        finally:
            if display is not None:
                display.close()

    def executions(self, job_id: str) -> List[Execution]:
        """The job's executions on arms, newest first (``GET /v1/jobs/{id}/executions``)."""
        doc = self._request("GET", "/v1/jobs/" + _quote(job_id) + "/executions")
        return [Execution(e, self) for e in doc.get("executions", [])]

    # --- arms -----------------------------------------------------------------------------

    def dispatch(self, job_id: str, driver: str, cycles: int = 1,
                 springs: SpringsLike = "optimal") -> Execution:
        """Runs a succeeded job on a connected arm (``POST /v1/jobs/{id}/dispatch``) for
        ``cycles`` periods with ``springs``: ``"optimal"``, ``"rigid"``, ``"stiffness_min"``,
        ``"stiffness_max"``, ``"catalogue"`` or one spring per joint (``[K, ...]``, ``None`` a
        rigid joint; PEA ``[{"stiffness", "preload"}, ...]``). Returns the ``dispatched``
        :class:`Execution` (``.id``); follow it with :meth:`wait_execution`. The daemon's
        refusals raise :class:`ApiError`: 409 ``conflict`` / ``not_dispatchable`` / ``model`` /
        ``busy``, 404 for an unknown job or driver, 400 at ``/springs``."""
        body = {"driver": driver, "cycles": int(cycles), "springs": springs}
        doc = self._request("POST", "/v1/jobs/" + _quote(job_id) + "/dispatch", body)
        return Execution({"id": doc.get("execution"), "job": job_id, "driver": driver,
                          "status": doc.get("status"), **doc}, self)

    def execution(self, execution_id: str) -> Execution:
        """An execution's state and report (``GET /v1/executions/{eid}``)."""
        return Execution(self._request("GET", "/v1/executions/" + _quote(execution_id)), self)

    def wait_execution(self, execution_id: str, timeout: Optional[float] = 300,
                       poll: float = 0.05) -> Execution:
        """Polls the execution until it is ``completed``, ``refused`` or ``aborted`` and returns
        it (check ``.status``; ``.reason`` says why a run was refused or aborted). ``timeout``:
        seconds before :class:`Timeout` (``None``: no limit)."""
        deadline = None if timeout is None else time.monotonic() + timeout
        while True:
            ex = self.execution(execution_id)
            if ex.status in FINAL_EXECUTION_STATES:
                return ex
            if deadline is not None and time.monotonic() >= deadline:
                raise Timeout(f"execution {execution_id}", timeout or 0)
            time.sleep(poll)

    def telemetry(self, execution_id: str) -> Telemetry:
        """The execution's stored telemetry (``GET /v1/executions/{eid}/telemetry``): ``.t``,
        ``.q``, ``.theta``, ``.current``, ``.q_d``, ``.theta_d``, ``.tau_d``, ``.tau`` (numpy
        arrays when numpy is installed, joint-major)."""
        return Telemetry(self._request("GET", "/v1/executions/" + _quote(execution_id)
                                       + "/telemetry"))

    def drivers(self) -> List[Dict[str, Any]]:
        """The connected arm drivers (``GET /v1/drivers``): ``name``, ``joints``, ``actuator``,
        ``state``, ``springs``, ..."""
        return self._request("GET", "/v1/drivers")

    # --- the daemon -----------------------------------------------------------------------

    def health(self) -> Dict[str, Any]:
        """``GET /healthz``: ``{"status": "ok", "workers", "queued"}`` when the daemon takes
        work; a draining daemon raises :class:`ApiError` 503."""
        return self._request("GET", "/healthz")

    def whoami(self) -> Dict[str, Any]:
        """The roles of the client's token (``GET /v1/whoami``): ``{"auth", "roles"}``."""
        return self._request("GET", "/v1/whoami")

    def openapi(self) -> Dict[str, Any]:
        """The daemon's OpenAPI document (``GET /v1/openapi.json``)."""
        return self._request("GET", "/v1/openapi.json")


def _quote(segment: str) -> str:
    return urllib.parse.quote(str(segment), safe="")


def _describe(e: Any) -> str:
    if isinstance(e, ConnectionRefusedError):
        return "connection refused (nothing listens there)"
    if isinstance(e, socket.gaierror):
        return f"unknown host ({e.strerror})"
    if isinstance(e, (socket.timeout, TimeoutError)):
        return "timed out"
    return str(e) or type(e).__name__


def _api_error(status: int, body: bytes, method: str, path: str) -> ApiError:
    try:
        doc = json.loads(body) if body else {}
    except ValueError:
        doc = {}
    err = doc.get("error") if isinstance(doc, dict) else None
    if isinstance(err, dict):
        return ApiError(status, str(err.get("code", "error")), str(err.get("message", "")),
                        err.get("path"), doc)
    text = body.decode("utf-8", "replace").strip()[:200] if body else ""
    code = {401: "unauthorized", 403: "forbidden", 404: "not_found", 503: "unavailable"}.get(
        status, "http_error")
    return ApiError(status, code, f"{method} {path}: {text or 'HTTP ' + str(status)}", None,
                    doc if isinstance(doc, dict) else {})


def _result_of(job: Job) -> Result:
    if job.status == "succeeded":
        return Result(job.raw.get("result") or {}, job_id=job.id)
    if job.status == "failed":
        err = job.error or {}
        raise JobFailed(job.id, str(err.get("code", "failed")),
                        str(err.get("message", "the job failed")), err.get("path"), job.raw)
    if job.status == "cancelled":
        raise JobFailed(job.id, "cancelled", f"job {job.id} was cancelled", None, job.raw)
    raise ApiError(0, "not_finished", f"job {job.id} is {job.status}: no result yet "
                   "(Client.wait waits for it)", None, job.raw)
