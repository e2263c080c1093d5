#!/usr/bin/env bash
# The whole test suite: formatting and lints, the Rust tests, then the Python wheel and its tests
# (bindings, the `vilain` command, the perception models on CPU). Tests that need ../shared (data
# beside the checkout) skip with a message when it is absent and fail when CI is set.
# Set VILAIN_SKIP_MODELS=1 to leave out the torch install and the neural-model tests locally.
set -euo pipefail
cd "$(dirname "$0")/.."

cargo fmt --all -- --check
cargo clippy --workspace --all-targets -- -D warnings
cargo test --workspace

# Python: build the wheel once, the way `pip install .` builds it (pip's PEP 517 build with the
# maturin of pyproject.toml's build-system, release profile), install it into a fresh virtual
# environment under target/, and run tests/ against it (python/ is not on sys.path;
# tests/test_install.py checks that the wheel is what is imported).
venv=target/py-test-venv
python3 -m venv --clear "$venv"
# vermin: the shipped Python must run on 3.9 (requires-python), which mypy cannot target.
"$venv/bin/pip" install --quiet --disable-pip-version-check pytest mypy ruff vermin
rm -rf target/wheels
"$venv/bin/pip" wheel --quiet --disable-pip-version-check --no-deps --wheel-dir target/wheels .
"$venv/bin/pip" install --quiet --disable-pip-version-check --force-reinstall target/wheels/vilain-*.whl
if [ -z "${VILAIN_SKIP_MODELS:-}" ]; then
  # The `vision` and `models` extras in their lightest CPU-only form (see the script).
  PYTHON="$venv/bin/python" bash scripts/install-models-deps.sh
else
  "$venv/bin/pip" install --quiet --disable-pip-version-check "opencv-python-headless>=4.8" "numpy>=1.24" pillow \
    "tomli>=1.1; python_version < '3.11'"
fi
"$venv/bin/ruff" check python tests bench
"$venv/bin/ruff" format --check python tests bench
"$venv/bin/mypy" python/vilain python/vilain_models
"$venv/bin/vermin" -t=3.9- --violations --no-tips --eval-annotations python/
# Two runs: each folder has its own conftest (helpers imported by name).
export VILAIN_EXPECT_WHEEL=1 VILAIN_BIN="$PWD/target/debug/vilain"
"$venv/bin/pytest" -q -p no:cacheprovider tests/ --ignore=tests/models
"$venv/bin/pytest" -q -p no:cacheprovider tests/models

# The same abi3 wheel on the oldest Python it declares (3.9), when this machine has one (pyenv's,
# or python3.9 on PATH): a fresh venv with the light extra, and the API, error and CLI tests.
py39=""
for candidate in "$HOME"/.pyenv/versions/3.9*/bin/python3.9 python3.9; do
  # Run it, not just find it: a pyenv shim exists on PATH whether or not 3.9 is selected.
  if "$candidate" -c 'import sys; sys.exit(sys.version_info[:2] != (3, 9))' >/dev/null 2>&1; then
    py39="$candidate"
    break
  fi
done
if [ -n "$py39" ]; then
  rm -rf target/py39-venv
  "$py39" -m venv target/py39-venv
  target/py39-venv/bin/pip install --quiet --disable-pip-version-check pytest mypy "$(ls target/wheels/vilain-*.whl)[vision]"
  target/py39-venv/bin/pytest -q -p no:cacheprovider tests/ --ignore=tests/models
else
  echo "scripts/test.sh: no Python 3.9 on this machine: the wheel was not tested on its oldest Python"
fi

echo "scripts/test.sh: all tests passed"
