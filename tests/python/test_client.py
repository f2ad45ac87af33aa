"""The Python client against the real springtuned on loopback: every call, results equal to the
C++ CLI's `springtune solve` to the last digit, the error paths, progress over SSE, cancel, a
failed job, roles, the arm calls against a real sim arm, plots and the CSV."""

import copy
import io
import json
import os
import subprocess
import sys
import time
import urllib.request

import pytest

import springtune
from conftest import TOKENS, binary, example

np = pytest.importorskip("numpy")


def read_json(path):
    with open(path, encoding="utf-8") as f:
        return json.load(f)


def without_times(result):
    result = copy.deepcopy(result)
    for key in ("time_ms", "optimizer_time_ms"):
        result.get("solver", {}).pop(key, None)
    return result


def cli(*args):
    out = subprocess.run([binary("SPRINGTUNE_CLI")] + list(args), capture_output=True,
                         timeout=120)
    return out.returncode, out.stdout.decode(), out.stderr.decode()


def cli_solve(task_file):
    code, out, err = cli("solve", "--format", "json", task_file)
    assert code == 0, err
    return json.loads(out)


def slow_task(time_limit):
    """An optimisation that runs for seconds (tests/server/daemon_client.hpp's SlowTask)."""
    task = read_json(example("three_link_optimize.json"))
    optimize = task["trajectory"]["optimize"]
    optimize.pop("max_harmonics", None)
    optimize["harmonics"] = 12
    optimize["solver"] = {"tolerance": 1e-12, "max_iterations": 100000,
                          "time_limit": time_limit}
    task["index"] = "J1"
    return task


# --- the daemon --------------------------------------------------------------------------

def test_the_default_url_is_springtune_server_as_for_the_cli(monkeypatch):
    monkeypatch.setenv("SPRINGTUNE_SERVER", "http://127.0.0.1:9")
    assert springtune.Client().url == "http://127.0.0.1:9"
    monkeypatch.delenv("SPRINGTUNE_SERVER")
    assert springtune.Client().url == "http://127.0.0.1:8080"
    assert springtune.Client("127.0.0.1:7/").url == "http://127.0.0.1:7"


def test_the_same_idempotency_key_returns_the_same_job(client):
    task = read_json(example("table2_sea_j2.json"))
    first = client.submit(task, idempotency_key="py-key-1")
    assert client.submit(task, idempotency_key="py-key-1").id == first.id
    assert client.submit(task).id != first.id


def test_health_whoami_and_openapi(client):
    health = client.health()
    assert health["status"] == "ok"
    assert health["workers"] == 2
    assert client.whoami() == {"auth": False, "roles": ["admin"]}
    assert client.openapi()["openapi"].startswith("3.")


def test_a_daemon_that_is_not_there_names_the_url_and_what_to_check(tmp_path):
    import socket
    s = socket.socket()
    s.bind(("127.0.0.1", 0))
    port = s.getsockname()[1]
    s.close()  # nothing listens there now
    url = f"http://127.0.0.1:{port}"
    with pytest.raises(springtune.ConnectionFailed) as e:
        springtune.Client(url, timeout=5).health()
    assert url in e.value.message
    assert "connection refused" in e.value.message
    assert "springtuned" in e.value.message and "host and port" in e.value.message
    assert isinstance(e.value, springtune.ApiError) and e.value.code == "connection_failed"


# --- jobs ----------------------------------------------------------------------------------

@pytest.mark.parametrize("name", ["table2_sea_j1.json", "pea_vertical.json",
                                  "table3_sea_j2_optimize.json"])
def test_a_submitted_task_solves_to_the_clis_result_to_the_last_digit(client, name):
    job = client.submit(read_json(example(name)))
    assert job.status == "queued" and job.id
    res = client.wait(job.id, progress=False, timeout=120)
    assert isinstance(res, springtune.Result)
    assert without_times(res.raw) == without_times(cli_solve(example(name)))
    # Every number's digits as the daemon wrote them equal the CLI's.
    as_text = dict(parse_float=str, parse_int=str)
    with urllib.request.urlopen(client.url + "/v1/jobs/" + job.id, timeout=30) as r:
        daemon_text = json.loads(r.read(), **as_text)["result"]
    code, out, err = cli("solve", "--format", "json", example(name))
    assert without_times(daemon_text) == without_times(json.loads(out, **as_text))
    # The same numbers through the typed accessors.
    assert res.stiffness == res.raw["stiffness"]
    assert res.indices["J2"] == res.raw["indices"]["J2"]
    assert res.savings_vs_rigid == res.raw["savings_vs_rigid"]


def test_a_task_file_has_its_urdf_file_inlined(client):
    path = example("urdf_table2_sea_j2.json")
    job = client.submit(path)
    res = client.wait(job.id, progress=False, timeout=120)
    assert without_times(res.raw) == without_times(cli_solve(path))
    submitted = client.task(job.id)
    assert "urdf_file" not in submitted["robot"]
    assert submitted["robot"]["urdf"].lstrip().startswith("<")
    assert res.joint_names == res.raw["joint_names"]


def test_status_result_jobs_and_task(client):
    task = read_json(example("table2_sea_j2.json"))
    job = client.submit(task)
    res = client.wait(job.id, progress=False, timeout=60)
    status = client.status(job.id)
    assert status.status == "succeeded" and status.id == job.id
    assert status.raw["result"] == res.raw
    assert client.result(job.id).raw == res.raw
    assert client.task(job.id) == task
    listed = client.jobs(limit=50)
    assert listed[0]["id"] == job.id  # newest first
    assert listed[0]["status"] == "succeeded"
    assert listed[0]["savings_vs_rigid"] == res.savings_vs_rigid
    assert len(client.jobs(limit=1)) == 1
    page = client.jobs_page(limit=1)
    if "next" in page:
        older = client.jobs(limit=1, before=page["next"])
        assert older and older[0]["id"] != job.id


def test_the_result_as_arrays(client):
    res = client.wait(client.submit(example("table2_sea_j1.json")).id, progress=False,
                      timeout=60)
    traj = res.trajectory
    n = len(res.raw["trajectory"]["t"])
    assert isinstance(traj.t, np.ndarray) and traj.t.shape == (n,)
    for field in ("q", "qd", "qdd", "theta", "tau"):
        a = getattr(traj, field)
        assert isinstance(a, np.ndarray) and a.shape == (2, n), field
        assert a.tolist() == res.raw["trajectory"][field]  # joint-major, every digit
    assert traj.period == res.raw["trajectory"]["period"]
    assert set(res.comparison) >= {"optimal", "rigid", "stiffness_min", "stiffness_max",
                                   "catalogue"}
    rigid = res.comparison["rigid"]
    assert rigid["label"] == "rigid"
    j1 = res.indices["J1"]
    assert res.savings_vs_rigid == pytest.approx(1 - j1 / rigid["indices"]["J1"], rel=1e-9)
    assert res.preload is None
    assert len(res.stiffness_sweep) == 2 and isinstance(res.stiffness_sweep[0]["J1"],
                                                        np.ndarray)


@pytest.mark.parametrize("name", ["table2_sea_j1.json", "urdf_three_dof_fourier.json"])
def test_to_csv_writes_the_clis_columns_byte_for_byte(client, tmp_path, name):
    res = client.wait(client.submit(example(name)).id, progress=False, timeout=60)
    path = tmp_path / "traj.csv"
    res.to_csv(path)
    code, out, err = cli("solve", "--format", "csv", example(name))
    assert code == 0, err
    assert path.read_text() == out
    header = out.split("\n", 1)[0].split(",")
    n = len(res.raw["trajectory"]["q"])
    assert len(header) == 1 + 5 * n
    if name.startswith("urdf"):
        assert header[1] == "q_" + res.joint_names[0]
    else:
        assert header[:3] == ["t", "q1", "q2"] and header[-1] == "tau2"


def test_an_invalid_task_raises_api_error_with_its_path(client):
    task = read_json(example("table2_sea_j1.json"))
    task["actuator"]["joints"][1]["stiffness"]["min"] = 2.0  # above max
    with pytest.raises(springtune.ApiError) as e:
        client.submit(task)
    assert e.value.status == 400
    assert e.value.code == "invalid_value"
    assert e.value.path.startswith("/actuator/joints/1/stiffness")
    assert e.value.message
    task = read_json(example("table2_sea_j1.json"))
    task["robot"]["links"][0]["lenght"] = 0.1
    with pytest.raises(springtune.ApiError) as e:
        client.submit(task)
    assert (e.value.status, e.value.code, e.value.path) == (
        400, "unknown_field", "/robot/links/0/lenght")
    assert "length" in e.value.message  # the closest name suggested
    with pytest.raises(springtune.ApiError) as e:
        client.status("no-such-job")
    assert (e.value.status, e.value.code) == (404, "not_found")


def test_a_missing_urdf_file_is_reported_at_its_path(client, tmp_path):
    task = read_json(example("urdf_table2_sea_j2.json"))
    task["robot"]["urdf_file"] = "missing.urdf"
    path = tmp_path / "task.json"
    path.write_text(json.dumps(task))
    with pytest.raises(springtune.ApiError) as e:
        client.submit(str(path))
    assert e.value.code == "io_error" and e.value.path == "/robot/urdf_file"
    assert "missing.urdf" in e.value.message


def test_a_failed_job_raises_job_failed(client):
    task = read_json(example("pick_and_place_cartesian.json"))
    task["trajectory"]["optimize"]["waypoints"][1]["point"] = [1.5, 1.5]  # out of reach
    job = client.submit(task)
    with pytest.raises(springtune.JobFailed) as e:
        client.wait(job.id, progress=False, timeout=60)
    assert isinstance(e.value, springtune.ApiError)
    assert e.value.code == "infeasible"
    assert e.value.path.startswith("/trajectory/optimize/waypoints/1")
    assert e.value.job_id == job.id
    assert client.status(job.id).status == "failed"
    with pytest.raises(springtune.JobFailed):
        client.result(job.id)


def test_sse_progress_is_seen_and_shown_on_a_terminal(client, monkeypatch, capsys):
    task = slow_task(1.5)  # iterates for 1.5 s, then succeeds with the best so far
    events = []
    monkeypatch.setattr(sys.stderr, "isatty", lambda: True)
    res = client.wait(client.submit(task).id, progress=True, timeout=120,
                      on_event=lambda e, d: events.append((e, d)))
    kinds = [e for e, _ in events]
    assert kinds[0] == "state"
    assert events[-1][0] == "state" and events[-1][1]["status"] == "succeeded"
    progress = [d for e, d in events if e == "progress"]
    assert progress, kinds
    assert {"harmonics", "iteration", "objective", "infeasibility"} <= set(progress[0])
    assert res.solver["iterations"] > 0
    err = capsys.readouterr().err
    assert "it=" in err  # the bar's (or line's) iteration


def test_the_line_display_without_tqdm(monkeypatch):
    import builtins
    from springtune.progress import ProgressDisplay
    real_import = builtins.__import__

    def no_tqdm(name, *args, **kwargs):
        if name == "tqdm":
            raise ImportError("no tqdm")
        return real_import(name, *args, **kwargs)

    monkeypatch.setattr(builtins, "__import__", no_tqdm)
    buffer = io.StringIO()
    monkeypatch.setattr(sys, "stderr", buffer)
    d = ProgressDisplay("abc")
    d.update("progress", {"harmonics": 1, "iteration": 3, "objective": 0.5,
                          "infeasibility": 0.0})
    d.close()
    assert "job abc: h=1 it=3 J=0.5" in buffer.getvalue()


def test_cancel(client):
    job = client.submit(slow_task(60))
    deadline = time.monotonic() + 30
    for event, data in client.events(job.id, timeout=30):
        if event == "progress" or time.monotonic() > deadline:
            break
    cancelled = client.cancel(job.id)
    assert cancelled.status == "cancelled"
    with pytest.raises(springtune.JobFailed) as e:
        client.wait(job.id, progress=False, timeout=30)
    assert e.value.code == "cancelled"
    with pytest.raises(springtune.ApiError) as e:
        client.cancel(job.id)
    assert (e.value.status, e.value.code) == (409, "conflict")


def test_a_wait_past_its_timeout_raises_timeout(client):
    job = client.submit(slow_task(30))
    t0 = time.monotonic()
    with pytest.raises(springtune.Timeout):
        client.wait(job.id, progress=False, timeout=0.5)
    assert time.monotonic() - t0 < 5
    client.cancel(job.id)


def test_roles_a_read_token_cannot_submit(secure_daemon):
    task = read_json(example("table2_sea_j2.json"))
    reader = springtune.Client(secure_daemon.url, token=TOKENS["reader"])
    with pytest.raises(springtune.ApiError) as e:
        reader.submit(task)
    assert (e.value.status, e.value.code) == (403, "forbidden")
    assert reader.whoami() == {"auth": True, "roles": ["read"]}
    with pytest.raises(springtune.ApiError) as e:
        springtune.Client(secure_daemon.url, token="").jobs()
    assert (e.value.status, e.value.code) == (401, "unauthorized")
    submitter = springtune.Client(secure_daemon.url, token=TOKENS["submitter"])
    job = submitter.submit(task)
    res = reader.wait(job.id, progress=False, timeout=60)  # read may follow the events
    assert res.stiffness == reader.result(job.id).stiffness
    assert reader.health()["status"] == "ok"
    assert reader.drivers() == []
    with pytest.raises(springtune.ApiError) as e:
        reader.dispatch(job.id, driver="arm-1")
    assert (e.value.status, e.value.code) == (403, "forbidden")
    with pytest.raises(springtune.ApiError) as e:
        reader.cancel(job.id)
    assert e.value.status == 403


# --- arms ------------------------------------------------------------------------------------

def test_dispatch_to_the_sim_arm_and_read_back(client, arm):
    drivers = client.drivers()
    entry = [d for d in drivers if d["name"] == "arm-1"][0]
    assert entry["joints"] == 2 and entry["actuator"] == "sea"
    job = client.submit(example("table2_sea_j1.json"))
    res = client.wait(job.id, progress=False, timeout=60)
    ex = client.dispatch(job.id, driver="arm-1", cycles=2, springs="optimal")
    assert ex.id and ex.status == "dispatched"
    done = client.wait_execution(ex.id, timeout=90)
    assert done.status == "completed", done.raw
    assert done.job == job.id and done.driver == "arm-1"
    assert done.springs["set"] == "optimal"
    assert done.measured["J1"] == pytest.approx(done.predicted["J1"], rel=0.02)
    assert client.execution(ex.id).raw == done.raw
    assert done.telemetry().raw == client.telemetry(ex.id).raw
    tel = client.telemetry(ex.id)
    assert tel.execution == ex.id
    samples = len(tel.raw["t"])
    assert samples > 100 and tel.t.shape == (samples,)
    assert tel.q.shape == (2, samples) and tel.current.shape == (2, samples)
    assert tel.csv().split("\n", 1)[0].startswith("t,q1,q2,theta1,theta2,current1")
    code, out, err = cli("telemetry", ex.id, "--csv", "--server", client.url)
    assert code == 0, err
    assert tel.csv() == out  # the CLI's columns and digits
    code, out, err = cli("execution", ex.id, "--format", "csv", "--server", client.url)
    assert code == 0, err
    assert done.csv() == out
    # Other springs from the same job; the rigid prediction is the result's own comparison.
    rigid = client.wait_execution(client.dispatch(job.id, "arm-1", 1, "rigid").id, timeout=90)
    assert rigid.status == "completed"
    assert rigid.predicted["J1"] == pytest.approx(res.comparison["rigid"]["indices"]["J1"],
                                                  rel=1e-9)
    custom = [2 * k for k in res.stiffness]
    third = client.wait_execution(client.dispatch(job.id, "arm-1", 1, custom).id, timeout=90)
    assert third.springs["set"] == "custom"
    listed = client.executions(job.id)
    assert [e.id for e in listed] == [third.id, rigid.id, ex.id]  # newest first
    assert client.status(job.id).raw["executions"][0]["id"] == ex.id  # oldest first
    # Refusals as ApiError.
    with pytest.raises(springtune.ApiError) as e:
        client.dispatch(job.id, "arm-1", 1, [1.0])
    assert (e.value.status, e.value.path) == (400, "/springs")
    with pytest.raises(springtune.ApiError) as e:
        client.dispatch(job.id, "no-such-arm", 1)
    assert e.value.status == 404
    with pytest.raises(springtune.ApiError) as e:
        client.execution("no-such-execution")
    assert e.value.status == 404


# --- plots -----------------------------------------------------------------------------------

def non_blank(path):
    import matplotlib.image
    img = matplotlib.image.imread(str(path))
    assert img.ndim == 3 and img.shape[0] > 200 and img.shape[1] > 200
    rgb = img[..., :3]
    # Not one colour: at least 3 % of the pixels differ from the background (white).
    inked = (np.abs(rgb - rgb[0, 0]).sum(axis=2) > 0.1).mean()
    assert inked > 0.03, f"{path}: only {inked:.3%} of the pixels drawn"
    return inked


def test_plots_render_with_agg_to_non_blank_pngs(client, arm, tmp_path):
    import matplotlib
    matplotlib.use("Agg")
    for name in ("table2_sea_j1.json", "pea_vertical.json", "table3_sea_j2_optimize.json"):
        res = client.wait(client.submit(example(name)).id, progress=False, timeout=120)
        fig = springtune.plot.result(res)
        assert len(fig.axes) == 5
        fig.savefig(tmp_path / f"{name}.png", dpi=60)
        non_blank(tmp_path / f"{name}.png")
    job = client.submit(example("table2_sea_j1.json"))
    client.wait(job.id, progress=False, timeout=60)
    ex = client.wait_execution(client.dispatch(job.id, "arm-1", 1).id, timeout=90)
    fig = springtune.plot.execution(ex, client.telemetry(ex.id))
    assert len(fig.axes) == 3
    fig.savefig(tmp_path / "execution.png", dpi=60)
    non_blank(tmp_path / "execution.png")
    fig = springtune.plot.execution(client.execution(ex.id))  # its telemetry read itself
    assert len(fig.axes) == 3
    fig.savefig(tmp_path / "execution-own.png", dpi=60)
    non_blank(tmp_path / "execution-own.png")
    fig = springtune.plot.execution(springtune.Execution(ex.raw))  # no daemon: the bars only
    assert len(fig.axes) == 1
    fig.savefig(tmp_path / "execution-bars.png", dpi=60)
    non_blank(tmp_path / "execution-bars.png")


def test_without_numpy_and_matplotlib_arrays_are_lists_and_plots_say_what_to_install(
        client):
    res = client.wait(client.submit(example("table2_sea_j2.json")).id, progress=False,
                      timeout=60)
    script = (
        "import sys, json\n"
        "sys.modules['numpy'] = None; sys.modules['matplotlib'] = None\n"
        "import springtune\n"
        "res = springtune.Result(json.load(sys.stdin))\n"
        "assert isinstance(res.trajectory.q, list) and len(res.trajectory.q) == 2\n"
        "try:\n"
        "    springtune.plot.result(res)\n"
        "except ImportError as e:\n"
        "    print(e)\n")
    env = dict(os.environ, PYTHONPATH=os.path.dirname(os.path.dirname(springtune.__file__)))
    out = subprocess.run([sys.executable, "-c", script], input=json.dumps(res.raw).encode(),
                         capture_output=True, timeout=60, env=env)
    assert out.returncode == 0, out.stderr.decode()
    assert "needs matplotlib" in out.stdout.decode()
    assert "apt install python3-matplotlib" in out.stdout.decode()


def test_every_public_call_has_a_docstring_and_type_hints():
    import inspect
    missing = []
    for module in (springtune, springtune.plot):
        for name in getattr(module, "__all__", None) or dir(module):
            obj = getattr(module, name)
            if name.startswith("_") or inspect.ismodule(obj):
                continue
            if inspect.isclass(obj) or inspect.isfunction(obj):
                if not inspect.getdoc(obj):
                    missing.append(name)
            if inspect.isfunction(obj) and "return" not in obj.__annotations__:
                missing.append(name + " (return type)")
            if inspect.isclass(obj):
                for member, value in vars(obj).items():
                    if member.startswith("_"):
                        continue
                    target = value.fget if isinstance(value, property) else value
                    if callable(target) and not inspect.getdoc(target):
                        missing.append(f"{name}.{member}")
                    if inspect.isfunction(target) and "return" not in target.__annotations__:
                        missing.append(f"{name}.{member} (return type)")
    assert not missing, missing
    assert os.path.exists(os.path.join(os.path.dirname(springtune.__file__), "py.typed"))
