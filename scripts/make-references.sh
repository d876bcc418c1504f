#!/usr/bin/env bash
# Regenerates the reference images of crates/phong-cli/tests/reference/ with OpenGL on Mesa's
# llvmpipe (shared/peers/gl_ref.py), one per line of cases.txt, and three per line of
# lights.txt (flat, Gouraud, Phong; the lights from lights/*.json, gl_ref.py --lights). Built-in sphere and torus are
# made by gl_ref.py itself (the same generators); other meshes go through `phong export`,
# which writes bit-exact OBJ. Needs the peers installed: bash ../shared/peers/setup.sh
# Usage: scripts/make-references.sh [PEERS_DIR]
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
peers=${1:-$root/../shared/peers}
dir=$root/crates/phong-cli/tests/reference
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
cargo build --release --quiet --manifest-path "$root/Cargo.toml"
phong=$root/target/release/phong
source_of() { # NAME MESH: what gl_ref.py takes for the mesh
  case $2 in
    sphere:*|torus:*) echo "$2" ;;
    *.obj) echo "$root/crates/phong-cli/$2" ;;
    *) "$phong" export "$2" -o "$tmp/$1.obj" >&2 && echo "$tmp/$1.obj" ;;
  esac
}
grep -v '^#' "$dir/lights.txt" | while read -r name mesh lights rest; do
  [ -n "$name" ] || continue
  src=$(source_of "$name" "$mesh")
  flags=${rest%% -- *}
  for shading in flat gouraud phong; do
    # shellcheck disable=SC2086 # flags are words
    (cd "$peers" && python3 gl_ref.py --mesh "$src" $flags --shading $shading --lights "$dir/lights/$lights" \
      --frames 1 --warmup 0 --out "$dir/${name}_$shading.png" >/dev/null)
    echo "${name}_$shading.png written"
  done
done
grep -v '^#' "$dir/cases.txt" | while read -r name mesh flags; do
  [ -n "$name" ] || continue
  src=$(source_of "$name" "$mesh")
  # shellcheck disable=SC2086 # flags are words
  (cd "$peers" && python3 gl_ref.py --mesh "$src" $flags --frames 1 --warmup 0 --out "$dir/$name.png" >/dev/null)
  echo "$name.png written"
done
