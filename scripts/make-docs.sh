#!/usr/bin/env bash
# Regenerates the README's images under docs/ with phong itself.
set -euo pipefail
cd "$(dirname "$0")/.."
cargo run --release --quiet -- render -o docs/teapot.png --size 640x400 --quiet
cargo run --release --quiet --example lecture_figures -- docs
cargo run --release --quiet -- sheet --rows term --cols specular --size 200x150 --aa 4 -o docs/sheet-terms.png --quiet
cargo run --release --quiet -- sheet --rows material=esmeralda,jade,rubí,oro --cols shading --size 200x150 --aa 4 \
  --lang es -o docs/sheet.png --quiet
cargo run --release --quiet -- turntable --size 240x180 --frames 36 --fps 18 --aa 4 -o docs/turntable.gif --quiet
cargo run --release --quiet -- render examples/lights.toml --aa 4 -o docs/lights.png --quiet
cargo run --release --quiet -- web teapot --size 480x360 -o target/web-teapot.html --quiet
chromium --headless --no-sandbox --use-gl=angle --use-angle=swiftshader --enable-unsafe-swiftshader \
  --screenshot=docs/web.png --window-size=1280,820 "file://$PWD/target/web-teapot.html" 2>/dev/null
