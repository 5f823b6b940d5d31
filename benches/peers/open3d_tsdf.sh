#!/usr/bin/env bash
# Open3D (open3d-cpu 0.20.0) versus nbv-tsdf on the same frames: makes a
# virtual environment, installs Open3D, builds the `fuse` example, generates
# an analytic 640x480 sequence in TUM layout and prints both times, the
# ratios against issue 3's targets, and the Chamfer distance of the meshes.
# Each side runs REPEAT times (default 3), interleaved; the best runs are
# compared and every run is printed.
# Usage: benches/peers/open3d_tsdf.sh [FRAMES] [REPEAT]   (run from the repo root)
set -euo pipefail
cd "$(dirname "$0")/../.."
FRAMES="${1:-20}"
REPEAT="${2:-3}"
VENV="${OPEN3D_VENV:-target/peers/open3d-venv}"
DATA="${OPEN3D_DATA:-target/peers/tsdf-room}"
if ! python3 -c 'import venv' 2>/dev/null; then
  echo "python3-venv is missing (apt-get install python3-venv)" >&2; exit 1
fi
# Open3D's CPU wheel links libusb and libgomp.
if command -v apt-get >/dev/null && { ! ldconfig -p | grep -q libgomp.so.1 || ! ldconfig -p | grep -q libusb-1.0.so.0; }; then
  SUDO=""; [ "$(id -u)" -ne 0 ] && SUDO="sudo"
  $SUDO apt-get install -y libusb-1.0-0 libgomp1 >/dev/null || echo "warning: could not apt-get libusb-1.0-0 libgomp1" >&2
fi
if [ ! -x "$VENV/bin/python" ]; then
  python3 -m venv "$VENV"
fi
"$VENV/bin/python" -c 'import open3d' 2>/dev/null || "$VENV/bin/pip" install -q open3d-cpu==0.20.0 numpy
cargo build --release --example fuse
TARGET="${CARGO_TARGET_DIR:-target}"
"$VENV/bin/python" benches/peers/open3d_tsdf.py --data "$DATA" --frames "$FRAMES" --repeat "$REPEAT" --fuse "$TARGET/release/examples/fuse"
