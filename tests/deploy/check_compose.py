"""Checks deploy/'s compose files, env file and unit against the image and the daemon.

    check_compose.py DEPLOY_DIR SPRINGTUNED_HELP_TXT

No compose tool runs here (no engine, no podman-compose): this reads the YAML and checks what
a typo would break at `up` time: the services and their images, secrets and volumes that are
declared, the sim arm's command against springtune-sim-arm's options and the image's files,
the daemon's health dependency, and that every SPRINGTUNED_* variable named in deploy/ is a
flag of `springtuned --help`. Prints each problem; exit 1 if any.
"""
import pathlib
import re
import sys

import yaml

deploy = pathlib.Path(sys.argv[1])
help_text = pathlib.Path(sys.argv[2]).read_text()
known_vars = set(re.findall(r"\$(SPRINGTUNED_[A-Z_]+)", help_text))
problems = []


def problem(text):
    problems.append(text)
    print("check_compose: " + text, file=sys.stderr)


def load(name):
    try:
        return yaml.safe_load((deploy / name).read_text())
    except (OSError, yaml.YAMLError) as e:
        problem(f"{name}: {e}")
        return {}


base = load("compose.yaml")
shared = load("compose.postgres.yaml")
containerfile = (deploy / "Containerfile").read_text()

services = base.get("services", {})
for name in ("springtuned", "sim-arm"):
    if name not in services:
        problem(f"compose.yaml: no service {name}")


def check_service(file, doc, name, svc):
    for secret in svc.get("secrets", []):
        source = secret if isinstance(secret, str) else secret.get("source")
        if source not in base.get("secrets", {}) and source not in doc.get("secrets", {}):
            problem(f"{file}: service {name} uses undeclared secret {source}")
    for volume in svc.get("volumes", []):
        source = volume.split(":")[0] if isinstance(volume, str) else volume.get("source")
        if not source.startswith((".", "/")) and source not in (base.get("volumes") or {}) \
                and source not in (doc.get("volumes") or {}):
            problem(f"{file}: service {name} uses undeclared volume {source}")
    for var in (svc.get("environment") or {}):
        if var.startswith("SPRINGTUNED_") and var not in known_vars:
            problem(f"{file}: service {name} sets {var}, which is no flag of springtuned")
    for dep in (svc.get("depends_on") or {}):
        if dep not in services and dep not in doc.get("services", {}):
            problem(f"{file}: service {name} depends on unknown service {dep}")


for file, doc in (("compose.yaml", base), ("compose.postgres.yaml", shared)):
    for name, svc in (doc.get("services") or {}).items():
        check_service(file, doc, name, svc)

daemon = services.get("springtuned", {})
if "/var/lib/springtune" not in " ".join(map(str, daemon.get("volumes", []))):
    problem("compose.yaml: springtuned keeps no volume at /var/lib/springtune")
if "VOLUME /var/lib/springtune" not in containerfile:
    problem("Containerfile: no VOLUME /var/lib/springtune")
if not any(str(p).endswith(":8080") for p in daemon.get("ports", [])):
    problem("compose.yaml: springtuned does not publish the container's port 8080")
if daemon.get("environment", {}).get("SPRINGTUNED_TOKENS", "").rsplit("/", 1)[-1] not in \
        [s if isinstance(s, str) else s.get("target") for s in daemon.get("secrets", [])]:
    problem("compose.yaml: SPRINGTUNED_TOKENS is not the path of a secret of springtuned")

arm = services.get("sim-arm", {})
command = arm.get("command", [])
if not command or command[0] != "springtune-sim-arm":
    problem("compose.yaml: sim-arm does not run springtune-sim-arm")
sim_options = {"--server", "--name", "--arm", "--token", "--springs", "--spring-tolerance",
               "--stiffness-error", "--noise", "--friction", "--seed", "--telemetry-rate", "--pace"}
for i, arg in enumerate(command[1:], 1):
    if arg.startswith("--") and arg not in sim_options:
        problem(f"compose.yaml: springtune-sim-arm has no option {arg}")
args = dict(zip(command[1::2], command[2::2]))
for required in ("--server", "--name", "--arm"):
    if required not in args:
        problem(f"compose.yaml: springtune-sim-arm needs {required}")
if not args.get("--server", "").startswith("http://springtuned:8080"):
    problem("compose.yaml: the sim arm does not reach the daemon's service at springtuned:8080")
example = args.get("--arm", "").rsplit("/", 1)[-1]
if not (deploy.parent / "examples" / example).is_file():
    problem(f"compose.yaml: --arm names {example}, which is not in examples/")
if "/usr/local/share/springtune/examples" not in containerfile or \
        not args.get("--arm", "").startswith("/usr/local/share/springtune/examples/"):
    problem("compose.yaml: --arm is not a file the image ships (/usr/local/share/springtune/examples)")
if (arm.get("depends_on") or {}).get("springtuned", {}).get("condition") != "service_healthy":
    problem("compose.yaml: sim-arm does not wait for a healthy springtuned")
if not (arm.get("healthcheck") or {}).get("disable"):
    problem("compose.yaml: sim-arm keeps the image's daemon health check")

shared_services = shared.get("services", {})
if "postgres" not in shared_services:
    problem("compose.postgres.yaml: no postgres service")
for name, svc in shared_services.items():
    env = svc.get("environment") or {}
    if name.startswith("springtuned") and not str(env.get("SPRINGTUNED_STORE", "")).startswith(
            ("postgres://", "postgresql://")):
        problem(f"compose.postgres.yaml: {name} has no SPRINGTUNED_STORE=postgres://...")

# Every SPRINGTUNED_* named anywhere in deploy/ is a real flag.
for path in sorted(deploy.iterdir()):
    if path.is_file():
        for var in sorted(set(re.findall(r"\bSPRINGTUNED_[A-Z_]+\b", path.read_text()))):
            if var not in known_vars:
                problem(f"{path.name}: names {var}, which is no flag of springtuned")

sys.exit(1 if problems else 0)
