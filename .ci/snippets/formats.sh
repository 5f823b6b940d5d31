#!/usr/bin/env bash
# File-format checks against real readers (issue 20), with the readers
# required (a missing .venv-formats fails instead of skipping):
# - the OctoMap export read by OctoMap (nbv-tsdf/tests/octomap.rs runs
#   nbv-tsdf/tests/octomap/check.py: occupied / free counts, sampled cells).
# The OctoMap test binary is the one `cargo test --workspace --release`
# built; the recording needs a build of the facade and the scenario example
# with `--features record` (about 2 minutes on 2 cores), then seconds.
set -euo pipefail
cd "$(dirname "$0")/../.."
bash .ci/snippets/formats-venv.sh
NBV_REQUIRE_FORMATS=1 cargo test --quiet --release -p nbv-tsdf --test octomap
# - `nao_real --record` against the fake NAOqi (libqi), its recording read
#   by Foxglove's `mcap` reader (tests/nao_real.rs; builds the facade's
#   examples with `--features record`, which the scenario run below reuses).
#   `cargo test` does not replace target/release/examples/nao_real with the
#   feature build, so it is built first.
cargo build --quiet --release --features record --example nao_real
NBV_REQUIRE_QI=1 NBV_REQUIRE_FORMATS=1 cargo test --quiet --release --features record --test nao_real
# - a run recording read by Foxglove's `mcap` reader (tests/mcap/check.py:
#   channels, schemas, messages per iteration against report.json, monotone
#   log times), from a short coarse run of Scenario 1 built with the
#   `record` feature.
OUT=$(mktemp -d)
trap 'rm -rf "$OUT"' EXIT
cargo run --quiet --release --features record --example scenario -- \
    --scene scenes/scenario1.toml --method proposed --out "$OUT/run" \
    --voxel-size 0.04 --capture-scale 0.25 --gain-size 40x30 --max-iterations 2 \
    --quiet --record "$OUT/run.mcap" >/dev/null
.venv-formats/bin/python tests/mcap/check.py "$OUT/run.mcap" "$OUT/run/proposed/report.json"
