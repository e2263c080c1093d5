#!/usr/bin/env bash
# The whole test suite. Tests that need ../shared (data beside the checkout) skip with a message
# when it is absent, so this passes on a fresh clone.
set -euo pipefail
cd "$(dirname "$0")/.."

cargo test --workspace
# Python tests (crates/vilain-py, python/vilain_models) join here once those exist.

echo "scripts/test.sh: all tests passed"
