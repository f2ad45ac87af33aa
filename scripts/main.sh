#!/usr/bin/env bash
# The main job: set up, build, start the daemon springtuned on 127.0.0.1:8080 with its embedded
# store (out/daemon/), submit the paper's examples through the client (`springtune submit
# --wait`), and print each result's springs and indices (the full result documents go to out/).
# The daemon is stopped (SIGTERM) at the end, unless SPRINGTUNE_KEEP=1 keeps it serving (and
# its dashboard at http://ADDRESS/) until Ctrl-C. SPRINGTUNE_LISTEN picks another address.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh main
mkdir -p out/daemon
listen="${SPRINGTUNE_LISTEN:-127.0.0.1:8080}"
server="http://$listen"

./build/server/springtuned --listen "$listen" --data out/daemon > out/daemon/address 2> out/daemon/springtuned.log &
daemon=$!
trap 'kill -TERM $daemon 2>/dev/null; wait $daemon 2>/dev/null || true' EXIT
for _ in $(seq 100); do
  grep -q listening out/daemon/address 2>/dev/null && break
  kill -0 $daemon 2>/dev/null || { cat out/daemon/springtuned.log; exit 1; }
  sleep 0.1
done
cat out/daemon/address
./build/client/springtune health --server "$server"
# The dashboard is served from the build tree; say so, or why not.
if curl -fsS -o /dev/null "$server/"; then
  echo "dashboard: $server/ ($(curl -fsS "$server/assets/examples/index.json" | grep -c '"file"') examples)"
else
  echo "dashboard: not served ($(curl -sS "$server/"))"
fi

for task in examples/*.json; do
  name=$(basename "$task" .json)
  # The job's progress lines (one per state change and solver iteration) go to a log.
  ./build/client/springtune submit "$task" --wait --server "$server" \
    > "out/$name.result.json" 2> "out/$name.progress.log"
  echo "== $task -> out/$name.result.json ($(grep -c iteration "out/$name.progress.log" || true) progress events)"
  /usr/bin/python3 - "out/$name.result.json" <<'PY'
import json, sys
d = json.load(open(sys.argv[1]))
fmt = lambda v: "rigid" if v is None else f"{v:.4g}"
print(f"   index {d['index']} ({d['actuator']}): stiffness", [fmt(k) for k in d["stiffness"]],
      "preload", None if d["preload"] is None else [f"{p:.4g}" for p in d["preload"]])
for e in d["comparison"]:
    idx = e["indices"]
    cells = "  ".join(f"{k}={'-' if idx[k] is None else f'{idx[k]:.4g}'}" for k in ("J1", "J2", "JT"))
    print(f"   {e['label']:<14} {cells}")
print(f"   savings vs rigid: {100 * d['savings_vs_rigid']:.1f} %")
s = d["solver"]
if s.get("sinusoid_objective") is not None:
    print(f"   optimised: {s['status']}, {s['harmonics']} harmonics, {s['iterations']} iterations,"
          f" {s['time_ms']:.0f} ms; {100 * (1 - s['objective'] / s['sinusoid_objective']):.1f} %"
          f" less {d['index']} than the best sinusoid")
elif "sinusoid_objective" in s:
    print(f"   optimised: {s['status']}, {s['harmonics']} harmonics, {s['iterations']} iterations,"
          f" {s['time_ms']:.0f} ms; no sinusoid meets this task")
PY
done
echo "== the daemon's last jobs (springtune list, newest first)"
./build/client/springtune list --server "$server" --limit 12 > out/jobs.json
/usr/bin/python3 - out/jobs.json <<'PY'
import datetime, json, sys
for j in json.load(open(sys.argv[1]))["jobs"]:
    t = datetime.datetime.fromtimestamp(j["created_ms"] / 1000).strftime("%H:%M:%S")
    saved = "" if j.get("savings_vs_rigid") is None else f"{100 * j['savings_vs_rigid']:.1f} % saved"
    print(f"   {j['id'][:12]}  {j['status']:<10} {t}  {j['index']} {j['trajectory']:<8} {saved:>13}"
          f"  {(j['name'] or '')[:44]}")
PY
if [ "${SPRINGTUNE_KEEP:-0}" = 1 ]; then
  echo "== springtuned keeps serving on $server (dashboard: $server/); Ctrl-C stops it"
  wait $daemon || true
fi
