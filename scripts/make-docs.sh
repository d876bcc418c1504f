#!/usr/bin/env bash
# Regenerates the README's images under docs/ with phong itself.
set -euo pipefail
cd "$(dirname "$0")/.."
cargo run --release --quiet -- render -o docs/teapot.png --size 640x400 --quiet
cargo run --release --quiet --example lecture_figures -- docs
