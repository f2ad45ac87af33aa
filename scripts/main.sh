#!/usr/bin/env bash
# The main job: set up, build, and solve the paper's examples with `springtune solve`,
# printing each result's springs and indices (the full result documents go to out/).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
mkdir -p out
for task in examples/*.json; do
  name=$(basename "$task" .json)
  ./build/client/springtune solve "$task" > "out/$name.result.json"
  echo "== $task -> out/$name.result.json"
  python3 - "out/$name.result.json" <<'PY'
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
if "sinusoid_objective" in s:
    print(f"   optimised: {s['status']}, {s['harmonics']} harmonics, {s['iterations']} iterations,"
          f" {s['time_ms']:.0f} ms; {100 * (1 - s['objective'] / s['sinusoid_objective']):.1f} %"
          f" less {d['index']} than the best sinusoid")
PY
done
