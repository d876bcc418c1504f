#!/usr/bin/env bash
# Loading changes, checked: every format phong reads, rendered by two binaries three ways
# (thumbnail, render, --crease 30 Gouraud), and any image, message or exit code that differs.
# The files: six shapes exported in STL, OBJ, PLY, glTF and GLB, the OBJ files without their
# normals (crease normals), an ASCII STL, and the meshes of tests/data and the peers.
# Usage: scripts/load-check.sh OLD NEW   (binaries: copy target/release/phong aside first)
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
old=$(realpath "$1") new=$(realpath "$2")
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
cd "$dir"
for s in teapot torus cube sphere:33x17 cylinder cone; do
  for e in stl obj ply gltf glb; do "$old" export "$s" -o "${s/:/_}.$e" 2>/dev/null; done
done
for f in teapot torus sphere_33x17 cylinder; do
  grep -v '^vn' "$f.obj" | sed 's#//[0-9]*##g' >"${f}_nonormals.obj"
done
python3 - <<'PY'
import struct
b = open('torus.stl', 'rb').read()
out = ['solid t']
for i in range(struct.unpack('<I', b[80:84])[0]):
    v = struct.unpack('<12f', b[84 + 50 * i:132 + 50 * i])
    out += ['facet normal %r %r %r' % v[:3], 'outer loop']
    out += ['vertex %r %r %r' % v[3 + 3 * k:6 + 3 * k] for k in range(3)]
    out += ['endloop', 'endfacet']
open('torus_ascii.stl', 'w').write('\n'.join(out + ['endsolid t']) + '\n')
PY
cp "$root"/crates/phong-cli/tests/data/*.obj . 2>/dev/null || true
cp "$root"/../shared/peers/meshes/* . 2>/dev/null || true
mkdir out
pairs=0 differ=0
for f in *.stl *.obj *.ply *.gltf *.glb; do
  for mode in thumbnail render crease; do
    for b in old new; do
      bin=$old; [ "$b" = new ] && bin=$new
      case $mode in
        thumbnail) args=(thumbnail "$f" out/x.png) ;;
        render) args=(render "$f" -o out/x.png --size 200x150) ;;
        crease) args=(render "$f" -o out/x.png --size 200x150 --crease 30 --shading gouraud) ;;
      esac
      set +e; "$bin" "${args[@]}" 2>"out/$b.err"; echo "exit $?" >>"out/$b.err"; set -e
      sed -i 's/[0-9.]* ms/T ms/' "out/$b.err"
      mv out/x.png "out/$b.png" 2>/dev/null || rm -f "out/$b.png"
    done
    pairs=$((pairs + 1))
    if ! cmp -s out/old.err out/new.err || ! { [ ! -e out/old.png ] && [ ! -e out/new.png ] || cmp -s out/old.png out/new.png; }; then
      echo "differs: $f $mode"
      differ=$((differ + 1))
    fi
    rm -f out/old.png out/new.png
  done
done
echo "$pairs image pairs, $differ differ"
[ "$differ" = 0 ]
