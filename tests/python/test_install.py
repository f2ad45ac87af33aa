"""The package installs offline from a clean copy of client/python into a venv that sees the
system's numpy and matplotlib (python3 -m venv --system-site-packages; pip install
--no-build-isolation), and imports from there, typed (py.typed)."""

import os
import shutil
import subprocess
import sys

from conftest import SOURCE_DIR


def run(args, **kwargs):
    out = subprocess.run(args, capture_output=True, timeout=170, **kwargs)
    assert out.returncode == 0, (args, out.stdout.decode(), out.stderr.decode())
    return out.stdout.decode()


def test_a_venv_install_from_a_clean_copy_works_and_imports(tmp_path):
    source = tmp_path / "python"
    shutil.copytree(os.path.join(SOURCE_DIR, "client", "python"), source,
                    ignore=shutil.ignore_patterns("__pycache__", "*.egg-info", "build"))
    venv = tmp_path / "V"
    run([sys.executable, "-m", "venv", "--system-site-packages", str(venv)])
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "PIP_INDEX_URL")}
    env["PIP_NO_INDEX"] = "1"  # offline: nothing may come from a package index
    env["PIP_DISABLE_PIP_VERSION_CHECK"] = "1"
    run([str(venv / "bin" / "pip"), "install", "--no-build-isolation", str(source)], env=env,
        cwd=str(tmp_path))
    shutil.rmtree(source)  # the installed package must not need its source
    out = run([str(venv / "bin" / "python"), "-c",
               "import os, springtune, springtune.plot, numpy\n"
               "print(springtune.__file__)\n"
               "print(os.path.exists(os.path.join(os.path.dirname(springtune.__file__), "
               "'py.typed')))\n"
               "print(springtune.Client('http://127.0.0.1:1').url)\n"], env=env, cwd="/")
    lines = out.splitlines()
    assert lines[0].startswith(str(venv)), lines
    assert lines[1] == "True"
    assert lines[2] == "http://127.0.0.1:1"


def test_the_package_version_is_the_projects():
    import re
    import springtune
    with open(os.path.join(SOURCE_DIR, "CMakeLists.txt")) as f:
        project = re.search(r"project\(springtune VERSION ([0-9.]+)", f.read()).group(1)
    with open(os.path.join(SOURCE_DIR, "client", "python", "pyproject.toml")) as f:
        pyproject = re.search(r'^version = "([^"]+)"', f.read(), re.M).group(1)
    assert springtune.__version__ == pyproject == project
