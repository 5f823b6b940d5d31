#!/usr/bin/env bash
# Publishing checks (nothing is published): every package builds from what
# `cargo package` puts in it, built by the declared minimum Rust version
# (rust-version in Cargo.toml), and the docs build as docs.rs builds them.
# One build does both the MSRV check and the packages' verification: the
# packages are built from their .crate files by `cargo +MSRV package`.
set -euo pipefail
cd "$(dirname "$0")/../.."
MSRV=$(sed -n 's/^rust-version = "\(.*\)"/\1/p' Cargo.toml | head -n 1)
echo "== docs as docs.rs builds them (--cfg docsrs, all features)"
RUSTDOCFLAGS="--cfg docsrs -D warnings" cargo doc --workspace --no-deps --all-features --quiet
echo "== cargo +$MSRV package --workspace (each package built from its .crate by Rust $MSRV)"
# cargo unpacks the workspace's own .crate files from a local overlay
# registry (a `-<hash>` folder under CARGO_HOME/registry) and does not unpack
# a name and version it finds there again: an earlier run's sources of the
# same version would be built instead of this tree's. Clear those folders
# (crates.io's own stay).
CARGO_HOME_DIR="${CARGO_HOME:-$HOME/.cargo}"
rm -rf "$CARGO_HOME_DIR"/registry/src/-* "$CARGO_HOME_DIR"/registry/cache/-*
# For the same reason the verification builds in a target folder of its own,
# made anew: cargo reuses a compiled registry package of the same version
# without looking at its sources. No debug information: the build is only
# there to prove that the packages compile.
rm -rf target-package
CARGO_PROFILE_DEV_DEBUG=0 CARGO_TARGET_DIR=target-package cargo "+$MSRV" package --workspace --locked --quiet
ls -l target-package/package/*.crate
