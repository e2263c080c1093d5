#!/usr/bin/env bash
# Run one benchmark command with its circumstances recorded around it.
#
#   bench/stamped.sh LOG [--stdout FILE] -- COMMAND...
#
# Waits up to 5 minutes for the 1-minute load average to fall to 1.5 or below (then runs anyway),
# writes the commit, the UTC date and /proc/loadavg to LOG, runs COMMAND (its stderr, and its
# stdout unless --stdout names another file, appended to LOG), then writes the same three after
# it and the exit status. STAMP_NOTE, when set, is written under the first line (say there
# which commit a binary that the command runs was built from); STAMP_COMMIT, when set, replaces
# `git rev-parse --short HEAD` (for a `git archive` export, which has no .git).
set -uo pipefail

log=$1
shift
stdout=
if [ "${1:-}" = --stdout ]; then
    stdout=$2
    shift 2
fi
[ "${1:-}" = -- ] && shift

stamp() {
    echo "# $1: commit ${STAMP_COMMIT:-$(git rev-parse --short HEAD 2>/dev/null || echo 'unknown (no git checkout)')}, $(date -u '+%Y-%m-%d %H:%M:%S UTC'), loadavg $(cat /proc/loadavg)"
}

waited=0
while awk '{ exit !($1 > 1.5) }' /proc/loadavg && [ "$waited" -lt 300 ]; do
    sleep 15
    waited=$((waited + 15))
done

{
    stamp begin
    [ "$waited" -gt 0 ] && echo "# waited ${waited} s for the load to fall"
    [ -n "${STAMP_NOTE:-}" ] && echo "# $STAMP_NOTE"
    echo "# command: $*"
} >"$log"
if [ -n "$stdout" ]; then
    : >"$stdout"
    "$@" >>"$stdout" 2>>"$log"
else
    "$@" >>"$log" 2>&1
fi
rc=$?
{
    stamp end
    echo "# exit status $rc"
} >>"$log"
exit $rc
