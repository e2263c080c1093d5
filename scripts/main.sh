#!/usr/bin/env bash
# vilain's main job on a shipped ProDG example (default: cooking, problem 1):
#   1. check the domain and problem (located diagnostics),
#   2. plan it with the embedded planner and write the plan,
#   3. validate the plan with the independent validator,
#   4. if an LLM is configured (OPENAI_BASE_URL / OPENAI_MODEL, see README), interpret the
#      instruction and the annotated boxes into a new problem and plan it.
# Usage: bash scripts/main.sh [DOMAIN_DIR [N]]   e.g. bash scripts/main.sh data/prodg/hanoi 3
set -euo pipefail
cd "$(dirname "$0")/.."

dir=${1:-data/prodg/cooking}
n=${2:-1}
name=$(basename "$dir")
domain=$dir/domain.pddl
problem=$dir/problems/problem$n.pddl
out=${VILAIN_OUT:-target/main-job}
mkdir -p "$out"

cargo build --release --quiet -p vilain-cli --bin vilain
vilain=target/release/vilain

echo "== vilain check $domain $problem"
"$vilain" check "$domain" "$problem"
echo "== vilain plan (plan written to $out/plan)"
"$vilain" plan "$domain" "$problem" --plan-file "$out/plan"
echo "== vilain validate"
"$vilain" validate "$domain" "$problem" "$out/plan"

if [ -n "${OPENAI_MODEL:-}" ] && { [ -n "${OPENAI_BASE_URL:-}" ] || [ -n "${OPENAI_API_KEY:-}" ]; }; then
  echo "== vilain interpret (LLM: ${OPENAI_MODEL})"
  "$vilain" interpret --domain "$domain" --knowledge "knowledge/$name.toml" \
    --detections "$dir/annotated_bboxes/problem$n.json" \
    --instruction "$(cat "$dir/instructions/problem$n.txt")" \
    --exclude-example "problem$n" --out "$out/interpret"
else
  echo "== vilain interpret: skipped, no LLM configured (set OPENAI_BASE_URL and OPENAI_MODEL, or OPENAI_API_KEY and OPENAI_MODEL)"
fi
