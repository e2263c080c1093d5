#!/usr/bin/env bash
# vilain's main job on a shipped ProDG example (default: hanoi, problem 4):
#   1. check the domain and problem (located diagnostics),
#   2. plan it with the embedded planner and write the plan,
#   3. validate the plan with the independent validator,
#   4. interpret the scene image and the instruction into a new problem, plan it and validate
#      the plan, with no LLM configured: the offline chain (ColorDetector boxes from the image,
#      the initial state from their geometry, the goal from the instruction grammar), from the
#      `vilain` command and then in one Python call (vilain.Interpreter);
#   5. with an LLM configured (OPENAI_BASE_URL / OPENAI_MODEL, see README), the LLM writes it
#      from the annotated boxes, with corrective re-prompting.
# Usage: bash scripts/main.sh [DOMAIN_DIR [N]]   e.g. bash scripts/main.sh data/prodg/blocksworld 3
# (default: hanoi problem 4)
set -euo pipefail
cd "$(dirname "$0")/.."

dir=${1:-data/prodg/hanoi}
n=${2:-4}
name=$(basename "$dir")
domain=$dir/domain.pddl
problem=$dir/problems/problem$n.pddl
out=${VILAIN_OUT:-target/main-job}
mkdir -p "$out"

cargo build --release --locked --quiet -p vilain-cli --bin vilain
vilain=target/release/vilain

echo "== vilain check $domain $problem"
"$vilain" check "$domain" "$problem"
echo "== vilain plan (plan written to $out/plan)"
"$vilain" plan "$domain" "$problem" --plan-file "$out/plan"
echo "== vilain validate"
"$vilain" validate "$domain" "$problem" "$out/plan"

# The detector is the wheel's `vilain.models` with its `vision` extra (OpenCV, never torch), in
# a venv under target/, at the versions of requirements/dev.lock (the ones the tests ran on).
# pip builds the wheel from this checkout (maturin, cargo's incremental release build).
venv=target/vision-venv
[ -x "$venv/bin/python" ] || python3 -m venv "$venv"
echo "== installing this checkout's wheel with its vision extra into $venv"
PIP_CONSTRAINT="$PWD/requirements/dev.lock" "$venv/bin/pip" install --quiet --disable-pip-version-check ".[vision]"
# ColorDetector finds the coloured blocks, disks and pegs, and cooking's vegetables, bowl and
# knife; the kitchen's counter, board and grippers are the knowledge file's [[fixture]] boxes.
scene=(--image "$dir/observations/problem$n.jpg")
echo "== vilain interpret ${scene[*]} --offline (ColorDetector, geometry, instruction grammar; no LLM, no weights)"
VILAIN_PYTHON="$PWD/$venv/bin/python" "$vilain" interpret --offline \
  --domain "$domain" --knowledge "knowledge/$name.toml" "${scene[@]}" \
  --instruction "$(cat "$dir/instructions/problem$n.txt")" --out "$out/offline"
echo "== vilain validate (the offline plan, against the offline problem)"
"$vilain" validate "$domain" "$out/offline/problem.pddl" "$out/offline/plan"
echo "== Python: vilain.Interpreter(domain, knowledge).interpret(scene, instruction), one call, nothing configured"
"$venv/bin/python" - "$domain" "knowledge/$name.toml" "${scene[1]}" "$dir/instructions/problem$n.txt" <<'PY'
import sys
from pathlib import Path

import vilain

domain, knowledge, scene, instruction = sys.argv[1:]
out = vilain.Interpreter(Path(domain), Path(knowledge)).interpret(Path(scene), Path(instruction).read_text())
for p in out.provenance:
    print(p)
print(out.verdict, "validated" if out.valid else "NOT validated")
print(out.plan.to_ipc() if out.plan else out.feedback, end="")
sys.exit(0 if out.valid else 1)
PY

if [ -n "${OPENAI_MODEL:-}" ] && { [ -n "${OPENAI_BASE_URL:-}" ] || [ -n "${OPENAI_API_KEY:-}" ]; }; then
  echo "== vilain interpret (LLM: ${OPENAI_MODEL})"
  "$vilain" interpret --domain "$domain" --knowledge "knowledge/$name.toml" \
    --detections "$dir/annotated_bboxes/problem$n.json" \
    --instruction "$(cat "$dir/instructions/problem$n.txt")" \
    --exclude-example "problem$n" --out "$out/interpret"
else
  echo "== vilain interpret with an LLM: skipped, none configured (set OPENAI_BASE_URL and OPENAI_MODEL, or OPENAI_API_KEY and OPENAI_MODEL)"
fi
