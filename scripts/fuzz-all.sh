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
[ ${#targets[@]} -gt 0 ] || targets=(render gltf_structured gltf obj model stl ply off threemf scene)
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
