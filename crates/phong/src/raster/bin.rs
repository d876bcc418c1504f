//! Binning: the list of triangles touching each 64 x 64 tile, in submission order, so that
//! tiles can be rasterised independently (one thread per tile) and still draw triangles in
//! the order the depth test's ties need.

use super::{Setups, TILE};

/// Per-tile lists of setup ids.
#[derive(Default)]
pub(crate) struct Bins {
    /// Tiles across.
    pub tiles_x: usize,
    /// Row-major, one list per tile.
    pub lists: Vec<Vec<u32>>,
}

impl Bins {
    /// Bins every setup by its pixel bounds, reusing the lists' memory.
    pub(crate) fn fill(&mut self, setups: &Setups, width: u32, height: u32) {
        let tiles_x = (width as usize).div_ceil(TILE);
        let tiles_y = (height as usize).div_ceil(TILE);
        self.tiles_x = tiles_x;
        self.lists.resize_with(tiles_x * tiles_y, Vec::new);
        self.lists.truncate(tiles_x * tiles_y);
        for list in &mut self.lists {
            list.clear();
        }
        for (first, chunk) in setups.chunks() {
            for (id, s) in (first..).zip(chunk) {
                let [x0, y0, x1, y1] = s.bounds.map(|v| v as usize / TILE);
                if x0 == x1 && y0 == y1 {
                    // Most triangles of a dense mesh lie in one tile.
                    self.lists[y0 * tiles_x + x0].push(id);
                    continue;
                }
                for ty in y0..=y1 {
                    for tx in x0..=x1 {
                        self.lists[ty * tiles_x + tx].push(id);
                    }
                }
            }
        }
    }
}
