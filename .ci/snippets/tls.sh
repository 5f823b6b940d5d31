#!/usr/bin/env bash
# CI for the `tls` feature of nbv-qi (qi over TLS, NAOqi 2.9's tcps://) and of
# nbv-nao, which forwards it: lints both with it and runs their
# tests with it, the libqi fake NAOqi required
# (its TLS front is Python's ssl module; test certificates come from the
# `openssl` command). Run from the repo root after .ci/setup (which makes the
# .venv-qi venv); idempotent, about 2 minutes on 2 cores when the default
# build is already warm.
set -euo pipefail
cd "$(dirname "$0")/../.."
if ! command -v openssl >/dev/null 2>&1; then
    # The qi TLS tests make their certificates with the openssl command.
    SUDO=""; [ "$(id -u)" -ne 0 ] && SUDO="sudo"
    if command -v apt-get >/dev/null 2>&1; then
        $SUDO apt-get update -qq >/dev/null && $SUDO apt-get install -y -qq openssl >/dev/null
    fi
    if ! command -v openssl >/dev/null 2>&1; then
        echo "tls.sh: the qi TLS tests need the openssl command: apt-get install openssl" >&2
        exit 1
    fi
fi
bash .ci/snippets/qi.sh
echo "== cargo clippy -p nbv-qi -p nbv-nao --features tls"
cargo clippy -p nbv-qi -p nbv-nao --all-targets --features tls -- -D warnings
echo "== nbv-qi and nbv-nao tests with --features tls (libqi required)"
NBV_REQUIRE_QI=1 cargo test -p nbv-qi -p nbv-nao --release --features tls
