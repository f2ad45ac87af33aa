"""The client's exceptions: the daemon's error document as an exception, a failed job, and a
daemon that cannot be reached."""

from typing import Any, Dict, Optional


class ApiError(Exception):
    """An error answer of the daemon (every 4xx/5xx), or an error the client found itself.

    Attributes mirror the contract's error document ``{"error": {"code", "message", "path"}}``:
    ``status`` (the HTTP status, 0 when no answer came), ``code`` (``invalid_value``,
    ``forbidden``, ...), ``message`` (for a human) and ``path`` (a JSON pointer to the field to
    blame, or ``None``). ``document`` is the whole answer as parsed.
    """

    def __init__(self, status: int, code: str, message: str, path: Optional[str] = None,
                 document: Optional[Dict[str, Any]] = None) -> None:
        self.status = status
        self.code = code
        self.message = message
        self.path = path
        self.document: Dict[str, Any] = document or {}
        where = f" (at {path})" if path else ""
        prefix = f"HTTP {status} " if status else ""
        super().__init__(f"{prefix}{code}: {message}{where}")


class JobFailed(ApiError):
    """Raised by :meth:`Client.wait` (and :meth:`Client.result`) when a job ends ``failed`` or
    ``cancelled``: ``code``/``message``/``path`` are the job's error (``infeasible``,
    ``time_limit``, ``worker_crashed``, ..., or ``cancelled``), ``job_id`` the job, ``job`` its
    status document."""

    def __init__(self, job_id: str, code: str, message: str, path: Optional[str] = None,
                 job: Optional[Dict[str, Any]] = None) -> None:
        super().__init__(0, code, message, path, job)
        self.job_id = job_id
        self.job: Dict[str, Any] = job or {}


class ConnectionFailed(ApiError):
    """The daemon could not be reached: the message names the URL and what to check."""

    def __init__(self, url: str, reason: str) -> None:
        message = (f"cannot reach springtuned at {url}: {reason}. Check that the daemon runs "
                   f"(springtuned --listen HOST:PORT prints the address it bound), that the URL's "
                   f"host and port are that address, and that no firewall or proxy is in the way")
        super().__init__(0, "connection_failed", message)
        self.url = url


class Timeout(ApiError):
    """A wait passed its time limit; the job or execution may still finish later."""

    def __init__(self, what: str, seconds: float) -> None:
        super().__init__(0, "timeout", f"{what} did not finish within {seconds:g} s")
