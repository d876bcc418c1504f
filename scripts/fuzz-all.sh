#!/usr/bin/env bash
# Runs every cargo-fuzz target for SECONDS each (default 600), two at a time, and prints
# each one's run count and outcome:
#   scripts/fuzz-all.sh [SECONDS] [TARGET ...]
# Needs cargo-fuzz (`cargo install cargo-fuzz`); on a stable toolchain RUSTC_BOOTSTRAP=1
# lets it pass its nightly flags. No sanitizer (`-s none`): the crate forbids unsafe code,
# and what is looked for is panics, hangs (-timeout, seconds per input) and memory
# (-rss_limit_mb). Seeds: each format written by `phong export`, under fuzz/corpus/.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
secs=${1:-600}
shift || true
targets=("$@")
[ ${#targets[@]} -gt 0 ] || targets=(render gltf_structured gltf obj model stl ply off threemf scene textured)
cd "$root/fuzz"
export RUSTC_BOOTSTRAP=1
cargo fuzz build -s none -O >/dev/null
seeds=corpus/seeds
mkdir -p "$seeds" logs
for f in obj stl ply gltf glb; do
  [ -f "$seeds/teapot.$f" ] || (cd "$root" && cargo run -q --release -- export teapot:2 -o "fuzz/$seeds/teapot.$f")
done
[ -f "$seeds/tetra.3mf" ] || python3 - "$seeds/tetra.3mf" <<'PY'
import sys, zipfile
m = ('<?xml version="1.0"?><model unit="millimeter"><resources><object id="1"><mesh><vertices>'
     '<vertex x="0" y="0" z="0"/><vertex x="1" y="0" z="0"/><vertex x="0" y="1" z="0"/><vertex x="0" y="0" z="1"/>'
     '</vertices><triangles><triangle v1="0" v2="2" v3="1"/><triangle v1="0" v2="1" v3="3"/>'
     '<triangle v1="0" v2="3" v3="2"/><triangle v1="1" v2="2" v3="3"/></triangles></mesh></object>'
     '<object id="2"><components><component objectid="1" transform="1 0 0 0 1 0 0 0 1 2 0 0"/></components></object>'
     '</resources><build><item objectid="2"/><item objectid="1"/></build></model>')
with zipfile.ZipFile(sys.argv[1], "w", zipfile.ZIP_DEFLATED) as z:
    z.writestr("_rels/.rels", '<Relationships><Relationship Target="/3D/3dmodel.model" Type="http://schemas.microsoft.com/3dmanufacturing/2013/01/3dmodel"/></Relationships>')
    z.writestr("3D/3dmodel.model", m)
PY
# Textured glTF seeds: a quad with TEXCOORD_0 whose image is a data URI, and one naming the
# t.png the textured target puts beside it, with a sampler and KHR_texture_transform.
[ -f "$seeds/quad-textured.gltf" ] || python3 - "$seeds" <<'PY'
import base64, json, struct, sys, zlib
d = sys.argv[1]
def png(w, h):
    raw = b''.join(b'\0' + bytes((7 * x + 3 * y) % 256 for x in range(3 * w)) for y in range(h))
    chunk = lambda k, data: struct.pack('>I', len(data)) + k + data + struct.pack('>I', zlib.crc32(k + data))
    return b'\x89PNG\r\n\x1a\n' + chunk(b'IHDR', struct.pack('>IIBBBBB', w, h, 8, 2, 0, 0, 0)) + chunk(b'IDAT', zlib.compress(raw)) + chunk(b'IEND', b'')
pos = [(-1, -1, 0), (1, -1, 0), (1, 1, 0), (-1, 1, 0)]
uv = [(0, 1), (1, 1), (1, 0), (0, 0)]
buf = b''.join(struct.pack('<3f', *p) for p in pos) + b''.join(struct.pack('<2f', *t) for t in uv) + struct.pack('<6H', 0, 1, 2, 0, 2, 3)
def doc(image, extra):
    info = {'index': 0}; info.update(extra)
    return {'asset': {'version': '2.0'}, 'extensionsUsed': ['KHR_texture_transform'],
            'buffers': [{'byteLength': len(buf), 'uri': 'data:application/octet-stream;base64,' + base64.b64encode(buf).decode()}],
            'bufferViews': [{'buffer': 0, 'byteLength': 48}, {'buffer': 0, 'byteOffset': 48, 'byteLength': 32}, {'buffer': 0, 'byteOffset': 80, 'byteLength': 12}],
            'accessors': [{'bufferView': 0, 'componentType': 5126, 'count': 4, 'type': 'VEC3'}, {'bufferView': 1, 'componentType': 5126, 'count': 4, 'type': 'VEC2'},
                          {'bufferView': 2, 'componentType': 5123, 'count': 6, 'type': 'SCALAR'}],
            'images': [image], 'samplers': [{'magFilter': 9728, 'minFilter': 9985, 'wrapS': 33648, 'wrapT': 33071}],
            'textures': [{'source': 0, 'sampler': 0}],
            'materials': [{'pbrMetallicRoughness': {'baseColorTexture': info}}],
            'meshes': [{'primitives': [{'attributes': {'POSITION': 0, 'TEXCOORD_0': 1}, 'indices': 2, 'material': 0}]}],
            'nodes': [{'mesh': 0}], 'scenes': [{'nodes': [0]}], 'scene': 0}
with open(d + '/quad-textured.gltf', 'w') as f:
    json.dump(doc({'uri': 'data:image/png;base64,' + base64.b64encode(png(5, 3)).decode()}, {}), f)
with open(d + '/quad-beside.gltf', 'w') as f:
    json.dump(doc({'uri': 't.png'}, {'extensions': {'KHR_texture_transform': {'offset': [0.5, 0], 'rotation': 0.3, 'scale': [2, 3]}}}), f)
PY
run() {
  mkdir -p "corpus/$1"
  cargo fuzz run -s none -O "$1" "corpus/$1" "$seeds" -- -max_total_time="$secs" -timeout=10 -rss_limit_mb=2048 \
    >"logs/$1.log" 2>&1 && outcome=ok || outcome="FAILED (see fuzz/logs/$1.log, fuzz/artifacts/$1)"
  # A run that stops at a crash prints no "Done" line: its count is the last status line's.
  runs=$(grep -o 'Done [0-9]* runs in [0-9]* second' "logs/$1.log" | tail -1 || true)
  [ -n "$runs" ] || runs="$(grep -o '^#[0-9]*' "logs/$1.log" | tail -1 || true) runs before it stopped"
  echo "$1: ${runs:-no run count} - $outcome"
}
i=0
for t in "${targets[@]}"; do
  run "$t" &
  i=$((i + 1))
  if [ $((i % 2)) -eq 0 ]; then wait; fi
done
wait
