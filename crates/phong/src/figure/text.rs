//! Labels in a real font: DejaVu Sans, cut to Latin-1 and Greek (embedded), laid out and
//! anti-aliased with `ab_glyph`, and blended onto an [`Image`].

use crate::output::Image;
use ab_glyph::{point, Font, FontRef, PxScale, ScaleFont};

/// DejaVu Sans: ASCII, Latin-1 (so Spanish labels get their accents), Greek and a few symbols;
/// licence in `assets/DejaVuSans-LICENSE.txt`, made by `scripts/subset-font.sh`.
const FONT: &[u8] = include_bytes!("../../assets/DejaVuSans-Latin1.ttf");

fn font() -> FontRef<'static> {
    // A constant of this crate, checked by `tests::the_embedded_font_parses`.
    FontRef::try_from_slice(FONT).expect("the embedded font parses")
}

/// A rectangle of pixels: left, top, width, height.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Rect {
    /// Left column.
    pub x: i32,
    /// Top row.
    pub y: i32,
    /// Width in pixels.
    pub w: u32,
    /// Height in pixels.
    pub h: u32,
}

impl Rect {
    /// Whether `other` lies wholly inside this one.
    #[must_use]
    pub fn contains(&self, other: &Rect) -> bool {
        other.x >= self.x
            && other.y >= self.y
            && other.x + other.w as i32 <= self.x + self.w as i32
            && other.y + other.h as i32 <= self.y + self.h as i32
    }

    /// Whether pixel `(x, y)` is inside.
    #[must_use]
    pub fn has(&self, x: i32, y: i32) -> bool {
        x >= self.x && y >= self.y && x < self.x + self.w as i32 && y < self.y + self.h as i32
    }
}

/// How far `text` reaches at `px` pixels per em: its advance width and its line height
/// (ascent plus descent).
#[must_use]
pub fn measure(text: &str, px: f32) -> (f32, f32) {
    let font = font();
    let f = font.as_scaled(PxScale::from(px));
    let mut width = 0.0;
    let mut last = None;
    for c in text.chars() {
        let id = f.glyph_id(c);
        if let Some(prev) = last {
            width += f.kern(prev, id);
        }
        width += f.h_advance(id);
        last = Some(id);
    }
    (width, f.ascent() - f.descent())
}

/// The largest size up to `px` at which `text` fits in `max_width` pixels (never below 6).
#[must_use]
pub fn fit(text: &str, px: f32, max_width: f32) -> f32 {
    let (w, _) = measure(text, px);
    if w <= max_width || w == 0.0 {
        px
    } else {
        (px * max_width / w).max(6.0)
    }
}

/// Where text goes in its box, across.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Align {
    /// From the box's left edge.
    Left,
    /// Centred.
    Center,
    /// Up to the box's right edge.
    Right,
}

/// Draws one line of `text` in `color` at `px` pixels per em inside `area` (vertically
/// centred; across as `align` says; clipped to the image), blending the glyphs' coverage over
/// what is there. Returns the pixels it inked (empty for blank text).
pub fn draw(image: &mut Image, area: Rect, text: &str, px: f32, color: [u8; 3], align: Align) -> Rect {
    let font = font();
    let f = font.as_scaled(PxScale::from(px));
    let (width, height) = measure(text, px);
    let left = match align {
        Align::Left => area.x as f32,
        Align::Center => area.x as f32 + (area.w as f32 - width) / 2.0,
        Align::Right => area.x as f32 + area.w as f32 - width,
    };
    let baseline = area.y as f32 + (area.h as f32 - height) / 2.0 + f.ascent();
    let (mut x, mut last) = (left, None);
    let (mut x0, mut y0, mut x1, mut y1) = (i32::MAX, i32::MAX, i32::MIN, i32::MIN);
    for c in text.chars() {
        let id = f.glyph_id(c);
        if let Some(prev) = last {
            x += f.kern(prev, id);
        }
        let glyph = id.with_scale_and_position(px, point(x.round(), baseline.round()));
        x += f.h_advance(id);
        last = Some(id);
        let Some(outline) = font.outline_glyph(glyph) else { continue };
        let b = outline.px_bounds();
        outline.draw(|gx, gy, coverage| {
            let (px_x, px_y) = (b.min.x as i32 + gx as i32, b.min.y as i32 + gy as i32);
            if coverage <= 0.0 || px_x < 0 || px_y < 0 || px_x >= image.width as i32 || px_y >= image.height as i32 {
                return;
            }
            let i = 3 * (px_y as usize * image.width as usize + px_x as usize);
            let a = coverage.min(1.0);
            for (dst, &src) in image.data[i..i + 3].iter_mut().zip(&color) {
                *dst = (f32::from(*dst) * (1.0 - a) + f32::from(src) * a).round() as u8;
            }
            (x0, y0, x1, y1) = (x0.min(px_x), y0.min(px_y), x1.max(px_x), y1.max(px_y));
        });
    }
    if x1 < x0 {
        return Rect::default();
    }
    Rect { x: x0, y: y0, w: (x1 - x0 + 1) as u32, h: (y1 - y0 + 1) as u32 }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn blank(w: u32, h: u32) -> Image {
        Image { width: w, height: h, data: vec![255; (w * h * 3) as usize] }
    }

    #[test]
    fn the_embedded_font_parses_and_has_spanish_letters() {
        let f = font();
        for c in "AZaz09áéíóúñÑ¿¡ü×·–α".chars() {
            assert_ne!(f.glyph_id(c).0, 0, "{c} missing from the embedded font");
        }
    }

    /// Ink lands inside the box, centred, and nowhere else; wider text measures wider.
    #[test]
    fn draws_inside_its_box() {
        let mut img = blank(200, 60);
        let area = Rect { x: 20, y: 10, w: 160, h: 40 };
        let ink = draw(&mut img, area, "Gouraud", 20.0, [0, 0, 0], Align::Center);
        assert!(ink.w > 40 && ink.h > 10, "{ink:?}");
        assert!(area.contains(&ink), "{ink:?} outside {area:?}");
        let centre = ink.x + ink.w as i32 / 2;
        assert!((centre - 100).abs() <= 3, "centred at {centre}");
        for y in 0..60 {
            for x in 0..200 {
                let p = img.pixel(x, y);
                if p != [255; 3] {
                    assert!(ink.has(x as i32, y as i32), "ink at ({x}, {y}) outside {ink:?}");
                }
            }
        }
        assert!(measure("Phong shading", 20.0).0 > measure("Phong", 20.0).0);
        assert!(fit("a long label indeed", 40.0, 50.0) < 40.0);
        assert_eq!(fit("ok", 12.0, 500.0), 12.0);
    }

    #[test]
    fn blank_and_clipped_text_do_not_panic() {
        let mut img = blank(10, 10);
        assert_eq!(
            draw(&mut img, Rect { x: 0, y: 0, w: 10, h: 10 }, "   ", 12.0, [0; 3], Align::Left),
            Rect::default()
        );
        draw(&mut img, Rect { x: -50, y: -5, w: 100, h: 10 }, "clipped at every side", 30.0, [0; 3], Align::Left);
    }
}
