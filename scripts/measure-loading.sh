#!/usr/bin/env bash
# Peak memory and load-plus-render time of big mesh files, per format: a UV sphere of about
# 1M and 10M triangles written by `phong export` as OBJ, STL, PLY and glTF, then rendered at
# 256x256 (so the figure is the loader's, not the framebuffer's). Needs ~3 GB of disk.
# Usage: scripts/measure-loading.sh [DIR]   (default: a temporary folder, removed after)
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
cargo build --release --quiet --manifest-path "$root/Cargo.toml"
phong=$root/target/release/phong
dir=${1:-$(mktemp -d)}
[ -n "${1:-}" ] || trap 'rm -rf "$dir"' EXIT
printf '| mesh | format | file MB | load+render s | peak RSS MB | RSS / mesh data |\n|---|---|---:|---:|---:|---:|\n'
for spec in sphere:1000x500 sphere:3162x1581; do
  # Mesh data in memory: positions + normals (24 B per vertex) + triangles (12 B each).
  read -r verts tris < <(python3 -c "s,t=map(int,'${spec#sphere:}'.split('x')); print(s*(t-1)+2, 2*s*(t-1))")
  data_mb=$(python3 -c "print(round(($verts*24 + $tris*12)/1e6))")
  for ext in obj stl ply gltf; do
    f=$dir/mesh.$ext
    "$phong" export "$spec" -o "$f"
    mb=$(python3 -c "import os; print(round(os.path.getsize('$f')/1e6))")
    out=$( { /usr/bin/time -f '%e %M' "$phong" render "$f" --size 256x256 -q -o "$dir/x.png"; } 2>&1 | tail -1)
    read -r secs kb <<<"$out"
    echo "| $spec ($tris tris) | $ext | $mb | $secs | $((kb / 1024)) | $(python3 -c "print(round($kb/1024/$data_mb, 1))") |"
    rm -f "$f"
  done
done
