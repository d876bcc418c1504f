//! Properties of the rasteriser, checked on the real stages (clip, setup, bin, rasterise):
//! triangles that share edges cover every pixel exactly once, with or without clipping.

use super::setup::Back;
use super::{
    by_id, rasterize_tile, setup_triangles, Barycentrics, Bins, Cull, Planes, Setup, Setups, Viewport, Visibility,
    EMPTY, NO_PAINT, TILE,
};

fn setups_of(clip: &[Vec4], triangles: &[[u32; 3]], t: Viewport) -> Setups {
    let mut s = Setups::default();
    setup_triangles(clip, triangles, t, &mut s);
    s
}

fn viewport(width: u32, height: u32, cull: Cull) -> Viewport {
    Viewport { width, height, cull, barycentrics: true, clockwise_first: false }
}

/// Every setup's id of an image of at most one tile, in draw order (as binning lists them).
fn ids_of(setups: &Setups) -> Vec<u32> {
    let mut bins = Bins::default();
    bins.fill(setups, TILE as u32, TILE as u32);
    assert_eq!(bins.tiles, 1);
    bins.lists(0).flatten().copied().collect()
}
use glam::{Vec3, Vec4};

/// A small deterministic generator (xorshift), so failures reproduce.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> f32 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        (self.0 >> 40) as f32 / (1u64 << 24) as f32
    }
}

/// How many triangles cover each pixel, each triangle rasterised alone through the real path.
fn coverage(clip: &[Vec4], triangles: &[[u32; 3]], w: u32, h: u32) -> Vec<u32> {
    let setups = setups_of(clip, triangles, viewport(w, h, Cull::None));
    let mut bins = Bins::default();
    bins.fill(&setups, w, h);
    let mut count = vec![0u32; (w * h) as usize];
    let mut vis = Visibility::new();
    for ti in 0..bins.tiles {
        let (x0, y0) = ((ti % bins.tiles_x * TILE) as i32, (ti / bins.tiles_x * TILE) as i32);
        let (tw, th) = ((w as i32 - x0).min(TILE as i32), (h as i32 - y0).min(TILE as i32));
        for &s in bins.lists(ti).flatten() {
            rasterize_tile(&mut vis, (&setups, triangles), [&[s][..]], x0, y0, tw, th, by_id, NO_PAINT);
            for y in 0..th {
                for x in 0..tw {
                    if vis.label((y as usize) * TILE + x as usize) != EMPTY {
                        count[((y0 + y) as u32 * w + (x0 + x) as u32) as usize] += 1;
                    }
                }
            }
        }
    }
    count
}

/// A grid of `n x n` cells over NDC [-1.2, 1.2]^2 (past the image on every side), vertices
/// jittered to multiples of half a pixel (so many edges run exactly through pixel centres),
/// each cell split along a random diagonal, each vertex given a random `w` (the projection
/// is unchanged, the arithmetic is not).
fn jittered_grid(rng: &mut Rng, n: usize, w: u32, h: u32) -> (Vec<Vec4>, Vec<[u32; 3]>) {
    let mut clip = Vec::new();
    for j in 0..=n {
        for i in 0..=n {
            let (mut x, mut y) = (-1.2 + 2.4 * i as f32 / n as f32, -1.2 + 2.4 * j as f32 / n as f32);
            if i > 0 && i < n && j > 0 && j < n {
                x += (rng.next() - 0.5) * 1.2 / n as f32;
                y += (rng.next() - 0.5) * 1.2 / n as f32;
            }
            // Snap to half pixels in window space.
            let snap =
                |v: f32, size: u32| ((v * 0.5 + 0.5) * size as f32 * 2.0).round() / (size as f32 * 2.0) * 2.0 - 1.0;
            let (x, y) = (snap(x, w), snap(y, h));
            let ww = 0.5 + 2.0 * rng.next();
            clip.push(Vec4::new(x * ww, y * ww, 0.3 * ww, ww));
        }
    }
    let at = |i: usize, j: usize| (j * (n + 1) + i) as u32;
    let mut tris = Vec::new();
    for j in 0..n {
        for i in 0..n {
            let (a, b, c, d) = (at(i, j), at(i + 1, j), at(i + 1, j + 1), at(i, j + 1));
            if rng.next() < 0.5 {
                tris.extend([[a, b, c], [a, c, d]]);
            } else {
                tris.extend([[a, b, d], [b, c, d]]);
            }
        }
    }
    (clip, tris)
}

#[test]
fn shared_edges_cover_every_pixel_exactly_once() {
    let mut rng = Rng(0x9e37_79b9_7f4a_7c15);
    // Coarse grids (cells of 16 pixels or more: 256 x 256 / 5, 300 x 200 / 3) take the
    // edge-walking paths, the others the blocks of 8 or 16 columns; the 8 x 16384 image's
    // triangles are narrow but so tall that their edge values overflow i32 and they are walked
    // instead. (Jitter stays below half a cell, so no triangle folds over its neighbour, even
    // with the snapping.)
    for (w, h, n) in [
        (64, 64, 7),
        (97, 61, 13),
        (200, 130, 40),
        (1, 1, 3),
        (5, 300, 9),
        (64, 64, 60),
        (90, 70, 64),
        (8, 16384, 3),
        (256, 256, 5),
        (300, 200, 3),
    ] {
        let (clip, tris) = jittered_grid(&mut rng, n, w, h);
        let count = coverage(&clip, &tris, w, h);
        let wrong: Vec<usize> = (0..count.len()).filter(|&i| count[i] != 1).collect();
        assert!(
            wrong.is_empty(),
            "{w}x{h}: {} pixels not covered exactly once, first at {:?} (count {})",
            wrong.len(),
            wrong.first().map(|&i| (i as u32 % w, i as u32 / w)),
            count[wrong[0]]
        );
    }
}

#[test]
fn a_fan_of_thin_triangles_around_a_pixel_centre_covers_it_once() {
    // Many triangles meeting at one vertex placed exactly on a pixel centre.
    let (w, h) = (33u32, 33u32);
    let centre = Vec4::new(0.0, 0.0, 0.0, 1.0); // pixel (16, 16)'s centre is at NDC (1/33, -1/33): not this
    let px = |x: f32, y: f32| Vec4::new((x + 0.5) / w as f32 * 2.0 - 1.0, 1.0 - (y + 0.5) / h as f32 * 2.0, 0.0, 1.0);
    let mut clip = vec![px(16.0, 16.0), centre];
    let k = 37;
    for i in 0..k {
        let a = std::f32::consts::TAU * i as f32 / k as f32;
        clip.push(px(16.0 + 40.0 * a.cos(), 16.0 + 40.0 * a.sin()));
    }
    let tris: Vec<[u32; 3]> = (0..k).map(|i| [0, 2 + i as u32, 2 + ((i + 1) % k) as u32]).collect();
    let count = coverage(&clip, &tris, w, h);
    assert!(count.iter().all(|&c| c == 1), "{:?}", count.iter().filter(|&&c| c != 1).count());
}

#[test]
fn a_plane_through_the_near_plane_is_clipped_not_dropped_and_stays_watertight() {
    // The ground y = -1 from 5 units behind the camera to 50 ahead, in eye space, projected
    // with a 45 degree camera: every pixel whose ray meets it is covered exactly once.
    let (w, h) = (160u32, 120u32);
    let proj = crate::Camera::default().clip_from_view(f64::from(w) / f64::from(h)).as_mat4();
    let n = 24;
    let mut clip = Vec::new();
    let mut rng = Rng(7);
    for j in 0..=n {
        for i in 0..=n {
            let x = -50.0 + 100.0 * i as f32 / n as f32 + (rng.next() - 0.5);
            let z = 5.0 - 55.0 * j as f32 / n as f32 + (rng.next() - 0.5);
            clip.push(proj * Vec3::new(x, -1.0, z).extend(1.0));
        }
    }
    let at = |i: usize, j: usize| (j * (n + 1) + i) as u32;
    let mut tris = Vec::new();
    for j in 0..n {
        for i in 0..n {
            tris.extend([[at(i, j), at(i + 1, j), at(i + 1, j + 1)], [at(i, j), at(i + 1, j + 1), at(i, j + 1)]]);
        }
    }
    let count = coverage(&clip, &tris, w, h);
    assert!(count.iter().all(|&c| c <= 1), "double coverage");
    // Rows well below the horizon look at ground at most ~30 units away: all covered.
    for y in (h * 5 / 8)..h {
        for x in 0..w {
            assert_eq!(count[(y * w + x) as usize], 1, "pixel ({x}, {y}) not covered");
        }
    }
    // And the rows above the horizon see no ground.
    assert!(count[..(w * h / 2 - w) as usize].iter().all(|&c| c == 0));
}

#[test]
fn culling_keeps_exactly_one_side() {
    let (clip, tris) = jittered_grid(&mut Rng(3), 5, 32, 32);
    let front = setups_of(&clip, &tris, viewport(32, 32, Cull::Back)).len();
    let back = setups_of(&clip, &tris, viewport(32, 32, Cull::Front)).len();
    let all = setups_of(&clip, &tris, viewport(32, 32, Cull::None)).len();
    assert_eq!(front + back, all);
    // The grid is counter-clockwise in NDC, so every triangle is a front face.
    assert_eq!(back, 0);
}

#[test]
fn at_equal_depth_the_first_drawn_wins_whichever_way_it_faces() {
    // The same triangle twice at one depth, clockwise and counter-clockwise (a back and a
    // front face). Back faces are rasterised after front faces, so when the back face comes
    // first in draw order only the tie-break keeps it. Three sizes: a block of 8 columns, 16,
    // and a walked triangle that covers whole 8 x 8 blocks (which the back faces' depth check
    // must not skip at a tie).
    // Either side may lead (`Viewport::clockwise_first`).
    let (w, h) = (64u32, 64u32);
    for (s, clockwise_first) in [0.1f32, 0.4, 1.5].into_iter().flat_map(|s| [(s, false), (s, true)]) {
        let clip = [Vec4::new(-s, -s, 0.2, 1.0), Vec4::new(s, -0.8 * s, 0.2, 1.0), Vec4::new(0.1 * s, s, 0.2, 1.0)];
        let (front, back) = ([0, 1, 2], [0, 2, 1]);
        for order in [[back, front], [front, back]] {
            let setups = setups_of(&clip, &order, Viewport { clockwise_first, ..viewport(w, h, Cull::None) });
            let ids = ids_of(&setups);
            assert_eq!(ids.len(), 2);
            let mut vis = Visibility::new();
            rasterize_tile(&mut vis, (&setups, &order), [&ids[..]], 0, 0, w as i32, h as i32, by_id, NO_PAINT);
            let labels: Vec<u32> = (0..TILE * TILE).map(|at| vis.label(at)).filter(|&l| l != EMPTY).collect();
            assert!(!labels.is_empty(), "size {s}: nothing drawn");
            assert!(labels.iter().all(|&l| l == ids[0]), "size {s}, order {order:?}: a later triangle won a tie");
        }
    }
}

#[test]
fn a_back_face_level_with_the_front_faces_over_it_is_not_skipped() {
    // A back face inside 8 x 8 blocks that front faces drawn later in draw order cover
    // wholly, at the same depth: the depth check between the passes finds it no farther
    // than the blocks, so it is drawn, and it wins the tie as the first drawn.
    let (w, h) = (64u32, 64u32);
    let p = |x: f32, y: f32| Vec4::new(x, y, 0.2, 1.0);
    let clip = [p(-1.5, -1.5), p(1.5, -1.5), p(1.5, 1.5), p(-1.5, 1.5), p(-0.3, -0.3), p(0.3, 0.3), p(0.3, -0.2)];
    let small_back = [4, 5, 6]; // clockwise in NDC
    let cases = [([small_back, [0, 1, 2], [0, 2, 3]], true), ([[0, 1, 2], [0, 2, 3], small_back], false)];
    // Leading with clockwise faces, the quad's are the back faces: the same must hold.
    for ((order, small_wins), clockwise_first) in cases.into_iter().flat_map(|c| [(c, false), (c, true)]) {
        let setups = setups_of(&clip, &order, Viewport { clockwise_first, ..viewport(w, h, Cull::None) });
        let ids = ids_of(&setups);
        let small = ids[if small_wins { 0 } else { 2 }];
        let mut vis = Visibility::new();
        rasterize_tile(&mut vis, (&setups, &order), [&ids[..]], 0, 0, w as i32, h as i32, by_id, NO_PAINT);
        let shown = (0..TILE * TILE).filter(|&at| vis.label(at) == small).count();
        assert!((0..TILE * TILE).all(|at| vis.label(at) != EMPTY), "the quad covers the tile");
        if small_wins {
            assert!(shown > 50, "the back face drawn first shows at {shown} pixels");
        } else {
            assert_eq!(shown, 0, "the back face drawn last won a tie");
        }
    }
}

#[test]
fn painting_leaves_each_pixel_the_colour_of_the_triangle_that_wins_it() {
    // Overlapping triangles of both facings, small (one block of 8 columns), medium (two) and
    // large (walked), at three depths so that many tie, over several tiles. Each paints red
    // from its id, green and blue as its pixel's distance from its bounds' top-left corner:
    // every pixel's colour must be the one its winning triangle gives it there.
    let (w, h) = (150u32, 97u32);
    let mut rng = Rng(0x2545_f491_4f6c_dd1d);
    let mut clip = Vec::new();
    for i in 0..120 {
        let size = [0.04, 0.15, 0.9][i % 3];
        let (cx, cy) = (rng.next() * 2.2 - 1.1, rng.next() * 2.2 - 1.1);
        let z = [0.2, 0.5, 0.8][(rng.next() * 3.0) as usize % 3];
        for _ in 0..3 {
            clip.push(Vec4::new(cx + (rng.next() - 0.5) * size, cy + (rng.next() - 0.5) * size, z, 1.0));
        }
    }
    let tris: Vec<[u32; 3]> = (0..120).map(|i| [3 * i, 3 * i + 1, 3 * i + 2]).collect();
    let setups = setups_of(&clip, &tris, viewport(w, h, Cull::None));
    assert!(setups.len() > 100, "{} set up", setups.len());
    let red = |id: u32| (id * 37 + 11) % 250;
    let paint = |id: u32, _: &Setup, _: &Barycentrics| Planes {
        at: [red(id) as f32 + 0.5, 0.5, 0.5, 1.0],
        dx: [0.0, 1.0, 0.0, 0.0],
        dy: [0.0, 0.0, 1.0, 0.0],
        origin: [0; 2],
    };
    let (mut bins, mut painted) = (Bins::default(), [0; 2]);
    bins.fill(&setups, w, h);
    let mut vis = Visibility::new();
    for ti in 0..bins.tiles {
        let (x0, y0) = ((ti % bins.tiles_x * TILE) as i32, (ti / bins.tiles_x * TILE) as i32);
        let (tw, th) = ((w as i32 - x0).min(TILE as i32), (h as i32 - y0).min(TILE as i32));
        rasterize_tile(&mut vis, (&setups, &tris), bins.lists(ti), x0, y0, tw, th, by_id, Some(paint));
        for (y, x) in (0..th).flat_map(|y| (0..tw).map(move |x| (y, x))) {
            let at = y as usize * TILE + x as usize;
            let id = vis.label(at);
            if id == EMPTY {
                continue;
            }
            // A back face set up in part and drawn is the tile's to keep.
            let s = if Setups::is_back(id) { vis.resolved(vis.slot[at]).expect("resolved").0 } else { setups.get(id) };
            let (gx, gy) = ((x0 + x - s.bounds[0]).min(255) as u32, (y0 + y - s.bounds[1]).min(255) as u32);
            let want = red(id) | gx << 8 | gy << 16;
            assert_eq!(vis.color[at], want, "pixel ({}, {}), setup {id}", x0 + x, y0 + y);
            painted[usize::from(s.leads)] += 1;
        }
    }
    assert!(painted.iter().all(|&n| n > 1000), "pixels won by back and front faces: {painted:?}");
}

#[test]
fn a_back_faces_depth_floor_is_below_every_depth_it_writes() {
    // Back faces set up in part keep a lower bound of their depths, from their vertices'
    // depths and extents alone; the tiles skip them on it. Random back faces, small, large,
    // slivers, steep in depth and off the image's edge, each drawn alone once set up whole:
    // every depth written is at or above the bound, and for triangles that are not slivers the
    // bound is within 1e-5 of the least vertex depth (so it is worth having).
    let (w, h) = (256u32, 256u32);
    let mut rng = Rng(0x9e37_79b9_7f4a_7c15);
    let (mut checked, mut tight, mut fair) = (0, 0, 0);
    for i in 0..600 {
        let size = [0.01, 0.05, 0.3, 2.5][i % 4];
        let (cx, cy) = (rng.next() * 2.4 - 1.2, rng.next() * 2.4 - 1.2);
        let mut p: Vec<Vec4> = (0..3)
            .map(|_| {
                let z = if i % 3 == 0 { rng.next() * 2.0 - 1.0 } else { 0.9 + 0.05 * rng.next() };
                Vec4::new(cx + (rng.next() - 0.5) * size, cy + (rng.next() - 0.5) * size, z, 1.0)
            })
            .collect();
        if i % 2 == 0 {
            // Vertices on pixel centres, where the plane is evaluated at the vertices' depths.
            for v in &mut p {
                let centre =
                    |c: f32, size: u32| (((c * 0.5 + 0.5) * size as f32).floor() + 0.5) / size as f32 * 2.0 - 1.0;
                (v.x, v.y) = (centre(v.x, w), centre(v.y, h));
            }
        }
        if i % 5 == 0 {
            // A sliver: the third vertex nearly on the line through the first two.
            let t = rng.next();
            p[2] = p[0] + (p[1] - p[0]) * t + Vec4::new(1e-4, -1e-4, rng.next() - 0.5, 0.0);
            p[2].z = p[2].z.clamp(-1.0, 1.0);
        }
        let area = (p[1].x - p[0].x) * (p[2].y - p[0].y) - (p[2].x - p[0].x) * (p[1].y - p[0].y);
        let tri = if area < 0.0 { [0u32, 1, 2] } else { [0, 2, 1] }; // clockwise in NDC: a back face
        let setups = setups_of(&p, &[tri], viewport(w, h, Cull::None));
        let mut bins = Bins::default();
        bins.fill(&setups, w, h);
        let Some(&id) = (0..bins.tiles).flat_map(|t| bins.lists(t).flatten()).next() else { continue };
        // (Clipped ones, and slivers that snap to a front face, are set up whole.)
        let Some(&Back { z: floor, .. }) = setups.back(id) else { continue };
        let mut least = f32::INFINITY;
        let mut vis = Visibility::new();
        for ti in 0..bins.tiles {
            let (x0, y0) = ((ti % bins.tiles_x * TILE) as i32, (ti / bins.tiles_x * TILE) as i32);
            rasterize_tile(&mut vis, (&setups, &[tri]), bins.lists(ti), x0, y0, 64, 64, by_id, NO_PAINT);
            for at in 0..TILE * TILE {
                if vis.label(at) == id {
                    assert!(vis.depth[at] >= floor, "triangle {i}: depth {} under the floor {floor}", vis.depth[at]);
                    least = least.min(vis.depth[at]);
                }
            }
        }
        if least.is_finite() {
            checked += 1;
            if i % 5 != 0 {
                let nearest_vertex = p.iter().map(|v| v.z * 0.5 + 0.5).fold(f32::INFINITY, f32::min);
                fair += 1;
                tight += usize::from(nearest_vertex - floor < 1e-5);
            }
        }
    }
    assert!(checked > 200, "{checked} drawn");
    assert!(tight * 10 >= fair * 9, "the floor is within 1e-5 of the depths for {tight} of {fair}");
}

#[test]
fn a_back_faces_depth_floor_holds_where_its_plane_rounds_below_its_vertices() {
    // Vertices on pixel centres with depths across the whole range: the f32 plane, evaluated
    // at the nearest vertex's pixel, rounds below that vertex's depth for one triangle in
    // sixty or so (by 1.5e-8 to 3e-8 here), and the floor's margin must cover it. Without the
    // margin (the least vertex depth alone), this fails.
    let (w, h) = (64u32, 64u32);
    let mut rng = Rng(0x1234_5678_9abc_def1);
    let (mut below, mut drawn) = (0, 0);
    let centre = |c: f32, size: u32| (((c * 0.5 + 0.5) * size as f32).floor() + 0.5) / size as f32 * 2.0 - 1.0;
    for i in 0..4000 {
        let size = [0.05f32, 0.2, 0.8][i % 3];
        let (cx, cy) = (rng.next() * 1.6 - 0.8, rng.next() * 1.6 - 0.8);
        let p: Vec<Vec4> = (0..3)
            .map(|_| {
                let (x, y) = (cx + (rng.next() - 0.5) * size, cy + (rng.next() - 0.5) * size);
                Vec4::new(centre(x, w), centre(y, h), rng.next() * 2.0 - 1.0, 1.0)
            })
            .collect();
        let area = (p[1].x - p[0].x) * (p[2].y - p[0].y) - (p[2].x - p[0].x) * (p[1].y - p[0].y);
        let tri = if area < 0.0 { [0u32, 1, 2] } else { [0, 2, 1] }; // clockwise in NDC: a back face
        let setups = setups_of(&p, &[tri], viewport(w, h, Cull::None));
        let ids = ids_of(&setups);
        let Some(&id) = ids.first() else { continue };
        let Some(&Back { z: floor, .. }) = setups.back(id) else { continue };
        let mut vis = Visibility::new();
        rasterize_tile(&mut vis, (&setups, &[tri]), [&ids[..]], 0, 0, w as i32, h as i32, by_id, NO_PAINT);
        let depths = (0..TILE * TILE).filter(|&at| vis.label(at) == id).map(|at| vis.depth[at]);
        let least = depths.fold(f32::INFINITY, f32::min);
        if least.is_finite() {
            drawn += 1;
            assert!(least >= floor, "triangle {i}: depth {least:e} under the floor {floor:e}");
            let nearest_vertex = p.iter().map(|v| v.z * 0.5 + 0.5).fold(f32::INFINITY, f32::min);
            below += usize::from(least < nearest_vertex);
        }
    }
    assert!(drawn > 2000 && below > 10, "{below} of {drawn} drawn below their nearest vertex");
}
