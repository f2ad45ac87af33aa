#!/usr/bin/env bash
# The main job: set up, build, start the daemon springtuned on 127.0.0.1:8080 with its embedded
# store (out/daemon/), submit the paper's examples through the client (`springtune submit`,
# `watch`), and print each result's summary (`springtune result --format summary`; the full
# result documents go to out/).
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
  # The job's progress lines (one per state change and solver iteration) go to a log; the
  # result document to out/, and the product's own summary of it to the terminal.
  id=$(./build/client/springtune submit "$task" --server "$server" --format json |
    sed -n 's/^ *"id": "\([0-9a-f]*\)".*/\1/p')
  ./build/client/springtune watch "$id" --server "$server" > /dev/null 2> "out/$name.progress.log" || true
  ./build/client/springtune result "$id" --server "$server" --format json > "out/$name.result.json"
  echo "== $task -> out/$name.result.json ($(grep -c iteration "out/$name.progress.log" || true) progress events)"
  ./build/client/springtune result "$id" --server "$server" --format summary | sed 's/^/   /'
done
echo "== the daemon's last jobs (springtune list, newest first)"
./build/client/springtune list --server "$server" --limit 12 --format json > out/jobs.json
./build/client/springtune list --server "$server" --limit 12 --format summary | sed 's/^/   /'
if [ "${SPRINGTUNE_KEEP:-0}" = 1 ]; then
  echo "== springtuned keeps serving on $server (dashboard: $server/); Ctrl-C stops it"
  wait $daemon || true
fi
