#!/usr/bin/env bash
# Refreshes requirements/dev.lock, the versions of every Python package the scripts install, from
# requirements/dev.in: the newest versions inside its ranges, resolved once for every Python
# (uv's universal resolution, from 3.9 up), with each pin's environment markers. Run it, run
# scripts/test.sh, and commit both files together.
# Usage: bash scripts/lock.sh [uv pip compile options, e.g. --upgrade-package numpy]
set -euo pipefail
cd "$(dirname "$0")/.."

# uv itself is pinned here, in a throwaway venv, so that the resolver is the same for everyone.
tools=target/lock-venv
if ! "$tools/bin/uv" --version 2>/dev/null | grep -q '^uv 0\.13\.15 '; then
  python3 -m venv --clear "$tools"
  "$tools/bin/pip" install --quiet --disable-pip-version-check uv==0.13.15
fi
"$tools/bin/uv" pip compile requirements/dev.in --output-file requirements/dev.lock \
  --universal --python-version 3.9 --upgrade --no-header --quiet "$@"
printf '# Made by `bash scripts/lock.sh` from requirements/dev.in; do not edit by hand.\n%s\n' \
  "$(cat requirements/dev.lock)" >requirements/dev.lock
echo "scripts/lock.sh: requirements/dev.lock has $(grep -c '==' requirements/dev.lock) pins"
