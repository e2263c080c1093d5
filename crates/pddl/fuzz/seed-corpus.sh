#!/bin/sh
# Seeds corpus/parse and corpus/check (gitignored) from the real files: every ProDG domain and
# problem, plus the benchmark corpus's files under 16 KB when ../../../../shared/benchmarks exists
# (bigger seeds only slow libFuzzer down). `check` seeds are `domain NUL problem`.
set -eu
here=$(cd "$(dirname "$0")" && pwd)
root=$here/../../..
bench=$root/../shared/benchmarks
mkdir -p "$here/corpus/parse" "$here/corpus/check"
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
echo "seeded $n pairs into $here/corpus"
