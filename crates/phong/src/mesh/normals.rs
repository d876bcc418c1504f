//! Vertex normals for meshes whose files carry none (or none usable: an STL file's facet
//! normals are per face): smooth across edges whose faces meet at less than the crease angle,
//! sharp across the others, so a cube keeps its edges while a scan is smooth.
//!
//! Each face corner gets the weighted sum of the normals of the faces around its vertex that
//! lie within the crease angle of its own face; corners of one vertex with equal sums share
//! an output vertex. Weights: face area (the default, as docs/model.md's area-weighted normals) or
//! the corner's angle (less sensitive to how a surface happens to be triangulated).

use glam::{DVec3, Vec3};
use rayon::prelude::*;
use std::sync::atomic::{AtomicU32, Ordering};

/// How face normals are weighted when summed at a vertex.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum NormalWeighting {
    /// By the face's area.
    #[default]
    Area,
    /// By the face's angle at the vertex.
    Angle,
}

/// Positions and triangles with vertices split where the crease angle requires, and their
/// normals. `crease_deg >= 180` smooths everything (plain area- or angle-weighted normals).
///
/// Vertices are independent, so they are done in parallel runs; each run numbers its own
/// output vertices, and the runs are laid end to end in vertex order (the result is the
/// same for any number of threads).
#[must_use]
pub fn crease_normals(
    positions: &[Vec3],
    triangles: &[[u32; 3]],
    crease_deg: f32,
    weighting: NormalWeighting,
) -> (Vec<Vec3>, Vec<Vec3>, Vec<[u32; 3]>) {
    let (p, n, t, _) = crease_normals_from(positions, triangles, crease_deg, weighting, false);
    (p, n, t)
}

/// [`crease_normals`], also giving, if `sources`, each output vertex's input vertex (so
/// that other per-vertex attributes, such as colours, can follow the split).
pub(crate) fn crease_normals_from(
    positions: &[Vec3],
    triangles: &[[u32; 3]],
    crease_deg: f32,
    weighting: NormalWeighting,
    sources: bool,
) -> (Vec<Vec3>, Vec<Vec3>, Vec<[u32; 3]>, Vec<u32>) {
    let p = |i: u32| positions[i as usize].as_dvec3();
    // Each face's cross product: its normal times twice its area, all a corner needs of its
    // face under area weighting (12 bytes a face; a 10M-triangle mesh is common).
    let cross: Vec<Vec3> = triangles
        .par_iter()
        .map(|t| {
            let [a, b, c] = t.map(p);
            (b - a).cross(c - a).as_vec3()
        })
        .collect();
    let angles: Vec<[f32; 3]> = match weighting {
        NormalWeighting::Area => Vec::new(),
        NormalWeighting::Angle => triangles
            .par_iter()
            .map(|t| {
                let [a, b, c] = t.map(p);
                let angle = |o: DVec3, u: DVec3, v: DVec3| (u - o).angle_between(v - o);
                [angle(a, b, c), angle(b, c, a), angle(c, a, b)].map(|x| if x.is_finite() { x as f32 } else { 0.0 })
            })
            .collect(),
    };
    let normal = |c: u32| cross[c as usize / 3].as_dvec3().normalize_or_zero();
    let weight = |c: u32| match weighting {
        NormalWeighting::Area => cross[c as usize / 3].as_dvec3().length(),
        NormalWeighting::Angle => f64::from(angles[c as usize / 3][c as usize % 3]),
    };
    // [`normal`] and [`weight`] with one square root where the weight is the length: the
    // same bits (`normalize_or_zero` multiplies by the length's reciprocal).
    let unit_and_weight = |c: u32| {
        let v = cross[c as usize / 3].as_dvec3();
        let length = v.length();
        let rcp = length.recip();
        let unit = if rcp.is_finite() && rcp > 0.0 { v * rcp } else { DVec3::ZERO };
        match weighting {
            NormalWeighting::Area => (unit, length),
            NormalWeighting::Angle => (unit, weight(c)),
        }
    };
    // The corners around each vertex, as one flat array with offsets (a vector per vertex
    // cost more memory than the mesh itself), and where each corner went in it.
    let mut offset = vec![0u32; positions.len() + 1];
    for t in triangles {
        for &v in t {
            offset[v as usize + 1] += 1;
        }
    }
    for i in 0..positions.len() {
        offset[i + 1] += offset[i];
    }
    let mut fill = offset.clone();
    let mut corners = vec![0u32; 3 * triangles.len()];
    for (c, &v) in triangles.as_flattened().iter().enumerate() {
        corners[fill[v as usize] as usize] = c as u32;
        fill[v as usize] += 1;
    }
    drop(fill);
    let cos_crease = f64::from(crease_deg.clamp(0.0, 180.0)).to_radians().cos();
    let smooth = crease_deg >= 180.0;
    // Runs of vertices, each with its corners' slots; a run overwrites each of its slots
    // with the corner's output vertex, numbered within the run.
    let made: Vec<(Vec<Vec3>, Vec<Vec3>, Vec<u32>)> = runs(&mut corners, &offset)
        .into_par_iter()
        .map(|(vertices, slots)| {
            let (mut out_pos, mut out_nrm, mut out_src) = (Vec::new(), Vec::new(), Vec::new());
            let mut many = ManyFaces::default();
            let mut made = Vec::new();
            let mut faces: Vec<(DVec3, f64)> = Vec::with_capacity(FEW_FACES);
            let base = offset[vertices.start] as usize;
            for v in vertices {
                let range = offset[v] as usize - base..offset[v + 1] as usize - base;
                let around = &slots[range.clone()];
                let first = out_nrm.len();
                made.clear();
                let mut emit = |n: Vec3| match out_nrm[first..].iter().position(|&m| m == n) {
                    // Corners of this vertex with the same normal share one output vertex.
                    Some(i) => (first + i) as u32,
                    None => {
                        out_pos.push(positions[v]);
                        out_nrm.push(n);
                        if sources {
                            out_src.push(v as u32);
                        }
                        (out_nrm.len() - 1) as u32
                    }
                };
                if around.len() > FEW_FACES {
                    let mut by_corner = Vec::with_capacity(around.len());
                    many.corners(around, normal, weight, smooth, cos_crease, |c, n| by_corner.push((c, n)));
                    // ManyFaces answers in its own order: put the answers back in the slots'.
                    by_corner.sort_unstable_by_key(|&(c, _)| c);
                    made.extend(around.iter().map(|c| {
                        let i = by_corner.binary_search_by_key(c, |&(c, _)| c).expect("every corner answered");
                        by_corner[i].1
                    }));
                    for (slot, &n) in slots[range].iter_mut().zip(&made) {
                        *slot = emit(n);
                    }
                    continue;
                }
                // Each face's unit normal and weight once, then the pairs.
                faces.clear();
                faces.extend(around.iter().map(|&c| unit_and_weight(c)));
                // Where every pair lies within the crease (most vertices of a smooth
                // surface), every corner's sum is the same sum in the same order.
                let one_sum = smooth
                    || faces
                        .iter()
                        .enumerate()
                        .all(|(i, &(nf, _))| faces[i..].iter().all(|&(ng, _)| ng.dot(nf) >= cos_crease));
                if one_sum {
                    let sum = faces.iter().fold(DVec3::ZERO, |sum, &(ng, wg)| sum + ng * wg);
                    let n = emit(sum.normalize_or_zero().as_vec3());
                    slots[range].fill(n);
                    continue;
                }
                // (Not smooth here: a smooth vertex has one sum.)
                for &(nf, _) in &faces {
                    let mut sum = DVec3::ZERO;
                    for &(ng, wg) in &faces {
                        if ng.dot(nf) >= cos_crease {
                            sum += ng * wg;
                        }
                    }
                    made.push(sum.normalize_or_zero().as_vec3());
                }
                for (slot, &n) in slots[range].iter_mut().zip(&made) {
                    *slot = emit(n);
                }
            }
            (out_pos, out_nrm, out_src)
        })
        .collect();
    drop(cross);
    // Runs laid end to end: each slot's number becomes global.
    let mut run_base = Vec::with_capacity(made.len());
    let mut total = 0u32;
    for (pos, _, _) in &made {
        run_base.push(total);
        total += pos.len() as u32;
    }
    runs(&mut corners, &offset)
        .into_par_iter()
        .zip(&run_base)
        .for_each(|((_, run), &b)| run.iter_mut().for_each(|s| *s += b));
    // Each corner's slot again, in the order the slots were handed out (the offsets are the
    // cursors now; a table of every corner's slot would cost as much memory as the triangles).
    let mut next = offset;
    let out_tri: Vec<[u32; 3]> = triangles
        .iter()
        .map(|t| {
            t.map(|v| {
                let slot = &mut next[v as usize];
                *slot += 1;
                corners[*slot as usize - 1]
            })
        })
        .collect();
    drop((corners, next));
    let (mut out_pos, mut out_nrm) = (Vec::with_capacity(total as usize), Vec::with_capacity(total as usize));
    let mut out_src = Vec::with_capacity(if sources { total as usize } else { 0 });
    for (pos, nrm, src) in made {
        out_pos.extend(pos);
        out_nrm.extend(nrm);
        out_src.extend(src);
    }
    (out_pos, out_nrm, out_tri, out_src)
}

/// Vertices a parallel run of [`crease_normals`] takes.
const CREASE_RUN: usize = 1 << 15;

/// The runs of [`crease_normals`]: each run's vertices, and its slice of the corner slots
/// (`offset` gives where each vertex's corners start).
fn runs<'a>(corners: &'a mut [u32], offset: &[u32]) -> Vec<(std::ops::Range<usize>, &'a mut [u32])> {
    let vertices = offset.len() - 1;
    let mut out = Vec::with_capacity(vertices.div_ceil(CREASE_RUN));
    let mut rest = corners;
    for from in (0..vertices).step_by(CREASE_RUN) {
        let to = (from + CREASE_RUN).min(vertices);
        let (run, tail) = rest.split_at_mut((offset[to] - offset[from]) as usize);
        out.push((from..to, run));
        rest = tail;
    }
    out
}

/// Up to this many faces at a vertex, each corner sums the faces within the crease angle
/// of its own, pair by pair; beyond it, by [`ManyFaces`], so that a vertex shared by 100k
/// triangles (a fan, or a file of one triangle repeated) costs linear time, not 10^10 steps.
const FEW_FACES: usize = 64;

/// The most clusters of face directions a vertex with many faces is smoothed over.
const CLUSTERS: usize = 64;

/// Normals at a vertex with many faces. Faces of bit-identical normals are summed once;
/// up to [`CLUSTERS`] distinct normals, each corner then sums those within the crease of its
/// own, as for few faces (the same result, summed in another order). Beyond that, the
/// normals are grouped into at most [`CLUSTERS`] clusters (each joins the first cluster
/// whose leader lies within half the crease, or the nearest once there are as many as
/// allowed), and a corner sums the clusters whose leaders lie within the crease of its face.
#[derive(Default)]
struct ManyFaces {
    /// (normal's bits, corner) for each corner, sorted to group equal normals.
    keyed: Vec<([u64; 3], u32)>,
    /// Distinct normals and their summed weights.
    distinct: Vec<(DVec3, DVec3)>,
    /// Each distinct normal's cluster; each cluster's leader and sum.
    cluster_of: Vec<usize>,
    clusters: Vec<(DVec3, DVec3)>,
}

impl ManyFaces {
    fn corners(
        &mut self,
        around: &[u32],
        normal: impl Fn(u32) -> DVec3,
        weight: impl Fn(u32) -> f64,
        smooth: bool,
        cos_crease: f64,
        mut out: impl FnMut(u32, Vec3),
    ) {
        if smooth {
            let sum: DVec3 = around.iter().map(|&c| normal(c) * weight(c)).sum();
            let n = sum.normalize_or_zero().as_vec3();
            around.iter().for_each(|&c| out(c, n));
            return;
        }
        self.keyed.clear();
        self.keyed.extend(around.iter().map(|&c| (normal(c).to_array().map(f64::to_bits), c)));
        self.keyed.sort_unstable();
        self.distinct.clear();
        let mut distinct_of = Vec::with_capacity(around.len());
        for (i, &(bits, c)) in self.keyed.iter().enumerate() {
            if i == 0 || self.keyed[i - 1].0 != bits {
                self.distinct.push((normal(c), DVec3::ZERO));
            }
            let last = self.distinct.len() - 1;
            self.distinct[last].1 += normal(c) * weight(c);
            distinct_of.push(last);
        }
        let sums: Vec<Vec3> = if self.distinct.len() <= CLUSTERS {
            self.distinct
                .iter()
                .map(|&(nf, _)| {
                    let sum: DVec3 =
                        self.distinct.iter().filter(|(ng, _)| ng.dot(nf) >= cos_crease).map(|&(_, w)| w).sum();
                    sum.normalize_or_zero().as_vec3()
                })
                .collect()
        } else {
            let cos_half = (cos_crease.clamp(-1.0, 1.0).acos() / 2.0).cos();
            self.clusters.clear();
            self.cluster_of.clear();
            for &(n, w) in &self.distinct {
                let near = self.clusters.iter().position(|(lead, _)| lead.dot(n) >= cos_half);
                let k = match near {
                    Some(k) => k,
                    None if self.clusters.len() < CLUSTERS => {
                        self.clusters.push((n, DVec3::ZERO));
                        self.clusters.len() - 1
                    }
                    None => (0..self.clusters.len())
                        .max_by(|&a, &b| self.clusters[a].0.dot(n).total_cmp(&self.clusters[b].0.dot(n)))
                        .unwrap_or(0),
                };
                self.clusters[k].1 += w;
                self.cluster_of.push(k);
            }
            let per_cluster: Vec<Vec3> = self
                .clusters
                .iter()
                .map(|&(lead, _)| {
                    let sum: DVec3 =
                        self.clusters.iter().filter(|(l, _)| l.dot(lead) >= cos_crease).map(|&(_, w)| w).sum();
                    sum.normalize_or_zero().as_vec3()
                })
                .collect();
            self.cluster_of.iter().map(|&k| per_cluster[k]).collect()
        };
        for (&(_, c), &d) in self.keyed.iter().zip(&distinct_of) {
            out(c, sums[d]);
        }
    }
}

/// Merges vertices at bit-identical positions (files such as STL repeat every vertex once
/// per triangle; `-0` and `0` are one position), keeping the order of first occurrences.
#[must_use]
pub fn weld(positions: &[Vec3], triangles: &[[u32; 3]]) -> (Vec<Vec3>, Vec<[u32; 3]>) {
    let (out, remap) = weld_by(positions.len(), |i| positions[i]);
    (out, triangles.iter().map(|t| t.map(|i| remap[i as usize])).collect())
}

/// [`weld`] of `count` positions read through `at`: the distinct positions in order of first
/// occurrence, and each input position's index among them.
pub fn weld_by(count: usize, at: impl Fn(usize) -> Vec3 + Sync) -> (Vec<Vec3>, Vec<u32>) {
    struct ByIndex<F>(F);
    impl<F: Fn(usize) -> Vec3 + Sync> Corners for ByIndex<F> {
        fn load(&mut self, _: std::ops::Range<usize>) -> crate::error::Result<()> {
            Ok(())
        }
        fn at(&self, i: usize) -> Vec3 {
            (self.0)(i)
        }
    }
    weld_corners(count, &mut ByIndex(at)).expect("positions in memory are always there to read")
}

/// Positions a weld reads a block at a time, so that a reader can weld straight from its
/// file: a binary STL's bytes need never be in memory all together.
pub(crate) trait Corners: Sync {
    /// Makes the positions of `range` readable by [`Corners::at`] (others need not stay so).
    ///
    /// # Errors
    /// When they cannot be read: the file's error, or a position that is not finite.
    fn load(&mut self, range: std::ops::Range<usize>) -> crate::error::Result<()>;
    /// Position `i`, one of the last range loaded.
    fn at(&self, i: usize) -> Vec3;
}

/// [`weld_by`] of positions read a block at a time.
///
/// A memory-bound pass: one hash table for every corner of a 10M-triangle mesh misses the
/// cache on nearly every lookup (docs/perf-notes.md, "Loading"). So the positions are hashed into
/// [`WELD_BUCKETS`] buckets, each with its own small table that stays in cache, a block of
/// corners at a time, and the buckets of a block are welded in parallel.
///
/// # Errors
/// The errors of [`Corners::load`].
pub(crate) fn weld_corners(count: usize, corners: &mut impl Corners) -> crate::error::Result<(Vec<Vec3>, Vec<u32>)> {
    weld_in_blocks(count, corners, WELD_BLOCK)
}

/// [`weld_corners`] `block` corners at a time.
fn weld_in_blocks(
    count: usize,
    corners: &mut impl Corners,
    block_len: usize,
) -> crate::error::Result<(Vec<Vec3>, Vec<u32>)> {
    let seed = seed();
    let hash = |k: &[u32; 3]| {
        let h = (u64::from(k[0]) | u64::from(k[1]) << 32).wrapping_mul(0x9E37_79B9_7F4A_7C15)
            ^ (u64::from(k[2]) ^ seed).wrapping_mul(0xC2B2_AE3D_27D4_EB4F);
        (h ^ h >> 29).wrapping_mul(0x1656_67B1_9E37_79F9)
    };
    let bucket_bits = WELD_BUCKETS.trailing_zeros();
    let local_bits = 32 - bucket_bits;
    let mut tables: Vec<WeldTable> = (0..WELD_BUCKETS).map(|_| WeldTable::default()).collect();
    // Each corner's bucket and index in its bucket's table, packed; written by the bucket's
    // task (relaxed stores of disjoint corners: plain stores on the machine).
    let provisional: Vec<AtomicU32> = (0..count).map(|_| AtomicU32::new(0)).collect();
    let parts = rayon::current_num_threads().max(1);
    let mut sorted: Vec<WeldPart> = (0..parts).map(|_| Default::default()).collect();
    for block in (0..count).step_by(block_len) {
        let end = (block + block_len).min(count);
        corners.load(block..end)?;
        let loaded = &*corners;
        // The block's corners, grouped by bucket (a counting sort), in one part per thread.
        let step = (end - block).div_ceil(parts);
        // (Each part's buffers live across blocks: fresh pages cost more than the sort.)
        sorted.par_iter_mut().enumerate().for_each(|(p, part)| {
            let from = (block + p * step).min(end);
            let to = (from + step).min(end);
            let WeldPart { entries, start, keys, recent, repeats } = part;
            recent.resize(RECENT, (0, [0; 3]));
            keys.clear();
            repeats.clear();
            for i in from..to {
                let bits = loaded.at(i).to_array().map(f32::to_bits);
                let k = weld_key(bits);
                let h = hash(&k);
                // A position seen lately takes that corner's index after the tables are done,
                // and skips them.
                let seen = &mut recent[h as usize & (RECENT - 1)];
                if seen.0 != 0 && seen.1 == k {
                    repeats.push((i as u32, seen.0 - 1));
                    continue;
                }
                *seen = (i as u32 + 1, k);
                keys.push((bits, i as u32, (h >> (64 - bucket_bits)) as u16));
            }
            start.clear();
            start.resize(WELD_BUCKETS + 1, 0);
            for &(_, _, b) in keys.iter() {
                start[b as usize + 1] += 1;
            }
            for b in 0..WELD_BUCKETS {
                start[b + 1] += start[b];
            }
            let mut fill = start.clone();
            entries.resize(keys.len(), (0, [0; 3]));
            for &(k, i, b) in keys.iter() {
                entries[fill[b as usize]] = (i, k);
                fill[b as usize] += 1;
            }
        });
        let overflow = tables.par_iter_mut().enumerate().any(|(b, table)| {
            for WeldPart { entries, start, .. } in &sorted {
                for &(corner, bits) in &entries[start[b]..start[b + 1]] {
                    let k = weld_key(bits);
                    let id = table.insert(corner, bits, k, hash(&k));
                    provisional[corner as usize].store((b as u32) << local_bits | id, Ordering::Relaxed);
                }
            }
            table.firsts.len() >> local_bits != 0
        });
        if overflow {
            // A bucket with more distinct positions than its share of an index: only a file
            // made to collide gets here. One table, in cache or not.
            return weld_one_table(count, corners, block_len, hash);
        }
        // (A repeat points at a corner that went to the tables: its index is set.)
        sorted.par_iter().for_each(|part| {
            for &(i, j) in &part.repeats {
                provisional[i as usize].store(provisional[j as usize].load(Ordering::Relaxed), Ordering::Relaxed);
            }
        });
    }
    drop(sorted);
    // (Collected in place: the standard library reuses the allocation of a same-sized type.)
    let mut provisional: Vec<u32> = provisional.into_iter().map(AtomicU32::into_inner).collect();
    // Renumber in order of first occurrence, which keeps neighbouring triangles' vertices
    // close in memory for the renderer, whatever the hash.
    let mut base = vec![0usize; WELD_BUCKETS + 1];
    for (b, t) in tables.iter().enumerate() {
        base[b + 1] = base[b] + t.firsts.len();
    }
    let mut first = vec![false; count];
    for t in &tables {
        for &c in &t.firsts {
            first[c as usize] = true;
        }
    }
    let unpack = |p: u32| base[(p >> local_bits) as usize] + (p & ((1 << local_bits) - 1)) as usize;
    let mut final_id = vec![0u32; base[WELD_BUCKETS]];
    let mut next = 0;
    for (c, &is_first) in first.iter().enumerate() {
        if is_first {
            final_id[unpack(provisional[c])] = next;
            next += 1;
        }
    }
    drop(first);
    // Each distinct position as its first corner has it (`-0` stays `-0`), scattered to its
    // place, not gathered: a store that misses the cache does not stall like a load.
    let mut out = vec![Vec3::ZERO; base[WELD_BUCKETS]];
    for (t, &b) in tables.iter().zip(&base) {
        for (&id, bits) in final_id[b..b + t.keys.len()].iter().zip(&t.keys) {
            out[id as usize] = Vec3::from_array(bits.map(f32::from_bits));
        }
        for &(id, bits) in &t.signed_zeros {
            out[final_id[b + id as usize] as usize] = Vec3::from_array(bits.map(f32::from_bits));
        }
    }
    drop(tables);
    provisional.par_iter_mut().for_each(|p| *p = final_id[unpack(*p)]);
    Ok((out, provisional))
}

/// One thread's part of a block.
#[derive(Default)]
struct WeldPart {
    /// Its corners that go to the tables, (corner, position bits), grouped by bucket.
    entries: Vec<(u32, [u32; 3])>,
    /// Where each bucket starts in `entries`.
    start: Vec<usize>,
    /// The (position bits, corner, bucket) that `entries` was sorted from.
    keys: Vec<([u32; 3], u32, u16)>,
    /// The last corners seen, by hash: (corner + 1, or 0 for none; key). Kept across blocks.
    recent: Vec<(u32, [u32; 3])>,
    /// Corners whose position an earlier corner of the part had: (corner, that corner).
    repeats: Vec<(u32, u32)>,
}

/// Slots of a part's cache of recent positions: 512 kB, in L2. A row-ordered mesh brings a
/// vertex back some 6k positions later (one row of a 3k-wide grid, twice).
const RECENT: usize = 1 << 15;

/// Corners hashed together before their buckets are welded: 16 bytes each, 64 MB a block.
const WELD_BLOCK: usize = 1 << 22;

/// Buckets of the weld: a 10M-triangle mesh's 5M positions make some 5k per bucket, a
/// table of 100 kB.
const WELD_BUCKETS: usize = 1024;

/// The bits of a position that weld: `-0` is `0`.
fn weld_key(bits: [u32; 3]) -> [u32; 3] {
    bits.map(|b| if b == NEGATIVE_ZERO { 0 } else { b })
}

const NEGATIVE_ZERO: u32 = 0x8000_0000;

/// A per-process seed for the weld's hash, so that no file can be made whose positions all
/// land in one bucket and one probe chain (the time would grow with the square of its size).
fn seed() -> u64 {
    use std::hash::{BuildHasher, RandomState};
    RandomState::new().hash_one(0x5eed_u64)
}

/// One bucket's open-addressing table: slots hold indices into `keys`, `hashes` and
/// `firsts`.
#[derive(Default)]
struct WeldTable {
    slots: Vec<u32>,
    /// Each distinct position's [`weld_key`].
    keys: Vec<[u32; 3]>,
    hashes: Vec<u64>,
    /// Each distinct position's first corner.
    firsts: Vec<u32>,
    /// The positions whose first corner has a `-0` (their index, its bits): few, and kept
    /// apart so that a lookup compares plain keys.
    signed_zeros: Vec<(u32, [u32; 3])>,
}

impl WeldTable {
    const EMPTY: u32 = u32::MAX;

    /// The index of the position of bits `bits` (its [`weld_key`] `k`, of hash `h`), added
    /// with `corner` as its first if new.
    fn insert(&mut self, corner: u32, bits: [u32; 3], k: [u32; 3], h: u64) -> u32 {
        if (self.keys.len() + 1) * 2 > self.slots.len() {
            self.grow();
        }
        let mask = self.slots.len() - 1;
        let mut s = h as usize & mask;
        loop {
            match self.slots[s] {
                Self::EMPTY => {
                    let id = self.keys.len() as u32;
                    self.slots[s] = id;
                    self.keys.push(k);
                    if bits != k {
                        self.signed_zeros.push((id, bits));
                    }
                    self.hashes.push(h);
                    self.firsts.push(corner);
                    return id;
                }
                id if self.keys[id as usize] == k => return id,
                _ => s = (s + 1) & mask,
            }
        }
    }

    fn grow(&mut self) {
        self.slots = vec![Self::EMPTY; (self.slots.len() * 2).max(64)];
        let mask = self.slots.len() - 1;
        for (id, &h) in self.hashes.iter().enumerate() {
            let mut s = h as usize & mask;
            while self.slots[s] != Self::EMPTY {
                s = (s + 1) & mask;
            }
            self.slots[s] = id as u32;
        }
    }
}

/// [`weld_corners`] with one table for every corner, for the files whose positions crowd
/// one bucket.
fn weld_one_table(
    count: usize,
    corners: &mut impl Corners,
    block_len: usize,
    hash: impl Fn(&[u32; 3]) -> u64,
) -> crate::error::Result<(Vec<Vec3>, Vec<u32>)> {
    let mut table = WeldTable::default();
    let mut remap = Vec::with_capacity(count);
    for block in (0..count).step_by(block_len) {
        let end = (block + block_len).min(count);
        corners.load(block..end)?;
        remap.extend((block..end).map(|i| {
            let bits = corners.at(i).to_array().map(f32::to_bits);
            let k = weld_key(bits);
            table.insert(i as u32, bits, k, hash(&k))
        }));
    }
    let mut out: Vec<Vec3> = table.keys.iter().map(|k| Vec3::from_array(k.map(f32::from_bits))).collect();
    for &(id, bits) in &table.signed_zeros {
        out[id as usize] = Vec3::from_array(bits.map(f32::from_bits));
    }
    Ok((out, remap))
}

/// Drops triangles with a repeated vertex or no area; returns how many were dropped.
pub fn drop_degenerate(positions: &[Vec3], triangles: &mut Vec<[u32; 3]>) -> usize {
    let kept = |t: &[u32; 3]| {
        let [a, b, c] = t.map(|i| positions[i as usize].as_dvec3());
        t[0] != t[1] && t[1] != t[2] && t[0] != t[2] && (b - a).cross(c - a).length_squared() > 0.0
    };
    // Most meshes have none to drop: they are checked in parallel first.
    if triangles.par_iter().all(kept) {
        return 0;
    }
    let before = triangles.len();
    triangles.retain(kept);
    before - triangles.len()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::builtin;

    /// The cube's 12 triangles as an STL file has them: every vertex repeated per triangle.
    fn soup(spec: &str) -> (Vec<Vec3>, Vec<[u32; 3]>) {
        let m = builtin(spec).unwrap();
        let p: Vec<Vec3> = m.triangles.iter().flatten().map(|&i| m.positions[i as usize]).collect();
        let t = (0..m.triangles.len() as u32).map(|i| [3 * i, 3 * i + 1, 3 * i + 2]).collect();
        (p, t)
    }

    /// Positions that may be read only in the range last loaded, as a file read in blocks.
    struct Strict<'a> {
        all: &'a [Vec3],
        loaded: std::ops::Range<usize>,
        loads: usize,
    }

    impl Corners for Strict<'_> {
        fn load(&mut self, range: std::ops::Range<usize>) -> crate::error::Result<()> {
            self.loads += 1;
            self.loaded = range;
            Ok(())
        }
        fn at(&self, i: usize) -> Vec3 {
            assert!(self.loaded.contains(&i), "corner {i} read outside the block {:?}", self.loaded);
            self.all[i]
        }
    }

    /// Welded in blocks of 7 corners (so blocks end inside triangles), the weld reads each
    /// corner only within its block and gives what one block gives: the first occurrence's
    /// bits (`-0` stays `-0`), `-0` and `0` one position, first-occurrence order.
    #[test]
    fn a_weld_in_blocks_reads_each_block_once_and_equals_one_block() {
        let (mut p, _) = soup("sphere:12x6");
        p[5].x = -0.0;
        p.push(Vec3::new(0.0, p[5].y, p[5].z));
        p.push(Vec3::new(-0.0, 7.0, 0.0));
        let whole = weld_by(p.len(), |i| p[i]);
        let mut strict = Strict { all: &p, loaded: 0..0, loads: 0 };
        let blocks = weld_in_blocks(p.len(), &mut strict, 7).unwrap();
        assert_eq!(strict.loads, p.len().div_ceil(7));
        assert_eq!(blocks.1, whole.1);
        let bits = |v: &[Vec3]| v.iter().map(|q| q.to_array().map(f32::to_bits)).collect::<Vec<_>>();
        assert_eq!(bits(&blocks.0), bits(&whole.0));
        let first = blocks.1[5] as usize;
        assert_eq!(blocks.1[p.len() - 2] as usize, first, "0 and -0 weld");
        assert_eq!(blocks.0[first].x.to_bits(), (-0.0f32).to_bits(), "the first occurrence's -0 is kept");
        assert_eq!(blocks.0.last().unwrap().x.to_bits(), (-0.0f32).to_bits());
        // Order of first occurrence: each new index is one more than the largest before it.
        let mut next = 0;
        for &i in &blocks.1 {
            assert!(i <= next);
            next = next.max(i + 1);
        }
        assert_eq!(next as usize, blocks.0.len());
        // The one-table fallback reads in blocks too, and agrees.
        let mut strict = Strict { all: &p, loaded: 0..0, loads: 0 };
        let one = weld_one_table(p.len(), &mut strict, 7, |k| u64::from(k[0])).unwrap();
        assert_eq!(one.1, whole.1);
        assert_eq!(bits(&one.0), bits(&whole.0));
    }

    #[test]
    fn a_welded_cube_keeps_its_edges_under_the_default_crease() {
        let (p, t) = soup("cube");
        let (p, t) = weld(&p, &t);
        assert_eq!(p.len(), 8);
        let (pos, nrm, tri) = crease_normals(&p, &t, 30.0, NormalWeighting::Area);
        // Each corner of the cube splits into its three faces' normals: 24 vertices.
        assert_eq!(pos.len(), 24);
        for (f, tr) in tri.iter().enumerate() {
            let [a, b, c] = tr.map(|i| pos[i as usize]);
            let face = (b - a).cross(c - a).normalize();
            assert!(tr.iter().all(|&i| (nrm[i as usize] - face).length() < 1e-6), "face {f}");
        }
        // With no crease, corners are smooth: the normals point along the diagonals.
        let (pos, nrm, _) = crease_normals(&p, &t, 180.0, NormalWeighting::Angle);
        assert_eq!(pos.len(), 8);
        assert!(nrm.iter().zip(&pos).all(|(n, p)| (*n - p.normalize()).length() < 1e-6));
    }

    #[test]
    fn a_fine_sphere_stays_smooth() {
        let (p, t) = soup("sphere:32x16");
        let (p, t) = weld(&p, &t);
        let (pos, nrm, _) = crease_normals(&p, &t, 30.0, NormalWeighting::Area);
        assert_eq!(pos.len(), p.len(), "no vertex split");
        assert!(nrm.iter().zip(&pos).all(|(n, p)| n.dot(p.normalize()) > 0.99));
    }

    /// 100k triangles around one vertex, all alike (a file of one triangle repeated) and all
    /// different (a cone's apex): linear time, and the normals still sensible.
    #[test]
    fn a_vertex_of_many_faces_costs_linear_time() {
        let n = 100_000u32;
        let mut p = vec![Vec3::ZERO];
        let mut t = Vec::new();
        for i in 0..n {
            let a = i as f32 / n as f32 * std::f32::consts::TAU;
            let b = (i + 1) as f32 / n as f32 * std::f32::consts::TAU;
            p.push(Vec3::new(a.cos(), a.sin(), -1.0));
            p.push(Vec3::new(b.cos(), b.sin(), -1.0));
            t.push([0, 2 * i + 1, 2 * i + 2]);
        }
        let (pos, nrm, tri) = crease_normals(&p, &t, 30.0, NormalWeighting::Area);
        assert_eq!(tri.len(), t.len());
        // The apex's normals point up the cone's axis (+Z), more or less, never down.
        let apex: Vec<Vec3> = tri.iter().map(|tr| nrm[tr[0] as usize]).collect();
        assert!(apex.iter().all(|n| n.z > 0.5), "{:?}", apex.iter().find(|n| n.z <= 0.5));
        assert!(pos.len() < p.len() + 64);
        // The same triangle 100k times: one output vertex per corner position.
        let same: Vec<[u32; 3]> = (0..n).map(|_| [0, 1, 2]).collect();
        let (pos, nrm, _) = crease_normals(&p[..3], &same, 30.0, NormalWeighting::Area);
        assert_eq!(pos.len(), 3);
        assert!(nrm.iter().all(|n| n.is_finite()));
        // (Quadratic, as it was, this test took over 60 s; the CLI's hostile corpus runs the
        // same fan under a time cap.)
    }

    #[test]
    fn degenerate_triangles_are_counted_and_dropped() {
        let p = vec![Vec3::ZERO, Vec3::X, Vec3::Y, Vec3::new(2.0, 0.0, 0.0)];
        let mut t = vec![[0, 1, 2], [0, 0, 1], [0, 1, 3]];
        assert_eq!(drop_degenerate(&p, &mut t), 2);
        assert_eq!(t, vec![[0, 1, 2]]);
    }
}
