#!/usr/bin/env bash
# Set-up for the qi client tests: a Python venv with libqi (PyPI `qi` 3.1.5,
# the library NAOqi runs on) for the fake NAOqi of nbv-qi/tests/fake_naoqi.
# Idempotent; run from the repo root. Afterwards `cargo test -p nbv-qi -p nbv-nao`
# runs the qi integration tests against it (NBV_REQUIRE_QI=1 makes a missing
# venv a test failure instead of a skip).
set -euo pipefail
cd "$(dirname "$0")/../.."
VENV=.venv-qi
QI_VERSION=3.1.5
if ! "$VENV/bin/python" -c "import qi, sys; sys.exit(qi.__version__ != '$QI_VERSION')" 2>/dev/null; then
    python3 -m venv "$VENV"
    "$VENV/bin/pip" install --quiet --disable-pip-version-check "qi==$QI_VERSION"
fi
"$VENV/bin/python" -c "import qi; print('libqi python', qi.__version__)"
