#!/bin/sh
# Seeds corpus/parse, corpus/check and corpus/plan (gitignored) from the real files: every ProDG domain and
# problem, plus the benchmark corpus's files under 16 KB when ../../../../shared/benchmarks exists
# (bigger seeds only slow libFuzzer down). `check` seeds are `domain NUL problem`.
set -eu
here=$(cd "$(dirname "$0")" && pwd)
root=$here/../../..
bench=$root/../shared/benchmarks
mkdir -p "$here/corpus/parse" "$here/corpus/check" "$here/corpus/plan"
n=0
pair() { # domain problem
    n=$((n + 1))
    cp "$1" "$here/corpus/parse/d$n.pddl"
    cp "$2" "$here/corpus/parse/p$n.pddl"
    { cat "$1"; printf '\0'; cat "$2"; } > "$here/corpus/check/$n.pddl"
}
for dom in "$root"/data/prodg/*/domain.pddl; do
    for prob in "$(dirname "$dom")"/problems/*.pddl; do pair "$dom" "$prob"; done
done
if [ -d "$bench" ]; then
    for prob in "$bench"/*/p*.pddl; do
        case $prob in *-domain.pddl) continue ;; esac
        own=${prob%.pddl}-domain.pddl
        if [ -f "$own" ]; then dom=$own; else dom=$(dirname "$prob")/domain.pddl; fi
        if [ $(($(wc -c < "$dom") + $(wc -c < "$prob"))) -lt 16384 ]; then pair "$dom" "$prob"; fi
    done
fi
# `plan` validates against cooking problem 1: its optimal plan, and a variant with comments,
# a timestamp prefix, other case and a step that fails.
printf '(pick a_bot cucumber counter)\n(place a_bot cucumber cutting_board)\n(slice b_bot cucumber knife cutting_board)\n(pick a_bot cucumber cutting_board)\n(place a_bot cucumber bowl)\n' > "$here/corpus/plan/valid.plan"
printf '; plan\n0.000: (PICK a_bot cucumber counter) [1]\n(slice b_bot cucumber knife cutting_board)\n; cost = 2 (unit cost)\n' > "$here/corpus/plan/failing.plan"
echo "seeded $n pairs and 2 plans into $here/corpus"
