#!/usr/bin/env bash
# The deployment tests (issue 7, deploy/): build the container image and run the real
# containers with podman, check the systemd unit and the compose files.
#
#   deploy_test.sh tools|image|containers|unit|compose
#
# tools       podman, runc, debootstrap, root and overlay storage are there (else FAIL, saying
#             what to install: these tests never skip)
# image       deploy/base-image.sh (reused when its inputs are unchanged), then podman build
# containers  the daemon with a token file and a named volume on 127.0.0.1:RANDOM, healthy, as
#             a non-root user; a sim arm container connects to the published port; a job
#             submitted from the host succeeds, is dispatched and its execution completes; the
#             job and the execution survive a restart and a new container on the same volume
# unit        systemd-analyze verify deploy/springtuned.service
# compose     compose.yaml and compose.postgres.yaml parse and agree with the image and the
#             daemon's flags; every SPRINGTUNED_* the deploy files name is a real flag
#
# Environment (tests/deploy/CMakeLists.txt sets it): SOURCE_DIR, WORK_DIR, SPRINGTUNE_CLI,
# SPRINGTUNED. Podman is configured by files written under WORK_DIR (runc, cgroupfs, overlay
# storage, lowered ulimits, its own CNI folder), never by /etc. Images stay in podman's storage
# as the cache of the next run; every container, network, volume and secret made is removed.
set -euo pipefail

step="${1:?usage: deploy_test.sh tools|image|containers|unit|compose}"
: "${SOURCE_DIR:?}" "${WORK_DIR:?}"
IMAGE="${SPRINGTUNE_DEPLOY_IMAGE:-localhost/springtune:test}"
BUILD_CACHE_IMAGE=localhost/springtune-build:cache
ULIMITS=(--ulimit nofile=16384:16384 --ulimit nproc=16384:16384)

log() { printf '[deploy %s %s] %s\n' "$step" "$(date +%T)" "$*" >&2; }
fail() { printf '[deploy %s] FAIL: %s\n' "$step" "$*" >&2; exit 1; }
timed() {  # timed LABEL COMMAND...: runs it, logs its wall time
  local label="$1" start=$SECONDS
  shift
  "$@"
  log "$label: $((SECONDS - start)) s"
}

check_tools() {
  local missing=()
  for tool in podman runc debootstrap; do command -v "$tool" >/dev/null || missing+=("$tool"); done
  if [ ${#missing[@]} -gt 0 ]; then
    fail "missing ${missing[*]}: the deployment tests build and run real containers and need" \
      "podman, runc and debootstrap (apt-get install --no-install-recommends podman runc debootstrap)"
  fi
  [ "$(id -u)" = 0 ] || fail "the deployment tests run podman and debootstrap as root (uid $(id -u) here)"
  grep -qw overlay /proc/filesystems || fail "the kernel has no overlay file system (podman's storage here)"
}

setup_podman() {
  local conf="$WORK_DIR/podman"
  mkdir -p "$conf/cni"
  # The machine's limits (issue 7): no systemd (cgroupfs), runc not crun, the default
  # open-files limit of 1048576 refused. CONTAINERS_CONF replaces /etc's containers.conf.
  cat > "$conf/containers.conf" <<CONF
[containers]
default_ulimits = ["nofile=16384:16384", "nproc=16384:16384"]
[engine]
runtime = "runc"
cgroup_manager = "cgroupfs"
events_logger = "file"
[network]
network_config_dir = "$conf/cni"
CONF
  # The default storage location, so that images (the cache) outlive WORK_DIR.
  cat > "$conf/storage.conf" <<CONF
[storage]
driver = "overlay"
runroot = "/run/containers/storage"
graphroot = "/var/lib/containers/storage"
CONF
  export CONTAINERS_CONF="$conf/containers.conf" CONTAINERS_STORAGE_CONF="$conf/storage.conf"
  PM_CMD=(podman --runtime runc --storage-driver overlay --cgroup-manager cgroupfs --events-backend file)
  export PODMAN="${PM_CMD[*]}"
}
pm() { "${PM_CMD[@]}" "$@"; }

# ---------------------------------------------------------------------------------------------
step_tools() {
  check_tools
  setup_podman
  pm info --format '{{.Host.OCIRuntime.Name}} {{.Store.GraphDriverName}}' > "$WORK_DIR/podman-info.txt" 2>&1 ||
    fail "podman info failed: $(cat "$WORK_DIR/podman-info.txt")"
  read -r runtime driver < "$WORK_DIR/podman-info.txt"
  [ "$runtime" = runc ] || fail "podman's runtime is $runtime, not runc"
  [ "$driver" = overlay ] || fail "podman's storage driver is $driver, not overlay"
  log "podman $(podman --version | awk '{print $3}'), runtime $runtime, storage $driver"
}

step_image() {
  check_tools
  setup_podman
  [ -f "$SOURCE_DIR/server/dashboard/node_modules/uplot/dist/uPlot.esm.js" ] ||
    fail "server/dashboard/node_modules/uplot is missing: run scripts/setup.sh (npm ci) first"
  local base
  base="$(timed "base image" "$SOURCE_DIR/deploy/base-image.sh")" ||
    fail "deploy/base-image.sh could not make the base image"
  log "base image $base"
  local build_log="$WORK_DIR/podman-build.log"
  log "podman build (log: $build_log)"
  local start=$SECONDS
  if ! pm build --format docker "${ULIMITS[@]}" --layers \
      --build-arg BASE="$base" --build-arg JOBS=2 \
      -f "$SOURCE_DIR/deploy/Containerfile" -t "$IMAGE" "$SOURCE_DIR" > "$build_log" 2>&1; then
    tail -n 40 "$build_log" >&2
    fail "podman build failed (the end of $build_log above)"
  fi
  log "podman build: $((SECONDS - start)) s"
  grep -E '^\[[0-9]/[0-9]\] STEP|Hits:|Misses:' "$build_log" | sed 's/^/  /' | cut -c1-110 >&2 || true
  # Tag the build stage so that pruning keeps its layers (the cached apt install) for the
  # next run, then drop the dangling images earlier builds of ours left.
  pm build --format docker "${ULIMITS[@]}" --layers --target build --build-arg BASE="$base" \
    --build-arg JOBS=2 -f "$SOURCE_DIR/deploy/Containerfile" -t "$BUILD_CACHE_IMAGE" \
    "$SOURCE_DIR" > "$WORK_DIR/podman-build-stage.log" 2>&1 || fail "tagging the build stage failed"
  pm image prune -f --filter label=org.springtune.deploy > /dev/null 2>&1 || true
  # The context held the sources only (.containerignore): no build trees, .git or playwright.
  local context
  context="$(pm run --rm --no-healthcheck --network none "$BUILD_CACHE_IMAGE" \
    sh -c 'ls -A /src | tr "\n" " "; echo "| $(ls /src/server/dashboard/node_modules)"')"
  case "$context" in
    *build\ * | *out\ * | *.git\ * | *tests\ * | *playwright*) fail "the build context held more than the sources: $context" ;;
    *"| uplot") ;;
    *) fail "the build context lacks server/dashboard/node_modules/uplot: $context" ;;
  esac
  log "build context: $context"
  local user health
  user="$(pm image inspect "$IMAGE" --format '{{.Config.User}}')"
  health="$(pm image inspect "$IMAGE" --format '{{json .Config.Healthcheck}}')"
  [ "$user" = springtune ] || fail "the image runs as \"$user\", not springtune"
  case "$health" in *healthz* | *health*) ;; *) fail "the image has no health check: $health" ;; esac
  log "image $IMAGE: $(pm image inspect "$IMAGE" --format '{{.Size}}' | awk '{printf "%.0f MB", $1/1e6}'), user $user"
}

# ---------------------------------------------------------------------------------------------
json() {  # json EXPR < document: prints the Python expression over the parsed document `d`
  python3 -c "import json,sys; d=json.load(sys.stdin); print($1)"
}

step_containers() {
  check_tools
  setup_podman
  : "${SPRINGTUNE_CLI:?}"
  pm image exists "$IMAGE" || fail "no image $IMAGE: the test deploy_image builds it"
  # Globals, not locals: the EXIT trap that removes them runs after this function returned.
  id="st-deploy-$$-$RANDOM"
  net="$id-net" vol="$id-data" daemon="$id-daemon" arm="$id-arm"
  tmp="$WORK_DIR/$id"
  mkdir -p "$tmp"
  cleanup() {
    local rc=$?
    if [ $rc -ne 0 ]; then
      for c in "$daemon" "$arm"; do
        pm container exists "$c" 2>/dev/null && { echo "--- logs of $c" >&2; pm logs --tail 40 "$c" >&2 2>&1 || true; }
      done
    fi
    pm rm -f -i -v -t 0 "$arm" "$daemon" "$id-open" > /dev/null 2>&1 || true
    pm volume rm -f "$vol" > /dev/null 2>&1 || true
    pm network rm -f "$net" > /dev/null 2>&1 || true
    pm secret rm "$id-tokens" "$id-arm-token" > /dev/null 2>&1 || true
    rm -rf "$tmp"
    exit $rc
  }
  trap cleanup EXIT

  local admin submit driver
  admin="admin-$(od -An -N12 -tx1 /dev/urandom | tr -d ' \n')"
  submit="submit-$(od -An -N12 -tx1 /dev/urandom | tr -d ' \n')"
  driver="driver-$(od -An -N12 -tx1 /dev/urandom | tr -d ' \n')"
  printf '%s admin\n%s submit\n%s driver\n' "$admin" "$submit" "$driver" > "$tmp/tokens"
  printf '%s\n' "$driver" > "$tmp/arm-token"
  pm secret create "$id-tokens" "$tmp/tokens" > /dev/null
  pm secret create "$id-arm-token" "$tmp/arm-token" > /dev/null
  pm network create "$net" > /dev/null
  pm volume create "$vol" > /dev/null

  # Without a token file the image's daemon (on 0.0.0.0) must refuse, saying why.
  local out rc=0
  out="$(pm run --name "$id-open" --no-healthcheck "$IMAGE" 2>&1)" || rc=$?
  [ $rc -eq 2 ] && grep -q "no token file" <<< "$out" ||
    fail "the daemon without a token file should exit 2 saying so; exit $rc: $out"
  pm rm -f -v "$id-open" > /dev/null
  log "without a token file the daemon refuses to start (exit 2)"

  # The daemon on its own podman network, published on a free loopback port of the host that
  # stays the same across the restart and the new container: the arm, like a lab's driver next
  # to the daemon, reaches it there (a container's address changes when it restarts, and this
  # CNI setup has no DNS for container names).
  local port server
  port="$(python3 -c 'import socket; s=socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')"
  server="http://127.0.0.1:$port"
  start_daemon() {
    pm run -d --name "$daemon" --network "$net" -p "127.0.0.1:$port:8080" \
      --secret "$id-tokens,target=springtune-tokens,uid=10001,mode=0400" \
      -v "$vol:/var/lib/springtune" -e SPRINGTUNED_WORKERS=1 "$IMAGE" --grace 10 > /dev/null
  }
  wait_healthy() {  # the image's own HEALTHCHECK, run by podman (no systemd timers here)
    local i
    for i in $(seq 1 60); do
      pm healthcheck run "$daemon" > /dev/null 2>&1 && return 0
      [ "$(pm inspect "$daemon" --format '{{.State.Running}}')" = true ] || fail "the daemon container exited"
      sleep 1
    done
    fail "the daemon container is not healthy after 60 s"
  }
  daemon_address() {
    [ "$(pm port "$daemon" 8080/tcp)" = "127.0.0.1:$port" ] || fail "the daemon is not published on 127.0.0.1:$port"
  }
  cli() { SPRINGTUNE_SERVER="$server" SPRINGTUNE_TOKEN="$submit" "$SPRINGTUNE_CLI" "$@"; }
  wait_driver() {
    local i
    for i in $(seq 1 60); do
      [ "$(cli drivers 2>/dev/null | json "len([x for x in d if x['name'] == 'arm-1'])" 2>/dev/null)" = 1 ] && return 0
      sleep 1
    done
    fail "the sim arm did not connect within 60 s"
  }

  timed "daemon container started" start_daemon
  timed "daemon healthy" wait_healthy
  daemon_address
  log "daemon on $server"
  local uid health
  uid="$(pm exec "$daemon" id -u)"
  [ "$uid" != 0 ] || fail "the daemon runs as root in the container"
  log "the daemon runs as uid $uid"
  health="$(curl -sf "$server/healthz")" || fail "GET /healthz from the host failed"
  [ "$(json "d['status']" <<< "$health")" = ok ] || fail "/healthz: $health"
  [ "$(curl -s -o /dev/null -w '%{http_code}' "$server/v1/jobs")" = 401 ] ||
    fail "GET /v1/jobs without a token should be 401"

  # The sim arm, from the same image, on the host's network: loopback to the published port.
  pm run -d --name "$arm" --network host --no-healthcheck \
    --secret "$id-arm-token,target=arm-token,uid=10001,mode=0400" \
    -e SPRINGTUNE_TOKEN_FILE=/run/secrets/arm-token "$IMAGE" \
    springtune-sim-arm --server "$server" --name arm-1 \
    --arm /usr/local/share/springtune/examples/table3_sea_j2_optimize.json > /dev/null
  timed "sim arm connected" wait_driver

  # A job from the host, with the submit token.
  local job status eid execution
  job="$(cli submit "$SOURCE_DIR/examples/table3_sea_j2_optimize.json" | json "d['id']")" ||
    fail "submit failed"
  local start=$SECONDS
  cli watch "$job" > "$tmp/watch.json" 2> "$tmp/watch.err" || fail "watch $job failed: $(cat "$tmp/watch.json" "$tmp/watch.err")"
  log "job $job finished in $((SECONDS - start)) s"
  status="$(cli status "$job")"
  [ "$(json "d['status']" <<< "$status")" = succeeded ] || fail "job $job did not succeed: $status"
  json "d['result']['stiffness']" <<< "$status" > "$tmp/stiffness.before"
  log "job $job succeeded, stiffness $(cat "$tmp/stiffness.before")"

  timed "dispatch and execution" cli dispatch "$job" --driver arm-1 --cycles 2 --wait > "$tmp/execution.json" ||
    fail "dispatch to arm-1 failed: $(cat "$tmp/execution.json")"
  eid="$(json "d['id']" < "$tmp/execution.json")"
  [ "$(json "d['status']" < "$tmp/execution.json")" = completed ] ||
    fail "execution $eid did not complete: $(cat "$tmp/execution.json")"
  log "execution $eid completed: measured J2 $(json "d['report']['measured']['J2']" < "$tmp/execution.json")," \
    "predicted $(json "d['report']['predicted']['J2']" < "$tmp/execution.json")"

  check_kept() {  # the job, its result and its execution are still in the store
    status="$(cli status "$job" 2>&1)" || fail "job $job is gone after $1: $status"
    [ "$(json "d['status']" <<< "$status")" = succeeded ] || fail "job $job after $1: $status"
    [ "$(json "d['result']['stiffness']" <<< "$status")" = "$(cat "$tmp/stiffness.before")" ] ||
      fail "the result of $job changed after $1"
    [ "$(json "[e['id'] for e in d['executions']]" <<< "$status")" = "['$eid']" ] ||
      fail "job $job lost its execution after $1: $status"
    execution="$(cli execution "$eid" 2>&1)" || fail "execution $eid is gone after $1: $execution"
    [ "$(json "d['status']" <<< "$execution")" = completed ] && [ "$(json "d['report'] is not None" <<< "$execution")" = True ] ||
      fail "execution $eid after $1: $execution"
    log "after $1: job $job succeeded with its result, execution $eid completed with its report"
  }

  timed "podman restart" pm restart -t 20 "$daemon" > /dev/null
  wait_healthy
  daemon_address
  check_kept "podman restart"
  timed "sim arm reconnected" wait_driver

  # A new container on the same volume: the data live in the volume, not the container.
  pm rm -f -v -t 20 "$daemon" > /dev/null
  start_daemon
  wait_healthy
  daemon_address
  check_kept "a new container on the same volume"
  pm healthcheck run "$daemon" > /dev/null || fail "podman healthcheck run failed"
  [ "$(pm inspect "$daemon" --format '{{.State.Health.Status}}')" = healthy ] ||
    fail "the container is not reported healthy"
  log "podman healthcheck: healthy"
}

# ---------------------------------------------------------------------------------------------
step_unit() {
  : "${SPRINGTUNED:?}"
  command -v systemd-analyze > /dev/null || fail "systemd-analyze is missing (Debian's systemd package)"
  local dir="$WORK_DIR/unit"
  rm -rf "$dir" && mkdir -p "$dir"
  # verify checks that ExecStart's program exists: point it at the build's springtuned.
  sed "s|/usr/local/bin/springtuned|$SPRINGTUNED|g" "$SOURCE_DIR/deploy/springtuned.service" > "$dir/springtuned.service"
  local out
  out="$(SYSTEMD_LOG_LEVEL=notice systemd-analyze verify --man=no "$dir/springtuned.service" 2>&1)" ||
    fail "systemd-analyze verify: $out"
  # verify only warns about unknown or misspelt settings: such a warning is a failure here.
  if grep -v -E 'Failed to (connect|open) |Failed to get .* bus|/run/systemd' <<< "$out" | grep -q .; then
    fail "systemd-analyze verify warned: $out"
  fi
  local key
  for key in User=springtune StateDirectory=springtune NoNewPrivileges=yes ProtectSystem=strict \
      PrivateTmp=yes EnvironmentFile=-/etc/springtune/springtuned.env KillSignal=SIGTERM KillMode=mixed; do
    grep -qx "$key" "$SOURCE_DIR/deploy/springtuned.service" || fail "springtuned.service lacks $key"
  done
  # The stop timeout must leave the daemon its --grace (the unit's SPRINGTUNED_GRACE, or 30 s).
  local grace stop
  grace="$(sed -n 's/^Environment=SPRINGTUNED_GRACE=//p' "$SOURCE_DIR/deploy/springtuned.service")"
  stop="$(sed -n 's/^TimeoutStopSec=//p' "$SOURCE_DIR/deploy/springtuned.service")"
  [ -n "$stop" ] && [ "${stop%s}" -gt "${grace:-30}" ] || fail "TimeoutStopSec=$stop is not above the grace ${grace:-30} s"
  # The hardening, as systemd scores it (0 best, 10 worst; a unit without any scores 9.6; the threshold is in tenths).
  out="$(systemd-analyze security --offline=true --threshold=30 "$dir/springtuned.service" 2>&1)" ||
    fail "systemd-analyze security: exposure above 3.0: $(tail -n 1 <<< "$out")"
  log "springtuned.service verifies; $(tail -n 1 <<< "$out" | sed 's/^→ //'); TimeoutStopSec=$stop > grace ${grace:-30} s"
}

step_compose() {
  : "${SPRINGTUNED:?}"
  # Debian's python3 with python3-yaml (clang-tidy pulls it in), else the first python3.
  local py=python3
  /usr/bin/python3 -c 'import yaml' 2> /dev/null && py=/usr/bin/python3
  "$py" -c 'import yaml' 2> /dev/null ||
    fail "python3 has no yaml module (Debian's python3-yaml) to read the compose files"
  "$SPRINGTUNED" --help > "$WORK_DIR/springtuned-help.txt"
  "$py" "$SOURCE_DIR/tests/deploy/check_compose.py" "$SOURCE_DIR/deploy" "$WORK_DIR/springtuned-help.txt" ||
    fail "the compose files do not agree with the image or the daemon (above)"
  log "compose.yaml and compose.postgres.yaml agree with the image and springtuned --help"
}

mkdir -p "$WORK_DIR"
case "$step" in
  tools) step_tools ;;
  image) step_image ;;
  containers) step_containers ;;
  unit) step_unit ;;
  compose) step_compose ;;
  *) fail "unknown step $step" ;;
esac
