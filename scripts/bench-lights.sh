#!/usr/bin/env bash
# The cost of each light: ms per frame (median) of the 20k sphere at 1920x1080 with 1, 2, 4, 8
# and 16 lights, in each shading model, and the lecture's one light (its own kernel) for
# comparison. The lights are point lights with a little attenuation, spread around the
# sphere, so each one lights part of it. Prints a Markdown table.
# Usage: scripts/bench-lights.sh [FRAMES]   (builds the release binary first)
set -euo pipefail
cd "$(dirname "$0")/.."
frames=${1:-30}
cargo build --release --quiet
phong=target/release/phong
ms() { "$phong" bench sphere:128x80 --size 1920x1080 --frames "$frames" --json "$@" | sed 's/.*"ms_median":\([0-9.]*\).*/\1/'; }
lights() { # N: N --light flags around the sphere
  for ((i = 0; i < $1; i++)); do
    python3 -c "import math; a = 2 * math.pi * $i / $1; print(f'--light={6 * math.cos(a):.3f},{4 + 2 * math.sin(3 * a):.3f},{6 * math.sin(a) + 3:.3f}:att=1,0.01,0:la=0.02,0.02,0.02')"
  done
}
echo "| shading | lecture's light | 1 | 2 | 4 | 8 | 16 | ms per added light |"
echo "|---|---:|---:|---:|---:|---:|---:|---:|"
for shading in flat gouraud phong; do
  row="| $shading | $(ms --shading "$shading")"
  first= last=
  for n in 1 2 4 8 16; do
    # shellcheck disable=SC2046 # one word per flag
    t=$(ms --shading "$shading" $(lights "$n"))
    row+=" | $t"
    first=${first:-$t}
    last=$t
  done
  echo "$row | $(python3 -c "print(f'{($last - $first) / 15:.2f}')") |"
done
