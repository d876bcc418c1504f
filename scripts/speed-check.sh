#!/usr/bin/env bash
# Two checks for speed work, comparing a binary from before a change with one from after.
#   scripts/speed-check.sh same OLD NEW
#       renders the benchmark matrix on the gl_ref.py meshes (2 meshes x 2 sizes x 3 shadings
#       x 2 speculars), plus a teapot, a near-clipped torus, an odd-sized cube and an sRGB
#       flat teapot and a flat two-object scene, and every path of the pipeline in each shading:
#       a sphere seen from inside, one mirrored (wound inside out), two-sided lighting,
#       both cullings, anti-aliasing, sRGB, several lights, 1 and 3 threads, and the
#       textured and vertex-coloured models of docs/textures.png; with both binaries, and
#       says which images differ in any byte, and by how much (peers/imgdiff.py).
#   scripts/speed-check.sh count BIN MESH SIZE SHADING
#       instructions per frame (valgrind's callgrind, one thread): deterministic, so a 2%
#       change shows where timings on this shared machine drift by 10-30%. The difference
#       between a 4-frame and a 1-frame run, over 3, so loading does not count. Valgrind
#       3.19 cannot run AVX-512 code, and the default build is for this CPU
#       (.cargo/config.toml): count a portable build,
#         RUSTFLAGS= cargo build --release --target-dir target/portable
# Binaries: copy target/release/phong aside before the change (cp target/release/phong
# /tmp/phong.old). Needs the peers for the meshes (../shared/peers) and, for count, valgrind.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
peers=${PEERS:-$root/../shared/peers}
meshes=${MESHES:-/tmp/phong-speed-meshes}

meshes() {
  mkdir -p "$meshes"
  for spec in sphere:128x80 torus:256x196; do
    f=$meshes/${spec%%:*}.obj
    [ -f "$f" ] || (cd "$peers" && python3 gl_ref.py --mesh "$spec" --write-obj "$f" --no-gl >/dev/null)
  done
}

snap() { # BIN DIR
  local bin=$1 out=$2
  mkdir -p "$out"
  for m in sphere torus; do for s in 512x512 1920x1080; do for sh in flat gouraud phong; do
    for sp in phong blinn; do
      "$bin" render "$meshes/$m.obj" --size "$s" --shading "$sh" --specular "$sp" -o "$out/$m-$s-$sh-$sp.png" -q
    done
  done; done; done
  "$bin" render teapot --size 300x200 -o "$out/teapot.png" -q
  "$bin" render torus:48x24 --size 256x256 --material ruby --eye 0,0.2,0.6 -o "$out/nearclip.png" -q
  "$bin" render cube --shading gouraud --eye 2,2,3 --size 97x61 -o "$out/cube.png" -q
  "$bin" render teapot --shading flat --srgb -o "$out/srgb.png" -q
  "$bin" render "$root/examples/two-teapots.toml" --shading flat -o "$out/two-teapots.png" -q
  local models=$meshes/models
  [ -f "$models/planet.gltf" ] || { mkdir -p "$models"; python3 "$root/scripts/textured-models.py" "$models" >/dev/null; }
  [ -f "$meshes/mirrored.toml" ] || printf '[[object]]\nmesh = "sphere:24x12"\nscale = [-1, 1, 1]\n' >"$meshes/mirrored.toml"
  for sh in flat gouraud phong; do
    local o=$out/$sh
    "$bin" render sphere:24x12 --shading "$sh" --eye 0.1,0.05,0.2 --size 160x120 -o "$o-inside.png" -q
    "$bin" render "$meshes/mirrored.toml" --shading "$sh" --size 160x120 -o "$o-mirrored.png" -q
    "$bin" render plane --shading "$sh" --two-sided --eye 0.2,-1.5,1 --size 160x120 -o "$o-two-sided.png" -q
    "$bin" render torus --shading "$sh" --cull back --eye 0.3,0.5,0.9 --size 160x120 -o "$o-cull-back.png" -q
    "$bin" render torus --shading "$sh" --cull front --size 160x120 -o "$o-cull-front.png" -q
    "$bin" render teapot --shading "$sh" --aa 4 --srgb --size 160x120 -o "$o-aa-srgb.png" -q
    "$bin" render teapot --shading "$sh" --srgb --specular blinn --size 160x120 -o "$o-srgb.png" -q
    "$bin" render "$root/examples/lights.toml" --shading "$sh" --size 200x150 -o "$o-lights.png" -q
    "$bin" render torus:64x32 --shading "$sh" -j 1 --size 150x150 -o "$o-j1.png" -q
    "$bin" render torus:64x32 --shading "$sh" -j 3 --size 150x150 -o "$o-j3.png" -q
    for m in planet.gltf crate.obj tiles.gltf rainbow.ply; do
      "$bin" render "$models/$m" --shading "$sh" --view iso --size 160x120 -o "$o-${m%.*}.png" -q
      "$bin" render "$models/$m" --shading "$sh" --two-sided --srgb --size 160x120 -o "$o-${m%.*}-srgb.png" -q
    done
  done
}

case "${1:-}" in
  same)
    [ $# -eq 3 ] || { echo "usage: $0 same OLD NEW" >&2; exit 2; }
    meshes
    tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
    snap "$2" "$tmp/old"; snap "$3" "$tmp/new"
    differ=0
    for f in "$tmp"/old/*.png; do
      g=$tmp/new/$(basename "$f")
      cmp -s "$f" "$g" || {
        echo "differs: $(basename "$f") $(python3 "$peers/imgdiff.py" "$f" "$g" | tail -1)"
        differ=1
      }
    done
    [ $differ = 1 ] || echo "all $(ls "$tmp/old" | wc -l) images byte-identical"
    exit $differ
    ;;
  count)
    [ $# -eq 5 ] || { echo "usage: $0 count BIN MESH SIZE SHADING" >&2; exit 2; }
    bin=$2 mesh=$3 size=$4 shading=$5
    case $mesh in sphere|torus) meshes; mesh=$meshes/$mesh.obj ;; esac
    out=$(mktemp); trap 'rm -f "$out"' EXIT
    ir() { # FRAMES: total instructions of a run
      valgrind --tool=callgrind --callgrind-out-file="$out" "$bin" bench "$mesh" --size "$size" \
        --shading "$shading" --frames "$1" --warmup 0 --warmup-ms 0 --threads 1 >/dev/null 2>&1
      # awk reads to the end: closing the pipe early would fail it under pipefail.
      callgrind_annotate "$out" 2>/dev/null | awk '/PROGRAM TOTALS/ && !n++ {gsub(",", "", $1); print $1}'
    }
    four=$(ir 4); one=$(ir 1)
    if [ -z "$four" ] || [ -z "$one" ] || [ "$four" -le "$one" ]; then
      echo "valgrind could not run $bin (a build for this CPU? see the usage above)" >&2
      exit 1
    fi
    echo "$3 $size $shading: $(( (four - one) / 3 / 1000000 )) M instructions/frame"
    ;;
  *)
    sed -n '2,12p' "$0" | sed 's/^# \{0,1\}//'
    exit 2
    ;;
esac
