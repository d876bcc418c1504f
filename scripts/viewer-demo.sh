#!/usr/bin/env bash
# Runs `phong view` under Xvfb: times each shading model at 1280x720 on the teapot and the
# 100k-triangle torus (the viewer's own --stats lines), and captures docs/viewer.png.
# Needs: xvfb xdotool x11-apps (apt), python3 with pillow (for the XWD -> PNG step only).
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release --quiet
phong=$PWD/target/release/phong
work=$(mktemp -d)
Xvfb -displayfd 3 -screen 0 1400x900x24 -nolisten tcp 3>"$work/display" 2>/dev/null &
xvfb=$!
trap 'kill $xvfb 2>/dev/null; rm -rf "$work"' EXIT
while [ ! -s "$work/display" ]; do sleep 0.1; done
export DISPLAY=":$(cat "$work/display")"

frames() { # mesh, then keys to press; prints the stats lines of the frames after each key
  local mesh=$1; shift
  "$phong" view "$mesh" --size 1280x720 --stats 2>"$work/log" &
  viewer=$!
  local win; win=$(xdotool search --sync --name '^phong' | head -1)
  xdotool windowfocus --sync "$win"; sleep 1
  for k in "$@"; do
    for _ in 1 2 3 4 5; do xdotool key "$k"; sleep 0.4; xdotool key "$k"; sleep 0.4; done
  done
  echo "$win" > "$work/win"
}

frames torus f g p
grep -o 'Flat render [0-9.]*\|Gouraud render [0-9.]*\|Phong render [0-9.]*' "$work/log" | sort | awk '
  { n[$1]++; v[$1, n[$1]] = $3 } END { for (k in n) { m = n[k]; printf "torus 100k 1280x720 %s: median %.1f ms over %d frames\n", k, v[k, int((m + 1) / 2)], m } }' || true
kill $viewer; wait $viewer 2>/dev/null || true
frames teapot f g p
grep -o 'Flat render [0-9.]*\|Gouraud render [0-9.]*\|Phong render [0-9.]*' "$work/log" | sort | awk '
  { n[$1]++; v[$1, n[$1]] = $3 } END { for (k in n) { m = n[k]; printf "teapot 1280x720 %s: median %.1f ms over %d frames\n", k, v[k, int((m + 1) / 2)], m } }' || true
# The screenshot: the teapot from above and to the side, in silver (] after gold), with the status line.
xdotool mousemove --window "$(cat "$work/win")" 640 300 mousedown 1 mousemove --window "$(cat "$work/win")" 560 360 mouseup 1
sleep 1; xdotool key bracketright; sleep 1
xwd -silent -id "$(cat "$work/win")" > "$work/shot.xwd"
kill $viewer; wait $viewer 2>/dev/null || true
python3 - "$work/shot.xwd" docs/viewer.png <<'PY'
import struct, sys
from PIL import Image
d = open(sys.argv[1], 'rb').read()
f = struct.unpack('>25I', d[:100])
start = f[0] + f[19] * 12
Image.frombytes('RGB', (f[4], f[5]), d[start:start + f[12] * f[5]], 'raw', 'BGRX', f[12]).save(sys.argv[2], optimize=True)
PY
echo "wrote docs/viewer.png"
