#!/usr/bin/env python3
"""phong against OpenGL on Mesa's llvmpipe (shared/peers/gl_ref.py), side by side.

  python3 scripts/bench-vs-llvmpipe.py [--frames 30] [--reps 3] [--threads 2] [--quick]
                                       [--phong BIN]

The issue's matrix: {sphere:128x80, torus:256x196} x {512x512, 1920x1080} x
{flat, gouraud, phong} x {phong, blinn specular}, on the exact meshes gl_ref.py writes
(--write-obj), both renderers with the same thread count. Each rep runs llvmpipe then phong
back to back, case by case (alternating, so load on this shared machine hits both alike);
the table keeps each side's lowest median ms/frame over the reps and prints the ratio
phong / llvmpipe, and beside it "paired": the median over the reps of each rep's ratio,
whose two runs were back to back (the machine's speed swings by up to 2x between reps, and
each side's best rep may fall in a different phase). Both time warm frames: gl_ref.py's
after its context, shaders and first frame (some 75 ms of work, then 3 frames), phong's
after its default warm-up (3 frames and 0.2 s; from a cold start its first ~30 ms of
frames ran up to 4 times as long, which llvmpipe's timed frames never showed). Needs the peers installed (bash ../shared/peers/setup.sh) and a release
build (cargo build --release). --quick: phong specular only, 1 rep. --phong: another phong
binary (for example one built with RUSTFLAGS="-C target-cpu=native").
"""
import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
PEERS = os.environ.get("PEERS", os.path.join(ROOT, "..", "shared", "peers"))
PHONG = os.path.join(ROOT, "target", "release", "phong")


def last_json(out):
    return json.loads(out.strip().splitlines()[-1])


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--frames", type=int, default=30)
    ap.add_argument("--reps", type=int, default=3)
    ap.add_argument("--threads", default="2")
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--phong", default=PHONG, help="the phong binary (default: target/release/phong)")
    ap.add_argument("--chart", metavar="OUT.svg", help="also draw this run's ratios as a bar chart (docs/speed.svg)")
    ap.add_argument("--redraw", metavar="TABLE.md", help="draw --chart from a table this script printed, running nothing")
    a = ap.parse_args()
    if a.redraw:
        cases, best, paired = [], {}, {}
        for line in open(a.redraw):
            cells = [c.strip() for c in line.strip().strip("|").split("|")]
            if len(cells) == 8 and cells[0] not in ("mesh", "---"):
                case = tuple(cells[:4])
                cases.append(case)
                best[case] = (float(cells[4]), float(cells[5]))
                paired[case] = [float(cells[7])]
        with open(a.chart, "w") as f:
            f.write(chart(cases, best, paired, a.threads))
        return
    reps = 1 if a.quick else a.reps
    speculars = ["phong"] if a.quick else ["phong", "blinn"]
    tmp = tempfile.mkdtemp()
    meshes = {}
    for spec in ["sphere:128x80", "torus:256x196"]:
        path = os.path.join(tmp, spec.replace(":", "") + ".obj")
        subprocess.run([sys.executable, "gl_ref.py", "--mesh", spec, "--write-obj", path, "--no-gl"],
                       cwd=PEERS, check=True, capture_output=True)
        meshes[spec] = path
    cases = [(m, s, sh, sp) for m in meshes for s in ["512x512", "1920x1080"]
             for sh in ["flat", "gouraud", "phong"] for sp in speculars]
    best, paired = {}, {}
    env = dict(os.environ, LP_NUM_THREADS=a.threads)
    for rep in range(reps):
        for case in cases:
            m, s, sh, sp = case
            common = ["--size", s, "--shading", sh, "--specular", sp, "--frames", str(a.frames)]
            gl = last_json(subprocess.run([sys.executable, "gl_ref.py", "--mesh", meshes[m], *common],
                                          cwd=PEERS, env=env, check=True, capture_output=True, text=True).stdout)
            ph = last_json(subprocess.run([a.phong, "bench", meshes[m], *common, "--threads", a.threads, "--json"],
                                          check=True, capture_output=True, text=True).stdout)
            g, p = best.get(case, (float("inf"), float("inf")))
            best[case] = (min(g, gl["ms_median"]), min(p, ph["ms_median"]))
            paired.setdefault(case, []).append(ph["ms_median"] / gl["ms_median"])
            print(f"rep {rep + 1}: {m} {s} {sh}/{sp}: llvmpipe {gl['ms_median']:.2f}, phong {ph['ms_median']:.2f}",
                  file=sys.stderr)
    print("| mesh | size | shading | specular | llvmpipe ms | phong ms | phong / llvmpipe | paired |")
    print("|---|---|---|---|---:|---:|---:|---:|")
    for case in cases:
        g, p = best[case]
        print(f"| {case[0]} | {case[1]} | {case[2]} | {case[3]} | {g:.2f} | {p:.2f} | {p / g:.2f} "
              f"| {statistics.median(paired[case]):.2f} |")
    under = sum(best[c][1] / best[c][0] <= 0.25 for c in cases)
    under_paired = sum(statistics.median(paired[c]) <= 0.25 for c in cases)
    print(f"\n{under} of {len(cases)} at or under 0.25 (lowest medians); {under_paired} (paired)")
    if a.chart:
        with open(a.chart, "w") as f:
            f.write(chart(cases, best, paired, a.threads))
        print(f"chart: {a.chart}", file=sys.stderr)


def chart(cases, best, paired, threads):
    """An SVG bar per case: phong's time as a fraction of llvmpipe's (lowest medians), the
    paired ratio as a tick, and the 0.25 goal and 1.0 (as fast as llvmpipe) as lines."""
    bar, gap, left, top, width = 18, 6, 260, 40, 420
    height = top + len(cases) * (bar + gap) + 60
    scale = width / 1.0
    out = [f'<svg xmlns="http://www.w3.org/2000/svg" width="{left + width + 80}" height="{height}" '
           f'font-family="DejaVu Sans, sans-serif" font-size="12">',
           f'<rect width="100%" height="100%" fill="white"/>',
           f'<text x="10" y="22" font-size="14">phong frame time / llvmpipe frame time ({threads} threads each, '
           f'lower is faster)</text>',
           f'<text x="10" y="{height - 14}" fill="#555">bar: best medians (blue: at or under 0.25); '
           f'tick: paired ratio</text>']
    for x, label in [(0.25, "0.25"), (0.5, "0.5"), (1.0, "1.0 (equal)")]:
        out.append(f'<line x1="{left + x * scale}" y1="{top - 6}" x2="{left + x * scale}" '
                   f'y2="{height - 50}" stroke="#999" stroke-dasharray="{"" if x == 0.25 else "3,3"}"/>')
        out.append(f'<text x="{left + x * scale - 10}" y="{height - 34}" fill="#555">{label}</text>')
    for i, case in enumerate(cases):
        y = top + i * (bar + gap)
        g, p = best[case]
        r, q = p / g, statistics.median(paired[case])
        colour = "#2a7ab0" if r <= 0.25 else "#d08020"
        out.append(f'<text x="{left - 8}" y="{y + bar - 5}" text-anchor="end">'
                   f'{case[0].split(":")[0]} {case[1]} {case[2]}/{case[3]}</text>')
        out.append(f'<rect x="{left}" y="{y}" width="{min(r, 1.2) * scale:.1f}" height="{bar}" fill="{colour}"/>')
        out.append(f'<line x1="{left + min(q, 1.2) * scale:.1f}" y1="{y - 2}" x2="{left + min(q, 1.2) * scale:.1f}" '
                   f'y2="{y + bar + 2}" stroke="black" stroke-width="2"/>')
        out.append(f'<text x="{left + min(max(r, q), 1.2) * scale + 8:.1f}" y="{y + bar - 5}">{r:.2f} '
                   f'({p:.1f} / {g:.1f} ms)</text>')
    out.append("</svg>")
    return "\n".join(out) + "\n"


if __name__ == "__main__":
    main()
