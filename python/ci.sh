#!/usr/bin/env bash
# Build the Python package `eells` from scratch and run its tests.
#
# On a machine with only Rust, Python ≥ 3.9 and pip: creates a venv, installs maturin, numpy,
# scipy and pytest into it, builds and installs the package the documented way
# (`pip install ./python`, a release build by maturin), builds the CLI so that the tests can
# check that Python and the CLI print the same error messages, and runs pytest. The exit code
# is pytest's (0: all passed); any failing step before it fails the script.
#
# Environment: PYTHON (default python3), EELLS_VENV (default target/python-venv, reused
# if present), CARGO_TARGET_DIR (as for cargo), EELLS_CLI (an already built `eells` binary
# to use for the cross-check instead of building the release one).
set -euo pipefail

here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
root="$(cd "$here/.." && pwd)"
python="${PYTHON:-python3}"
target="${CARGO_TARGET_DIR:-$root/target}"
venv="${EELLS_VENV:-$target/python-venv}"

step() { printf '\n== %s (%ss)\n' "$1" "$SECONDS"; }

step "venv $venv"
"$python" -m venv "$venv"
py="$venv/bin/python"
export PATH="$venv/bin:$PATH"  # maturin's build hook runs `maturin` from PATH
"$py" -m pip install --quiet --disable-pip-version-check "maturin>=1.5,<2" numpy scipy pytest

step "pip install ./python (maturin, release)"
# --no-build-isolation: use the maturin just installed instead of fetching it again
"$py" -m pip install --quiet --disable-pip-version-check --no-build-isolation --force-reinstall --no-deps "$here"

if [ -n "${EELLS_CLI:-}" ] && [ -x "$EELLS_CLI" ]; then
  step "using the CLI at $EELLS_CLI for the message cross-check"
else
  step "cargo build --release -p eells-cli (for the message cross-check)"
  cargo build --quiet --release -p eells-cli --manifest-path "$root/Cargo.toml"
  export EELLS_CLI="$target/release/eells"
fi

step "pytest"
# run from tests/ against the installed package (not the source tree's eells/, which has no
# compiled module unless `maturin develop` put one there)
cd "$here/tests"
status=0
"$venv/bin/pytest" -ra -p no:cacheprovider --rootdir "$here" -c "$here/pyproject.toml" . || status=$?
step "done: pytest exit $status"
exit "$status"
