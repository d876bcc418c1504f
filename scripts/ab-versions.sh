#!/usr/bin/env bash
# Times the library at REV against the working tree in one process, frames alternating:
#   scripts/ab-versions.sh REV [MESH:WxH:SHADING[:SPECULAR] ...]
# e.g. scripts/ab-versions.sh HEAD~1 sphere:1920x1080:gouraud torus:512x512:phong
# MESH is sphere or torus (the gl_ref.py meshes of the benchmark matrix, as speed-check.sh
# makes them) or a mesh file; the default cases are the matrix's 512x512 and 1080p Gouraud and
# Phong. Each case renders FRAMES (default 150) pairs of frames on THREADS (default 2)
# threads, one frame of each version in turn (called from outside the pool, as `phong
# bench` calls them; with INSIDE=1 from one of its threads), checks that the two images are
# byte-identical (or says how many channel values differ, and by how much), and prints the
# median of the per-pair ratios new/old. On these shared machines timings of separate processes swing by up
# to 2x within minutes; the ratio of frames rendered side by side repeats within about 2%.
# Both versions build into a scratch crate under TMPDIR (a few minutes the first time), with
# this repository's Cargo.lock and for this CPU, as the release build is.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
peers=${PEERS:-$root/../shared/peers}
meshes=${MESHES:-/tmp/phong-speed-meshes}
[ $# -ge 1 ] || { sed -n '2,13p' "$0" >&2; exit 2; }
rev=$(git -C "$root" rev-parse --verify "$1^{commit}")
shift
cases=("$@")
[ ${#cases[@]} -gt 0 ] || cases=(sphere:512x512:gouraud sphere:1920x1080:gouraud torus:512x512:gouraud
  torus:1920x1080:gouraud sphere:512x512:phong sphere:1920x1080:phong torus:512x512:phong torus:1920x1080:phong)

work=${TMPDIR:-/tmp}/phong-ab
old=$work/old
mkdir -p "$work/crate/src"
git -C "$root" worktree remove --force "$old" 2>/dev/null || rm -rf "$old"
git -C "$root" worktree add --detach "$old" "$rev" >/dev/null
trap 'git -C "$root" worktree remove --force "$old"' EXIT
# Two packages of one name need two versions.
sed -i 's/^version = ".*"/version = "0.0.0-old"/' "$old/Cargo.toml"

cat >"$work/crate/Cargo.toml" <<EOF
[package]
name = "phong-ab"
version = "0.0.0"
edition = "2021"

[dependencies]
new = { package = "phong", path = "$root/crates/phong" }
old = { package = "phong", path = "$old/crates/phong" }
rayon = "1"

[profile.release]
debug = false

[workspace]
EOF
cp "$root/Cargo.lock" "$work/crate/Cargo.lock"
cat >"$work/crate/src/main.rs" <<'EOF'
//! Frames of two phong versions, alternating; prints the median of per-pair ratios new/old.
use std::time::Instant;

macro_rules! version {
    ($p:ident, $mesh:expr, $w:expr, $h:expr, $shading:expr, $specular:expr) => {{
        let shading = match $shading {
            "flat" => $p::ShadingModel::Flat,
            "gouraud" => $p::ShadingModel::Gouraud,
            _ => $p::ShadingModel::Phong,
        };
        let specular = if $specular == "blinn" { $p::SpecularModel::Blinn } else { $p::SpecularModel::Phong };
        let scene = $p::Scene::single($p::Mesh::load($mesh).unwrap(), $p::Material::default());
        let options = $p::RenderOptions { width: $w, height: $h, shading, specular, ..Default::default() };
        (scene, options, $p::Renderer::new(), $p::Image::default())
    }};
}

fn main() {
    let a: Vec<String> = std::env::args().collect();
    let (mesh, size, shading, specular) = (&a[1], &a[2], a[3].as_str(), a[4].as_str());
    let (frames, threads): (usize, usize) = (a[5].parse().unwrap(), a[6].parse().unwrap());
    let (w, h) = size.split_once('x').unwrap();
    let (w, h): (u32, u32) = (w.parse().unwrap(), h.parse().unwrap());
    // The global pool, frames called from outside it as `phong bench` calls them, or with
    // INSIDE set, from one of its threads.
    rayon::ThreadPoolBuilder::new().num_threads(threads).build_global().unwrap();
    let inside = std::env::var_os("INSIDE").is_some();
    let call = |f: &mut (dyn FnMut() + Send)| if inside { rayon::scope(|_| f()) } else { f() };
    let mut o = version!(old, mesh, w, h, shading, specular);
    let mut n = version!(new, mesh, w, h, shading, specular);
    let (mut old_ms, mut new_ms) = (Vec::new(), Vec::new());
    for frame in 0..frames + 5 {
        let t = Instant::now();
        call(&mut || o.2.render_into(&o.0, &o.1, &mut o.3).unwrap());
        let a = t.elapsed().as_secs_f64() * 1e3;
        let t = Instant::now();
        call(&mut || n.2.render_into(&n.0, &n.1, &mut n.3).unwrap());
        let b = t.elapsed().as_secs_f64() * 1e3;
        if frame >= 5 {
            old_ms.push(a);
            new_ms.push(b);
        }
    }
    let differ = o.3.data.iter().zip(&n.3.data).filter(|(a, b)| a != b).count();
    let most = o.3.data.iter().zip(&n.3.data).map(|(a, b)| a.abs_diff(*b)).max().unwrap_or(0);
    let same = if differ == 0 {
        "identical".to_string()
    } else {
        format!("IMAGES DIFFER: {differ} channel values, by up to {most}")
    };
    let median = |v: &[f64]| {
        let mut v = v.to_vec();
        v.sort_by(|a, b| a.total_cmp(b));
        v[v.len() / 2]
    };
    let ratios: Vec<f64> = old_ms.iter().zip(&new_ms).map(|(a, b)| b / a).collect();
    let name = mesh.rsplit('/').next().unwrap();
    println!(
        "{name:<12} {size:<10} {shading:<8} {specular:<6} old {:7.2} ms  new {:7.2} ms  new/old {:.3}  {same}",
        median(&old_ms),
        median(&new_ms),
        median(&ratios)
    );
}
EOF
(cd "$work/crate" && RUSTFLAGS="${RUSTFLAGS--C target-cpu=native}" cargo build --release --quiet)

mkdir -p "$meshes"
for spec in sphere:128x80 torus:256x196; do
  f=$meshes/${spec%%:*}.obj
  [ -f "$f" ] || (cd "$peers" && python3 gl_ref.py --mesh "$spec" --write-obj "$f" --no-gl >/dev/null)
done
echo "old: $rev; new: the working tree"
for c in "${cases[@]}"; do
  IFS=: read -r mesh size shading specular <<<"$c"
  case $mesh in sphere | torus) mesh=$meshes/$mesh.obj ;; esac
  "$work/crate/target/release/phong-ab" "$mesh" "$size" "$shading" "${specular:-phong}" "${FRAMES:-150}" "${THREADS:-2}"
done
