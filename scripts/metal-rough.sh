#!/usr/bin/env bash
# The glTF metal/rough spheres under docs/model.md's rule ("Materials from files"): a 5 x 5
# grid of spheres, metallic 0 to 1 across the columns, roughness 0 to 1 down
# the rows, one gold base colour, written as one glTF file (target/metal-rough.gltf) and
# rendered by phong to docs/metal-rough.png.
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release --quiet
phong=target/release/phong
mkdir -p target
"$phong" export sphere:48x24 -o target/sphere.gltf
python3 - <<'PY'
import json
g = json.load(open("target/sphere.gltf"))
prim = g["meshes"][0]["primitives"][0]
g["meshes"], g["materials"], g["nodes"] = [], [], []
n = 5
for row in range(n):          # roughness, top to bottom
    for col in range(n):      # metallic, left to right
        i = row * n + col
        g["materials"].append({"pbrMetallicRoughness": {"baseColorFactor": [1.0, 0.78, 0.34, 1.0],
                               "metallicFactor": col / (n - 1), "roughnessFactor": max(row / (n - 1), 0.05)}})
        g["meshes"].append({"primitives": [dict(prim, material=i)]})
        g["nodes"].append({"mesh": i, "translation": [2.2 * (col - 2), -2.2 * (row - 2), 0], "scale": [0.95] * 3})
g["scenes"] = [{"nodes": list(range(n * n))}]
json.dump(g, open("target/metal-rough.gltf", "w"))
PY
"$phong" render target/metal-rough.gltf --view front --size 600x600 --aa 4 --light 4,6,8 --global-ambient 0.3,0.3,0.3 \
  -o docs/metal-rough.png --quiet
echo "docs/metal-rough.png written"
