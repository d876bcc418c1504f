#!/usr/bin/env bash
# Loading speed and memory, per format: a UV sphere of about 1M and 10M triangles written by
# `phong export` in every format it writes, then previewed by `phong thumbnail` (256 px:
# the figure is the whole process, reading, welding, normals and drawing, not the
# framebuffer). Each row is the best of REPS runs (the machines here are shared and their
# speed swings); memory is the peak resident size over the mesh's own data (positions and
# normals, 24 bytes a vertex, and triangles, 12 bytes each).
# Usage: scripts/bench-loading.sh [OUT.md] [DIR]
#   OUT.md: where the table is written as well (default docs/loading.md)
#   DIR:    where the files are made (default a temporary folder, removed after; ~2 GB)
# Env: REPS (default 2), SIZES (default "1000x500 3162x1581"), FORMATS (default
#   "obj stl ply gltf glb").
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
out=${1:-$root/docs/loading.md}
dir=${2:-$(mktemp -d)}
[ -n "${2:-}" ] || trap 'rm -rf "$dir"' EXIT
reps=${REPS:-2}
cargo build --release --quiet --manifest-path "$root/Cargo.toml"
phong=$root/target/release/phong
{
  echo "| triangles | format | file MB | thumbnail s | peak MB | peak / mesh data |"
  echo "|---:|---|---:|---:|---:|---:|"
} >"$dir/table.md"
for spec in ${SIZES:-1000x500 3162x1581}; do
  read -r verts tris < <(python3 -c "s,t=map(int,'$spec'.split('x')); print(s*(t-1)+2, 2*s*(t-1))")
  data_mb=$(python3 -c "print(($verts*24 + $tris*12)/1e6)")
  for ext in ${FORMATS:-obj stl ply gltf glb}; do
    f=$dir/mesh.$ext
    "$phong" export "sphere:$spec" -o "$f"
    mb=$(python3 -c "import os; print(round(os.path.getsize('$f')/1e6))")
    best=
    for _ in $(seq "$reps"); do
      m=$( { /usr/bin/time -f '%e %M' "$phong" thumbnail "$f" "$dir/x.png"; } 2>&1 | tail -1)
      read -r secs kb <<<"$m"
      if [ -z "$best" ] || python3 -c "import sys; sys.exit(not $secs < ${best%% *})"; then best="$secs $kb"; fi
    done
    read -r secs kb <<<"$best"
    row="| $(printf "%'d" "$tris") | $ext | $mb | $secs | $((kb / 1024)) | $(python3 -c "print(round($kb/1024/$data_mb, 1))") |"
    echo "$row" >>"$dir/table.md"
    echo "$row" >&2
    rm -f "$f"
  done
done
{
  echo "# Loading: phong thumbnail of big files"
  echo
  echo "Written by \`scripts/bench-loading.sh\` on $(date -u +%Y-%m-%d), $(nproc) cores,"
  echo "$(lscpu | sed -n 's/^Model name: *//p' | head -1). Best of $reps runs each."
  echo
  cat "$dir/table.md"
} >"$out"
cat "$out"
