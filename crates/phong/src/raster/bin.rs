//! Binning: the list of triangles touching each 64 x 64 tile, in submission order, so that
//! tiles can be rasterised independently (one thread per tile) and still draw triangles in
//! the order the depth test's ties need.
//!
//! Binning runs in parallel over groups of consecutive setup chunks, each into lists of its
//! own; a tile's triangles are its lists group by group, which is still the draw order. (One
//! thread binning everything was 1 ms of the 100k torus's 11 ms frame on 2 threads.)
//!
//! A frame's bins hold one entry per triangle per tile it touches: 100k full-screen
//! triangles at 16384 x 16384 would be 6.5 billion. [`Bins::passes_of`] cuts such a frame into
//! passes of whole tile rows of at most [`PASS_ENTRIES`] entries each, binned and drawn one
//! after another, so that binning memory stays bounded whatever the triangles' sizes.

use super::setup::Part;
use super::{Setups, TILE};
use rayon::prelude::*;

/// Per-tile lists of setup ids, per group of setup chunks.
#[derive(Default)]
pub(crate) struct Bins {
    /// Tiles across.
    pub tiles_x: usize,
    /// Tiles in all.
    pub tiles: usize,
    /// `[group][tile]`: the ids binned by each group, in order.
    groups: Vec<Vec<Vec<u32>>>,
    used: usize,
    /// The tile rows binned: this pass's.
    rows: std::ops::Range<usize>,
    /// The pixels of the bounds of the setups whose first row this pass holds, summed: what
    /// drawing them can cost, for [`crate::RenderOptions::max_fill`].
    pub area: u64,
}

/// The most bin entries one pass holds (4 bytes each: 256 MB).
pub(crate) const PASS_ENTRIES: u64 = 1 << 26;

impl Bins {
    /// The tile rows of each pass for `setups` in an image of `height` pixels: one pass of
    /// every row when its entries fit `per_pass` ([`PASS_ENTRIES`]; all but pathological
    /// frames: the count is a multiply per setup), else runs of rows that do, with the pixels
    /// of every setup's bounds, summed (as [`Bins::area`] over all passes). `Err(entries)`
    /// when the frame has more than `budget` entries.
    pub(crate) fn passes_of(
        setups: &Setups,
        height: u32,
        budget: u64,
        per_pass: u64,
    ) -> Result<(Vec<std::ops::Range<usize>>, u64), u64> {
        let rows = (height as usize).div_ceil(TILE);
        let span = |b: [i32; 4]| {
            let [x0, y0, x1, y1] = b.map(|v| v as usize / TILE);
            (x1 - x0 + 1, y0, y1)
        };
        let each = |f: &mut dyn FnMut([i32; 4])| {
            for (_, part) in setups.chunks() {
                part.tris.iter().for_each(|t| f(t.bounds));
                part.backs.iter().for_each(|b| f(b.bounds));
            }
        };
        let (mut total, mut area) = (0u64, 0u64);
        each(&mut |b| {
            let (w, y0, y1) = span(b);
            total += (w * (y1 - y0 + 1)) as u64;
            area += pixels(b);
        });
        if total > budget {
            return Err(total);
        }
        if total <= per_pass {
            return Ok((std::iter::once(0..rows).collect(), area));
        }
        let mut per_row = vec![0u64; rows];
        each(&mut |b| {
            let (w, y0, y1) = span(b);
            per_row[y0..=y1].iter_mut().for_each(|r| *r += w as u64);
        });
        let mut passes = Vec::new();
        let (mut start, mut sum) = (0, 0u64);
        for (r, &n) in per_row.iter().enumerate() {
            if sum + n > per_pass && r > start {
                passes.push(start..r);
                (start, sum) = (r, 0);
            }
            sum += n;
        }
        passes.push(start..rows);
        Ok((passes, area))
    }

    /// Bins every setup by its pixel bounds, reusing the lists' memory.
    pub(crate) fn fill(&mut self, setups: &Setups, width: u32, height: u32) {
        let rows = (height as usize).div_ceil(TILE);
        self.fill_rows(setups, width, rows, 0..rows, u64::MAX);
    }

    /// Bins the setups touching tile rows `rows` of an image `width` pixels wide: tile `t`
    /// (numbered over the whole image) of those rows is then [`Bins::lists`]`(t)`. Stops, and
    /// returns `false`, rather than hold over `cap` entries: the frame then needs passes.
    /// (Counting as it bins costs nothing measurable; a count before binning read every
    /// setup's bounds once more, 3-5% of the 100k torus's frame.)
    pub(crate) fn fill_rows(
        &mut self,
        setups: &Setups,
        width: u32,
        all_rows: usize,
        rows: std::ops::Range<usize>,
        cap: u64,
    ) -> bool {
        let tiles_x = (width as usize).div_ceil(TILE);
        let tiles = tiles_x * rows.len();
        (self.tiles_x, self.tiles) = (tiles_x, tiles_x * all_rows);
        self.rows = rows.clone();
        let chunks: Vec<([u32; 2], &Part)> = setups.chunks().collect();
        // Two groups per thread, so a slow group does not hold the other thread up; never
        // more groups than chunks (each group's lists cost a vector per tile).
        let groups = (2 * rayon::current_num_threads()).clamp(1, chunks.len().max(1));
        let per_group = chunks.len().div_ceil(groups).max(1);
        self.used = chunks.len().div_ceil(per_group);
        if self.groups.len() < self.used {
            self.groups.resize_with(self.used, Vec::new);
        }
        let share = cap / self.used.max(1) as u64;
        let (fits, area) = self.groups[..self.used]
            .par_iter_mut()
            .zip(chunks.par_chunks(per_group))
            .map(|(lists, chunks)| {
                lists.resize_with(tiles, Vec::new);
                lists.truncate(tiles);
                for list in lists.iter_mut() {
                    list.clear();
                }
                let (mut room, mut area) = (share, 0u64);
                let fits = chunks
                    .iter()
                    .all(|&(first, part)| bin_chunk(part, first, tiles_x, rows.clone(), lists, (&mut room, &mut area)));
                (fits, area)
            })
            .reduce(|| (true, 0), |a, b| (a.0 && b.0, a.1 + b.1));
        self.area = area;
        fits
    }

    /// The ids of the setups touching tile `t` (of the rows binned), in draw order, as
    /// consecutive lists.
    pub(crate) fn lists(&self, t: usize) -> impl Iterator<Item = &[u32]> {
        let t = t - self.rows.start * self.tiles_x;
        self.groups[..self.used].iter().map(move |g| g[t].as_slice())
    }

    /// Whether no setup touches tile `t`.
    pub(crate) fn is_empty(&self, t: usize) -> bool {
        self.lists(t).all(<[u32]>::is_empty)
    }
}

/// The pixels of the inclusive bounds `[x0, y0, x1, y1]`.
fn pixels([x0, y0, x1, y1]: [i32; 4]) -> u64 {
    (x1 - x0 + 1).max(0) as u64 * (y1 - y0 + 1).max(0) as u64
}

/// Appends the ids of `part`'s whole setups and backs (the first of each is `first`, the
/// others follow by one) to the lists of the tiles their bounds touch, in draw order: the
/// two lists merged by source triangle (a triangle's pieces are all whole, or it is one back).
/// `false`, with the lists part filled, where that would take more than `room` entries.
fn bin_chunk(
    part: &Part,
    [first, first_back]: [u32; 2],
    tiles_x: usize,
    rows: std::ops::Range<usize>,
    lists: &mut [Vec<u32>],
    (room, area): (&mut u64, &mut u64),
) -> bool {
    let (tris, backs) = (&part.tris, &part.backs);
    let (mut i, mut j) = (0, 0);
    loop {
        let back = match (tris.get(i), backs.get(j)) {
            (Some(s), Some(b)) => b.prim < s.prim,
            (Some(_), None) => false,
            (None, Some(_)) => true,
            (None, None) => break,
        };
        let (id, bounds) = if back {
            j += 1;
            (first_back + j as u32 - 1, backs[j - 1].bounds)
        } else {
            i += 1;
            (first + i as u32 - 1, tris[i - 1].bounds)
        };
        let [x0, y0, x1, y1] = bounds.map(|v| v as usize / TILE);
        if y0 >= rows.start {
            *area += pixels(bounds);
        }
        let (ty0, ty1) = (y0.max(rows.start), y1.min(rows.end.saturating_sub(1)));
        let n = ((x1 - x0 + 1) * (ty1 + 1).saturating_sub(ty0)) as u64;
        if n > *room {
            return false;
        }
        *room -= n;
        if x0 == x1 && y0 == y1 {
            // Most triangles of a dense mesh lie in one tile.
            if n == 1 {
                lists[(y0 - rows.start) * tiles_x + x0].push(id);
            }
            continue;
        }
        for ty in ty0..=ty1 {
            for tx in x0..=x1 {
                lists[(ty - rows.start) * tiles_x + tx].push(id);
            }
        }
    }
    true
}
