#!/usr/bin/env bash
# docs/vertex-colors.png: two PLY files this script writes, a sphere coloured per vertex by
# its position and a torus coloured per face in bands, each in flat, Gouraud and Phong
# shading (docs/model.md, "Vertex colours"). Needs python3 with Pillow.
# Usage: scripts/vertex-colors.sh [OUT.png]
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
out=${1:-$root/docs/vertex-colors.png}
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
cargo build --release --quiet --manifest-path "$root/Cargo.toml"
phong=$root/target/release/phong
"$phong" export sphere:64x32 -o "$dir/sphere.ply" 2>/dev/null
"$phong" export torus:96x48 -o "$dir/torus.ply" 2>/dev/null
python3 - "$dir" <<'PY'
import struct, sys, colorsys
d = sys.argv[1]
def read(path):
    data = open(path, 'rb').read()
    head, body = data.split(b'end_header\n', 1)
    lines = head.decode().split('\n')
    nv = int(next(l for l in lines if l.startswith('element vertex')).split()[2])
    nf = int(next(l for l in lines if l.startswith('element face')).split()[2])
    props = [l.split()[-1] for l in lines[lines.index(next(l for l in lines if l.startswith('element vertex'))) + 1:] if l.startswith('property float')]
    k = len(props)
    verts = [struct.unpack_from('<%df' % k, body, 4 * k * i) for i in range(nv)]
    at, faces = 4 * k * nv, []
    for _ in range(nf):
        n = body[at]; faces.append(struct.unpack_from('<%dI' % n, body, at + 1)); at += 1 + 4 * n
    return verts, faces
def write(path, verts, faces, vcol=None, fcol=None):
    h = 'ply\nformat binary_little_endian 1.0\nelement vertex %d\nproperty float x\nproperty float y\nproperty float z\nproperty float nx\nproperty float ny\nproperty float nz\n' % len(verts)
    if vcol: h += 'property uchar red\nproperty uchar green\nproperty uchar blue\n'
    h += 'element face %d\nproperty list uchar uint vertex_indices\n' % len(faces)
    if fcol: h += 'property uchar red\nproperty uchar green\nproperty uchar blue\n'
    with open(path, 'wb') as f:
        f.write((h + 'end_header\n').encode())
        for i, v in enumerate(verts):
            f.write(struct.pack('<6f', *v[:6]))
            if vcol: f.write(bytes(vcol(v)))
        for i, t in enumerate(faces):
            f.write(struct.pack('<B%dI' % len(t), len(t), *t))
            if fcol: f.write(bytes(fcol(i, t)))
v, f = read(d + '/sphere.ply')
write(d + '/rainbow.ply', v, f, vcol=lambda p: [int(255 * (0.5 + 0.5 * c)) for c in p[:3]])
v, f = read(d + '/torus.ply')
band = lambda i, t: [int(255 * c) for c in colorsys.hsv_to_rgb((i // 2 % 96) / 96 * 3 % 1, 0.8, 1)]
write(d + '/bands.ply', v, f, fcol=band)
PY
for m in rainbow bands; do
  for s in flat gouraud phong; do
    "$phong" render "$dir/$m.ply" --shading "$s" --size 320x320 --eye 1.6,1.4,2.2 --light 3,4,5 -o "$dir/$m-$s.png" 2>/dev/null
  done
done
python3 - "$dir" "$out" <<'PY'
import sys
from PIL import Image
d, out = sys.argv[1], sys.argv[2]
cells = [Image.open('%s/%s-%s.png' % (d, m, s)) for m in ('rainbow', 'bands') for s in ('flat', 'gouraud', 'phong')]
sheet = Image.new('RGB', (3 * 320, 2 * 320))
for k, im in enumerate(cells):
    sheet.paste(im, ((k % 3) * 320, (k // 3) * 320))
sheet.save(out, optimize=True)
PY
echo "wrote $out"
