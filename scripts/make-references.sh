#!/usr/bin/env bash
# Regenerates the reference images of crates/phong-cli/tests/reference/ with OpenGL on Mesa's
# llvmpipe (shared/peers/gl_ref.py), one per line of cases.txt. Built-in sphere and torus are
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
grep -v '^#' "$dir/cases.txt" | while read -r name mesh flags; do
  [ -n "$name" ] || continue
  case $mesh in
    sphere:*|torus:*) src=$mesh ;;
    *.obj) src=$root/crates/phong-cli/$mesh ;;
    *) src=$tmp/$name.obj; "$phong" export "$mesh" -o "$src" ;;
  esac
  # shellcheck disable=SC2086 # flags are words
  (cd "$peers" && python3 gl_ref.py --mesh "$src" $flags --frames 1 --warmup 0 --out "$dir/$name.png" >/dev/null)
  echo "$name.png written"
done
