#!/usr/bin/env bash
# The ProDG protocol with the offline chain (no LLM) through `vilain eval --offline`, on each
# domain, with the annotated boxes and with ColorDetector's: one markdown row per run (default
# rules; the paper's rules give the same numbers here). Results go to target/offline-eval/.
#
#   cargo build --release -p vilain-cli
#   python3 -m venv .venv && .venv/bin/pip install opencv-python-headless numpy   # --boxes color
#   bash bench/offline_eval.sh [REPEAT]        # default 10, as the paper
set -euo pipefail
cd "$(dirname "$0")/.."
repeat="${1:-10}"
bin="${VILAIN:-target/release/vilain}"
export VILAIN_PYTHON="${VILAIN_PYTHON:-$PWD/.venv/bin/python}"
export PYTHONPATH="$PWD/python${PYTHONPATH:+:$PYTHONPATH}"
echo "| domain | boxes | R_syntax | R_plan | R_part (O) | R_part (I) | R_part (G) | R_all | wall s |"
echo "|---|---|---|---|---|---|---|---|---|"
for boxes in annotated color; do
  for domain in cooking blocksworld hanoi; do
    out="target/offline-eval/$boxes-$domain"
    rm -rf "$out"; mkdir -p target/offline-eval
    t0=$(date +%s.%N)
    "$bin" eval --offline --boxes "$boxes" --data data/prodg --domain "$domain" --repeat "$repeat" \
      --json --out "$out" > "$out.json" 2> "$out.log" || { echo "| $domain | $boxes | failed: see $out.log |"; continue; }
    t1=$(date +%s.%N)
    python3 - "$out.json" "$domain" "$boxes" "$t0" "$t1" <<'PY'
import json, sys
s = json.load(open(sys.argv[1]))
m = s["steps"][0]["default"]["metrics"]
keys = ["r_syntax", "r_plan", "r_part_objects", "r_part_init", "r_part_goal", "r_all"]
print(f"| {sys.argv[2]} | {sys.argv[3]} | " + " | ".join(f"{m[k]:.2f}" for k in keys) + f" | {float(sys.argv[5]) - float(sys.argv[4]):.1f} |")
PY
  done
done
