#!/usr/bin/env bash
# A contact sheet of a small corpus of varied mesh files, framed as a user would frame them:
#   scripts/corpus-sheet.sh [OUT.png]      (default docs/corpus.png)
# The corpus is made here, from the formats' specifications and `phong export`: built-in
# shapes in OBJ, STL, PLY, glTF and GLB; Z-up CAD-like STL parts (a rod, a plate, a bracket
# of two solids in one ASCII file); OFF; a 3MF package with a component. Each row is a file,
# seen with --view iso --up-axis auto (three-quarter, STL and 3MF standing on Z), in
# flat, Gouraud and Phong shading.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
out=${1:-$root/docs/corpus.png}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
phong() { "$root/target/release/phong" "$@"; }
(cd "$root" && cargo build --release -q)
phong export teapot:4 -o "$work/teapot.obj"
phong export torus:48x24 -o "$work/torus.ply"
phong export sphere:32x16 -o "$work/sphere.glb"
phong export cone:24 -o "$work/cone.gltf"
python3 - "$work" <<'PY'
import struct, sys, zipfile
work = sys.argv[1]
def box(x0, y0, z0, x1, y1, z1):
    v = [(x, y, z) for x in (x0, x1) for y in (y0, y1) for z in (z0, z1)]
    quads = [(0, 1, 3, 2), (4, 6, 7, 5), (0, 4, 5, 1), (2, 3, 7, 6), (0, 2, 6, 4), (1, 5, 7, 3)]
    return [t for q in quads for t in ((v[q[0]], v[q[1]], v[q[2]]), (v[q[0]], v[q[2]], v[q[3]]))]
def binary_stl(name, tris):
    with open(f"{work}/{name}", "wb") as f:
        f.write(b"\0" * 80 + struct.pack("<I", len(tris)))
        for t in tris:
            f.write(b"\0" * 12 + b"".join(struct.pack("<3f", *p) for p in t) + b"\0\0")
binary_stl("rod.stl", box(0, 0, 0, 5, 5, 61))
binary_stl("plate.stl", box(0, 0, 0, 80, 50, 3) + box(10, 10, 3, 20, 20, 12))
def solid(name, tris):
    s = f"solid {name}\n"
    for t in tris:
        s += "facet normal 0 0 0\nouter loop\n" + "".join(f"vertex {x} {y} {z}\n" for x, y, z in t) + "endloop\nendfacet\n"
    return s + f"endsolid {name}\n"
with open(f"{work}/bracket.stl", "w") as f:
    f.write(solid("base", box(0, 0, 0, 40, 20, 4)) + solid("wall", box(0, 0, 4, 4, 20, 30)))
with open(f"{work}/prism.off", "w") as f:
    f.write("OFF\n6 5 0\n0 0 0\n1 0 0\n0.5 0.8 0\n0 0 2\n1 0 2\n0.5 0.8 2\n3 0 2 1\n3 3 4 5\n4 0 1 4 3\n4 1 2 5 4\n4 2 0 3 5\n")
tetra = ('<mesh><vertices><vertex x="0" y="0" z="0"/><vertex x="30" y="0" z="0"/><vertex x="0" y="30" z="0"/>'
         '<vertex x="0" y="0" z="30"/></vertices><triangles><triangle v1="0" v2="2" v3="1"/><triangle v1="0" v2="1" v3="3"/>'
         '<triangle v1="0" v2="3" v3="2"/><triangle v1="1" v2="2" v3="3"/></triangles></mesh>')
model = (f'<?xml version="1.0"?><model unit="millimeter"><resources><object id="1">{tetra}</object>'
         '<object id="2"><components><component objectid="1"/><component objectid="1" transform="-1 0 0 0 1 0 0 0 1 70 0 0"/></components></object>'
         '</resources><build><item objectid="2"/></build></model>')
with zipfile.ZipFile(f"{work}/pair.3mf", "w", zipfile.ZIP_DEFLATED) as z:
    z.writestr("_rels/.rels", '<Relationships><Relationship Target="/3D/3dmodel.model" '
               'Type="http://schemas.microsoft.com/3dmanufacturing/2013/01/3dmodel"/></Relationships>')
    z.writestr("3D/3dmodel.model", model)
PY
files=(teapot.obj torus.ply sphere.glb cone.gltf rod.stl plate.stl bracket.stl prism.off pair.3mf)
(cd "$work" && phong sheet "${files[@]}" --rows mesh --cols shading --view iso --up-axis auto \
  --size 160x160 --material silver --title "a corpus, --view iso --up-axis auto" -o "$out")
