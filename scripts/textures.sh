#!/usr/bin/env bash
# docs/textures.png and docs/thumbnails-textured.png: the textured and coloured models that
# scripts/textured-models.py writes (a glTF planet, an OBJ crate with its MTL and PNG, a glTF
# torus with a texture transform, a vertex-coloured PLY), as a sheet of meshes x shading
# models, and two of them as `phong thumbnail` draws them (docs/model.md, "Textures").
# Needs python3 (standard library) and, for the thumbnails' strip, Pillow.
# Usage: scripts/textures.sh [OUT_DIR]
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
out=${1:-$root/docs}
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
cargo build --release --quiet --manifest-path "$root/Cargo.toml"
phong=$root/target/release/phong
python3 "$root/scripts/textured-models.py" "$dir"
(cd "$dir" && "$phong" sheet planet.gltf crate.obj tiles.gltf rainbow.ply --rows mesh --cols shading \
  --eye 1.7,1.3,2.3 -o "$out/textures.png")
"$phong" thumbnail "$dir/planet.gltf" "$dir/planet-thumb.png"
"$phong" thumbnail "$dir/crate.obj" "$dir/crate-thumb.png"
python3 - "$dir" "$out/thumbnails-textured.png" <<'PY'
import sys
from PIL import Image
d, out = sys.argv[1], sys.argv[2]
a, b = Image.open(d + '/planet-thumb.png'), Image.open(d + '/crate-thumb.png')
strip = Image.new('RGB', (a.width + b.width, max(a.height, b.height)), 'white')
strip.paste(a, (0, 0)); strip.paste(b, (a.width, 0))
strip.save(out, optimize=True)
PY
echo "wrote $out/textures.png and $out/thumbnails-textured.png"
