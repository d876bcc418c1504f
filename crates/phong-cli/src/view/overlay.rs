//! What the viewer draws over the render: a status line (mesh, material, shading, specular,
//! ms/frame) and the list of keys.

use phong::figure::text::{self, Align, Rect};
use phong::Image;

/// The keys, as the help overlay lists them.
pub const KEYS: &[(&str, &str)] = &[
    ("drag", "orbit the camera"),
    ("wheel", "zoom;  shift+wheel: field of view"),
    ("right drag", "move the light"),
    ("L", "next light for the right drag"),
    ("click", "explain the pixel (Esc closes it)"),
    ("F  G  P", "flat / Gouraud / Phong shading"),
    ("B", "Phong (R·V) / Blinn-Phong (N·H) specular"),
    ("[  ]  1-9", "previous / next / lecture material"),
    ("A  D  S", "ambient / diffuse / specular term on or off"),
    ("M", "next mesh"),
    ("R", "reset the view"),
    ("Ctrl+S", "save a PNG (as phong render would)"),
    ("Tab", "this status line on or off"),
    ("H  ?", "this help"),
    ("Esc  Q", "quit"),
];

/// Divides the pixels of `area` by `by`, for text to stand on.
fn shade(image: &mut Image, area: Rect, by: u8) {
    let (w, h) = (image.width as i32, image.height as i32);
    for y in area.y.max(0)..(area.y + area.h as i32).min(h) {
        for x in area.x.max(0)..(area.x + area.w as i32).min(w) {
            let i = 3 * (y as usize * image.width as usize + x as usize);
            for c in &mut image.data[i..i + 3] {
                *c /= by;
            }
        }
    }
}

/// The size of the overlay's text for a window `height` pixels high (and `scale` HiDPI).
pub fn text_px(height: u32, scale: f64) -> f32 {
    ((14.0 * scale) as f32).clamp(8.0, (height as f32 / 6.0).max(8.0))
}

/// The band the status line takes at the bottom of a `width x height` picture.
pub fn status_band(width: u32, height: u32, scale: f64) -> Rect {
    let h = (text_px(height, scale) * 1.7).ceil() as u32;
    let h = h.min(height);
    Rect { x: 0, y: (height - h) as i32, w: width, h }
}

/// Draws the status line.
pub fn status(image: &mut Image, line: &str, scale: f64) {
    let band = status_band(image.width, image.height, scale);
    shade(image, band, 2);
    let px = text_px(image.height, scale);
    let pad = (px * 0.6) as i32;
    let area = Rect { x: band.x + pad, w: band.w.saturating_sub(2 * pad as u32), ..band };
    text::draw(image, area, line, text::fit(line, px, area.w as f32), [240; 3], Align::Left);
}

/// Draws the list of keys in a box in the middle.
pub fn help(image: &mut Image, scale: f64) {
    // As large as the status line's text, or smaller where the window is too small for the box.
    let widths = |px: f32| {
        let key_w = KEYS.iter().map(|(k, _)| text::measure(k, px).0).fold(0.0, f32::max).ceil() as i32;
        let what_w = KEYS.iter().map(|(_, w)| text::measure(w, px).0).fold(0.0, f32::max).ceil() as i32;
        (key_w, what_w)
    };
    // The box is px * (text widths per px + 3 pads of 1.2) wide, px * (1.45 a line + 2 pads)
    // high: the largest px up to the status line's at which it takes 95% of the window at most.
    let base = text_px(image.height, scale);
    let (kw, ww) = widths(base);
    let per_px_w = (kw + ww) as f32 / base + 3.6;
    let per_px_h = 1.45 * KEYS.len() as f32 + 2.4;
    let px = base.min(0.95 * image.width as f32 / per_px_w).min(0.95 * image.height as f32 / per_px_h).max(6.0);
    let line = (px * 1.45).ceil() as i32;
    let (key_w, what_w) = widths(px);
    let pad = (px * 1.2) as i32;
    let (bw, bh) = (key_w + what_w + 3 * pad, line * KEYS.len() as i32 + 2 * pad);
    let (x0, y0) = ((image.width as i32 - bw) / 2, (image.height as i32 - bh) / 2);
    shade(image, Rect { x: x0, y: y0, w: bw.max(0) as u32, h: bh.max(0) as u32 }, 4);
    for (i, (key, what)) in KEYS.iter().enumerate() {
        let y = y0 + pad + i as i32 * line;
        let row = |x, w| Rect { x, y, w, h: line as u32 };
        text::draw(image, row(x0 + pad, key_w as u32), key, px, [255, 220, 120], Align::Right);
        text::draw(image, row(x0 + 2 * pad + key_w, what_w as u32), what, px, [240; 3], Align::Left);
    }
}

/// Draws `lines` (a pixel's explanation) in a box at the top left, the text as large as the
/// status line's or smaller, so that the box fits the window.
pub fn panel(image: &mut Image, lines: &[String], scale: f64) {
    let base = text_px(image.height, scale);
    let widest = |px: f32| lines.iter().map(|l| text::measure(l, px).0).fold(0.0, f32::max);
    let per_px_w = widest(base) / base + 2.4;
    let per_px_h = 1.35 * lines.len() as f32 + 2.4;
    let px = base.min(0.97 * image.width as f32 / per_px_w).min(0.97 * image.height as f32 / per_px_h).max(5.0);
    let (line, pad) = ((px * 1.35).ceil() as i32, (px * 1.2) as i32);
    let (bw, bh) = (widest(px).ceil() as i32 + 2 * pad, line * lines.len() as i32 + 2 * pad);
    let (x0, y0) = (pad / 2, pad / 2);
    shade(image, Rect { x: x0, y: y0, w: bw.max(0) as u32, h: bh.max(0) as u32 }, 4);
    for (i, l) in lines.iter().enumerate() {
        let area = Rect { x: x0 + pad, y: y0 + pad + i as i32 * line, w: (bw - 2 * pad).max(0) as u32, h: line as u32 };
        text::draw(image, area, l, px, [240; 3], Align::Left);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_status_line_inks_only_its_band() {
        let mut img = Image { width: 320, height: 200, data: vec![250; 320 * 200 * 3] };
        status(&mut img, "teapot · gold · Phong · R·V · 3.2 ms", 1.0);
        let band = status_band(320, 200, 1.0);
        assert_eq!(band.y + band.h as i32, 200);
        for y in 0..200 {
            for x in 0..320 {
                assert_eq!(img.pixel(x, y) != [250; 3], band.has(x as i32, y as i32), "({x}, {y})");
            }
        }
        let mut img = Image { width: 640, height: 480, data: vec![0; 640 * 480 * 3] };
        help(&mut img, 1.0);
        assert!(img.data.iter().filter(|&&c| c > 100).count() > 1000);
        // A probe's panel: inked, in the top-left part, within the window.
        let mut img = Image { width: 320, height: 200, data: vec![250; 320 * 200 * 3] };
        let lines: Vec<String> = (0..40).map(|i| format!("line {i}: N.L = 0.5, L = (0.1, 0.2, 0.3)")).collect();
        panel(&mut img, &lines, 1.0);
        assert_eq!(img.pixel(319, 199), [250; 3], "the panel reaches the far corner");
        assert_ne!(img.pixel(4, 4), [250; 3]);
    }
}
