#!/bin/sh
# Makes crates/phong/assets/DejaVuSans-Latin1.ttf, the font phong embeds for labels:
# DejaVu Sans (Debian's fonts-dejavu-core) cut to ASCII, Latin-1 (Spanish needs á é í ó ú ñ ¿ ¡)
# and a few symbols (– — ‘ ’ “ ” • … arrows − ⋅) and Greek (α), 60 KB instead of 760 KB.
# Needs: apt install fonts-dejavu-core; pip install fonttools.
set -eu
cd "$(dirname "$0")/.."
pyftsubset /usr/share/fonts/truetype/dejavu/DejaVuSans.ttf \
  --unicodes="U+0020-007E,U+00A0-00FF,U+0131,U+0152-0153,U+2013-2014,U+2018-201D,U+2022,U+2026,U+2190-2193,U+2212,U+22C5,U+0391-03C9" \
  --layout-features='kern' --output-file=crates/phong/assets/DejaVuSans-Latin1.ttf
