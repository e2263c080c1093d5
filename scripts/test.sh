#!/usr/bin/env bash
# The whole test suite. Tests that need ../shared (data beside the checkout) skip with a message
# when it is absent, so this passes on a fresh clone.
set -euo pipefail
cd "$(dirname "$0")/.."

cargo test --workspace

# Python: build the wheel once (release, as `pip install .` does), install it into a fresh
# virtual environment under target/, and run tests/ against it (python/ is not on sys.path;
# tests/test_install.py checks that the wheel is what is imported).
venv=target/py-test-venv
python3 -m venv --clear "$venv"
"$venv/bin/pip" install --quiet --disable-pip-version-check "maturin>=1.5,<2" pytest mypy
rm -rf target/wheels
"$venv/bin/maturin" build --release --quiet --out target/wheels --interpreter "$venv/bin/python"
"$venv/bin/pip" install --quiet --disable-pip-version-check --force-reinstall target/wheels/vilain-*.whl
VILAIN_EXPECT_WHEEL=1 VILAIN_BIN="$PWD/target/debug/vilain" "$venv/bin/pytest" -q -p no:cacheprovider tests/

echo "scripts/test.sh: all tests passed"
