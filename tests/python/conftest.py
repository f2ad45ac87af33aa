"""Fixtures of the Python client's tests: the real springtuned on 127.0.0.1:0 (its bound address
read from its first stdout line, its log in a file shown when a test fails), a token-protected
one, and springtune-sim-arm processes. The binaries come from the environment ctest sets
(SPRINGTUNED, SPRINGTUNE_SIM_ARM, SPRINGTUNE_CLI); the package from SPRINGTUNE_SOURCE_DIR's
client/python."""

import os
import select
import signal
import subprocess
import sys
import tempfile
import time
from typing import Dict, Iterator, List, Optional

import pytest

SOURCE_DIR = os.environ.get("SPRINGTUNE_SOURCE_DIR") or os.path.abspath(
    os.path.join(os.path.dirname(__file__), "..", ".."))
sys.path.insert(0, os.path.join(SOURCE_DIR, "client", "python"))

import springtune  # noqa: E402


def _die_with_parent() -> None:
    """In the child: SIGKILL when pytest dies (a ctest timeout leaves no daemon behind)."""
    try:
        import ctypes
        ctypes.CDLL("libc.so.6", use_errno=True).prctl(1, signal.SIGKILL)  # PR_SET_PDEATHSIG
    except OSError:
        pass


def binary(name: str) -> str:
    path = os.environ.get(name)
    if not path or not os.access(path, os.X_OK):
        pytest.fail(f"${name} must name the built binary (ctest sets it; got {path!r})")
    return path


def example(name: str) -> str:
    return os.path.join(SOURCE_DIR, "examples", name)


class Daemon:
    """springtuned as a child process with its own data folder."""

    def __init__(self, data: str, args: Optional[List[str]] = None) -> None:
        self.data = data
        self.log_path = os.path.join(data, "springtuned.log")
        log = open(self.log_path, "ab")
        self.proc = subprocess.Popen(
            [binary("SPRINGTUNED"), "--listen", "127.0.0.1:0", "--data", data] + (args or []),
            stdout=subprocess.PIPE, stderr=log, stdin=subprocess.DEVNULL,
            preexec_fn=_die_with_parent)
        log.close()
        line = b""
        deadline = time.monotonic() + 20
        while not line.endswith(b"\n") and time.monotonic() < deadline:
            ready, _, _ = select.select([self.proc.stdout], [], [], 0.1)
            if ready:
                chunk = os.read(self.proc.stdout.fileno(), 256)
                if not chunk:
                    break
                line += chunk
        prefix = b"springtuned listening on "
        if prefix not in line:
            self.stop()
            raise RuntimeError(f"springtuned did not start: {line!r}\n{self.log()}")
        self.url = line.split(prefix, 1)[1].split(b"\n", 1)[0].decode().strip()

    def log(self) -> str:
        try:
            with open(self.log_path, encoding="utf-8", errors="replace") as f:
                return f.read()
        except OSError:
            return ""

    def stop(self) -> None:
        if self.proc.poll() is None:
            self.proc.send_signal(signal.SIGTERM)
            try:
                self.proc.wait(timeout=10)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait(timeout=10)
        if self.proc.stdout:
            self.proc.stdout.close()


class SimArm:
    """springtune-sim-arm as a child process, its output in a log file."""

    def __init__(self, url: str, name: str, arm: str, log_path: str,
                 extra: Optional[List[str]] = None, token: Optional[str] = None) -> None:
        self.name = name
        self.log_path = log_path
        log = open(log_path, "ab")
        args = [binary("SPRINGTUNE_SIM_ARM"), "--server", url, "--name", name, "--arm", arm]
        if token:
            args += ["--token", token]
        self.proc = subprocess.Popen(args + (extra or []), stdout=log, stderr=log,
                                     stdin=subprocess.DEVNULL, preexec_fn=_die_with_parent)
        log.close()

    def stop(self) -> None:
        if self.proc.poll() is None:
            self.proc.send_signal(signal.SIGTERM)
            try:
                self.proc.wait(timeout=5)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait(timeout=5)


def wait_for_driver(client: "springtune.Client", name: str, seconds: float = 20) -> Dict:
    deadline = time.monotonic() + seconds
    while time.monotonic() < deadline:
        for d in client.drivers():
            if d.get("name") == name:
                return d
        time.sleep(0.05)
    raise AssertionError(f"driver {name} never connected")


@pytest.fixture(scope="session")
def tmp_root() -> Iterator[str]:
    with tempfile.TemporaryDirectory(prefix="springtune-py-") as d:
        yield d


@pytest.fixture(scope="session")
def daemon(tmp_root: str) -> Iterator[Daemon]:
    data = os.path.join(tmp_root, "open")
    os.mkdir(data)
    d = Daemon(data, ["--workers", "2"])
    yield d
    d.stop()


@pytest.fixture(scope="session")
def client(daemon: Daemon) -> "springtune.Client":
    return springtune.Client(daemon.url, timeout=30)


@pytest.fixture(scope="session")
def arm(daemon: Daemon, client: "springtune.Client", tmp_root: str) -> Iterator[SimArm]:
    """An adjustable-spring sim arm of the Table II robot, ``arm-1``."""
    a = SimArm(daemon.url, "arm-1", example("table2_sea_j1.json"),
               os.path.join(tmp_root, "arm-1.log"))
    wait_for_driver(client, "arm-1")
    yield a
    a.stop()


TOKENS = {"reader": "read-token-0123", "submitter": "submit-token-4567",
          "driver": "driver-token-89ab"}


@pytest.fixture(scope="session")
def secure_daemon(tmp_root: str) -> Iterator[Daemon]:
    data = os.path.join(tmp_root, "secure")
    os.mkdir(data)
    tokens = os.path.join(tmp_root, "tokens")
    with open(tokens, "w") as f:
        f.write("# the test's tokens\n")
        f.write(f"{TOKENS['reader']} read\n{TOKENS['submitter']} submit\n"
                f"{TOKENS['driver']} driver\n")
    d = Daemon(data, ["--workers", "1", "--tokens", tokens])
    yield d
    d.stop()


@pytest.hookimpl(hookwrapper=True)
def pytest_runtest_makereport(item, call):  # type: ignore[no-untyped-def]
    """Shows the daemons' logs under a failed test."""
    outcome = yield
    report = outcome.get_result()
    if report.when == "call" and report.failed:
        for name in ("daemon", "secure_daemon"):
            d = item.funcargs.get(name)
            if isinstance(d, Daemon):
                report.sections.append((f"{name} log (tail)", d.log()[-6000:]))
