//! Binning: the list of triangles touching each 64 x 64 tile, in submission order, so that
//! tiles can be rasterised independently (one thread per tile) and still draw triangles in
//! the order the depth test's ties need.
//!
//! Binning runs in parallel over groups of consecutive setup chunks, each into lists of its
//! own; a tile's triangles are its lists group by group, which is still the draw order. (One
//! thread binning everything was 1 ms of the 100k torus's 11 ms frame on 2 threads.)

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
}

impl Bins {
    /// Bins every setup by its pixel bounds, reusing the lists' memory.
    pub(crate) fn fill(&mut self, setups: &Setups, width: u32, height: u32) {
        let tiles_x = (width as usize).div_ceil(TILE);
        let tiles = tiles_x * (height as usize).div_ceil(TILE);
        (self.tiles_x, self.tiles) = (tiles_x, tiles);
        let chunks: Vec<([u32; 2], &Part)> = setups.chunks().collect();
        // Two groups per thread, so a slow group does not hold the other thread up; never
        // more groups than chunks (each group's lists cost a vector per tile).
        let groups = (2 * rayon::current_num_threads()).clamp(1, chunks.len().max(1));
        let per_group = chunks.len().div_ceil(groups).max(1);
        self.used = chunks.len().div_ceil(per_group);
        if self.groups.len() < self.used {
            self.groups.resize_with(self.used, Vec::new);
        }
        self.groups[..self.used].par_iter_mut().zip(chunks.par_chunks(per_group)).for_each(|(lists, chunks)| {
            lists.resize_with(tiles, Vec::new);
            lists.truncate(tiles);
            for list in lists.iter_mut() {
                list.clear();
            }
            for &(first, part) in chunks {
                bin_chunk(part, first, tiles_x, lists);
            }
        });
    }

    /// The ids of the setups touching tile `t`, in draw order, as consecutive lists.
    pub(crate) fn lists(&self, t: usize) -> impl Iterator<Item = &[u32]> {
        self.groups[..self.used].iter().map(move |g| g[t].as_slice())
    }

    /// Whether no setup touches tile `t`.
    pub(crate) fn is_empty(&self, t: usize) -> bool {
        self.lists(t).all(<[u32]>::is_empty)
    }
}

/// Appends the ids of `part`'s whole setups and backs (the first of each is `first`, the
/// others follow by one) to the lists of the tiles their bounds touch, in draw order: the
/// two lists merged by source triangle (a triangle's pieces are all whole, or it is one back).
fn bin_chunk(part: &Part, [first, first_back]: [u32; 2], tiles_x: usize, lists: &mut [Vec<u32>]) {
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
        if x0 == x1 && y0 == y1 {
            // Most triangles of a dense mesh lie in one tile.
            lists[y0 * tiles_x + x0].push(id);
            continue;
        }
        for ty in y0..=y1 {
            for tx in x0..=x1 {
                lists[ty * tiles_x + tx].push(id);
            }
        }
    }
}
