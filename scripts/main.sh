#!/usr/bin/env bash
# vilain's main job on the shipped ProDG example (cooking, problem 1): build the `vilain`
# program, then check the domain and problem. Pass DOMAIN PROBLEM to run it on other files.
set -euo pipefail
cd "$(dirname "$0")/.."

domain=${1:-data/prodg/cooking/domain.pddl}
problem=${2:-data/prodg/cooking/problems/problem1.pddl}

cargo build --release -p vilain-core --bin vilain
vilain=target/release/vilain

"$vilain" check "$domain" "$problem"
# TODO(lead): once `vilain plan` lands: "$vilain" plan "$domain" "$problem"
