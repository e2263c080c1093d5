#!/usr/bin/env bash
# vilain's main job on a shipped ProDG example (default: hanoi, problem 4):
#   1. check the domain and problem (located diagnostics),
#   2. plan it with the embedded planner and write the plan,
#   3. validate the plan with the independent validator,
#   4. interpret the scene image and the instruction into a new problem, plan it and validate
#      the plan: with no LLM configured, the offline chain (ColorDetector boxes from the image,
#      the initial state from their geometry, the goal from the instruction grammar); with an
#      LLM configured (OPENAI_BASE_URL / OPENAI_MODEL, see README), the LLM writes it from the
#      annotated boxes, with corrective re-prompting.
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

# The detector needs OpenCV (the light `vision` extra, never torch): a venv under target/.
venv=target/vision-venv
# tomli: the knowledge-file reader of vilain.models before Python 3.11 (tomllib).
if ! "$venv/bin/python" -c "import cv2, numpy; import sys; sys.version_info >= (3, 11) or __import__('tomli')" 2>/dev/null; then
  echo "== installing opencv-python-headless, numpy (and tomli before Python 3.11) into $venv (once)"
  python3 -m venv "$venv"
  # The versions of requirements/dev.lock, the ones the tests ran on.
  "$venv/bin/pip" install --quiet --disable-pip-version-check --constraint requirements/dev.lock \
    opencv-python-headless numpy "tomli; python_version < '3.11'"
fi
# ColorDetector finds coloured blocks, disks and pegs; cooking's vegetables and tools need a
# neural detector, so cooking uses its annotated boxes here.
if [ "$name" = cooking ]; then
  scene=(--detections "$dir/annotated_bboxes/problem$n.json")
else
  scene=(--image "$dir/observations/problem$n.jpg")
fi
echo "== vilain interpret ${scene[*]} --offline (ColorDetector, geometry, instruction grammar; no LLM, no weights)"
VILAIN_PYTHON="$PWD/$venv/bin/python" PYTHONPATH="$PWD/python" "$vilain" interpret --offline \
  --domain "$domain" --knowledge "knowledge/$name.toml" "${scene[@]}" \
  --instruction "$(cat "$dir/instructions/problem$n.txt")" --out "$out/offline"
echo "== vilain validate (the offline plan, against the offline problem)"
"$vilain" validate "$domain" "$out/offline/problem.pddl" "$out/offline/plan"

if [ -n "${OPENAI_MODEL:-}" ] && { [ -n "${OPENAI_BASE_URL:-}" ] || [ -n "${OPENAI_API_KEY:-}" ]; }; then
  echo "== vilain interpret (LLM: ${OPENAI_MODEL})"
  "$vilain" interpret --domain "$domain" --knowledge "knowledge/$name.toml" \
    --detections "$dir/annotated_bboxes/problem$n.json" \
    --instruction "$(cat "$dir/instructions/problem$n.txt")" \
    --exclude-example "problem$n" --out "$out/interpret"
else
  echo "== vilain interpret with an LLM: skipped, none configured (set OPENAI_BASE_URL and OPENAI_MODEL, or OPENAI_API_KEY and OPENAI_MODEL)"
fi
