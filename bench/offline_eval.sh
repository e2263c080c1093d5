#!/usr/bin/env bash
# The ProDG protocol with the offline chain (no LLM) through `vilain eval --offline`, on each
# domain, with the annotated boxes and with ColorDetector's: one markdown row per run (default
# rules; the paper's rules give the same numbers here). Each run's files go to
# $EVAL_OUT/BOXES-DOMAIN (EVAL_OUT defaults to target/offline-eval).
#
#   cargo build --release --locked -p vilain-cli
#   python3 -m venv bench/.venv
#   bench/.venv/bin/pip install -c requirements/dev.lock opencv-python-headless numpy   # --boxes color
#   bash bench/offline_eval.sh [REPEAT]        # default 10, as the paper
#
# VILAIN names the binary (default target/release/vilain), VILAIN_PYTHON the Python that runs
# ColorDetector (default bench/.venv/bin/python).
set -euo pipefail
cd "$(dirname "$0")/.."
repeat="${1:-10}"
bin="${VILAIN:-target/release/vilain}"
export VILAIN_PYTHON="${VILAIN_PYTHON:-$PWD/bench/.venv/bin/python}"
outdir="${EVAL_OUT:-target/offline-eval}"
export PYTHONPATH="$PWD/python${PYTHONPATH:+:$PYTHONPATH}"
echo "| domain | boxes | R_syntax | R_plan | R_part (O) | R_part (I) | R_part (G) | R_all | wall s |"
echo "|---|---|---|---|---|---|---|---|---|"
for boxes in annotated color; do
  for domain in cooking blocksworld hanoi; do
    out="$outdir/$boxes-$domain"
    rm -rf "$out"; mkdir -p "$outdir"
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
