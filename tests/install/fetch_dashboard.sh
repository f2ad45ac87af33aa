#!/bin/sh
# install_consumer.cmake's check of an installed springtuned: start PREFIX/bin/springtuned on
# 127.0.0.1:0 with no --dashboard (it must find share/springtune/dashboard by itself), fetch GET /
# into OUT, stop the daemon. Usage: fetch_dashboard.sh PREFIX WORK OUT
set -u
prefix=$1 work=$2 out=$3
mkdir -p "$work/data"
"$prefix/bin/springtuned" --listen 127.0.0.1:0 --data "$work/data" --workers 0 \
  > "$work/address" 2> "$work/springtuned.log" &
pid=$!
for _ in $(seq 100); do
  grep -q listening "$work/address" 2>/dev/null && break
  sleep 0.1
done
url=$(sed -n 's/.*listening on //p' "$work/address")
curl -fsS "$url/" > "$out"
rc=$?
kill "$pid"
wait "$pid" 2>/dev/null
[ $rc -eq 0 ] || cat "$work/springtuned.log" >&2
exit $rc
