//! Comparison sheets: rendered cells in a grid, with a title, a label per row and per column,
//! and optionally a caption under each cell.
//!
//! ```text
//! margin
//! |  title, centred over the whole width                          |
//! |              | column label | gap | column label | ...        |
//! | row label    | cell         | gap | cell         | ...        |
//! |              | caption      |     | caption      |            |
//!                  gap
//! | row label    | cell         | gap | cell         | ...        |
//! ```

use super::text::{self, Align, Rect};
use crate::error::{Error, Result};
use crate::output::Image;

/// Where everything of a sheet goes. Bands that are 0 wide or high are left out.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct SheetLayout {
    /// Rows of cells.
    pub rows: u32,
    /// Columns of cells.
    pub cols: u32,
    /// Width of one cell (one rendered image).
    pub cell_width: u32,
    /// Height of one cell.
    pub cell_height: u32,
    /// Space between cells, and between the row labels and the first column.
    pub gap: u32,
    /// Space around everything.
    pub margin: u32,
    /// The title's band at the top.
    pub title_height: u32,
    /// The column labels' band, over the first row.
    pub header_height: u32,
    /// The row labels' band, left of the first column.
    pub label_width: u32,
    /// The band under each cell for its caption.
    pub caption_height: u32,
}

impl SheetLayout {
    /// Width and height of the whole sheet.
    #[must_use]
    pub fn size(&self) -> (u32, u32) {
        let cell = self.cell(self.rows.saturating_sub(1), self.cols.saturating_sub(1));
        let right = cell.x as u32 + self.cell_width + self.margin;
        let bottom = cell.y as u32 + self.cell_height + self.caption_height + self.margin;
        (right, bottom)
    }

    fn label_band(&self) -> u32 {
        if self.label_width > 0 {
            self.label_width + self.gap
        } else {
            0
        }
    }

    /// The cell at `row`, `col` (from 0, top left).
    #[must_use]
    pub fn cell(&self, row: u32, col: u32) -> Rect {
        let x = self.margin + self.label_band() + col * (self.cell_width + self.gap);
        let y = self.margin
            + self.title_height
            + self.header_height
            + row * (self.cell_height + self.caption_height + self.gap);
        Rect { x: x as i32, y: y as i32, w: self.cell_width, h: self.cell_height }
    }

    /// The caption band under a cell.
    #[must_use]
    pub fn caption(&self, row: u32, col: u32) -> Rect {
        let c = self.cell(row, col);
        Rect { y: c.y + c.h as i32, h: self.caption_height, ..c }
    }

    /// The label over column `col`.
    #[must_use]
    pub fn col_label(&self, col: u32) -> Rect {
        let c = self.cell(0, col);
        Rect { y: c.y - self.header_height as i32, h: self.header_height, ..c }
    }

    /// The label left of row `row`.
    #[must_use]
    pub fn row_label(&self, row: u32) -> Rect {
        let c = self.cell(row, 0);
        Rect { x: self.margin as i32, w: self.label_width, ..c }
    }

    /// The title band.
    #[must_use]
    pub fn title(&self) -> Rect {
        let (w, _) = self.size();
        Rect { x: self.margin as i32, y: self.margin as i32, w: w - 2 * self.margin, h: self.title_height }
    }
}

/// A sheet's words and colours. Empty lists (or an empty title) leave their band out.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Labels {
    /// The line at the top.
    pub title: String,
    /// One per row.
    pub rows: Vec<String>,
    /// One per column.
    pub cols: Vec<String>,
    /// One per cell, row by row.
    pub captions: Vec<String>,
}

/// Colours and type sizes of a sheet.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Style {
    /// The paper.
    pub background: [u8; 3],
    /// The text.
    pub ink: [u8; 3],
    /// Labels' size in pixels per em.
    pub label_px: f32,
    /// The title's size.
    pub title_px: f32,
}

impl Style {
    /// Black on white, the labels' size in proportion to the cells (21 px for 256-pixel
    /// cells, from 11 to 28), the title a third larger.
    #[must_use]
    pub fn for_cells(cell_height: u32) -> Self {
        let label_px = (cell_height as f32 / 12.0).clamp(11.0, 28.0).round();
        Self { background: [255; 3], ink: [20; 3], label_px, title_px: (label_px * 4.0 / 3.0).round() }
    }
}

impl SheetLayout {
    /// The layout for `rows x cols` cells of `cell_width x cell_height` with `gap` between
    /// them, with bands sized to fit `labels` in `style` (row labels as wide as the widest, up
    /// to twice a cell; a line's height plus padding for the others).
    #[must_use]
    pub fn fit(
        rows: u32,
        cols: u32,
        cell_width: u32,
        cell_height: u32,
        gap: u32,
        labels: &Labels,
        style: &Style,
    ) -> Self {
        let pad = (style.label_px * 0.6).ceil() as u32;
        let line = |px: f32| text::measure("Ág", px).1.ceil() as u32 + pad;
        let widest = labels.rows.iter().map(|l| text::measure(l, style.label_px).0.ceil() as u32).max().unwrap_or(0);
        Self {
            rows,
            cols,
            cell_width,
            cell_height,
            gap,
            margin: gap.max(pad),
            title_height: if labels.title.is_empty() { 0 } else { line(style.title_px) + pad },
            header_height: if labels.cols.is_empty() { 0 } else { line(style.label_px) },
            label_width: if labels.rows.is_empty() { 0 } else { (widest + pad).min(2 * cell_width) },
            caption_height: if labels.captions.is_empty() { 0 } else { line(style.label_px) },
        }
    }

    /// Puts `cells` (row by row, each `cell_width x cell_height`) and `labels` on a sheet.
    ///
    /// # Errors
    /// [`Error::Invalid`] when the number of cells or labels, or a cell's size, does not match
    /// the layout, or when the sheet would be over [`crate::MAX_SIZE`].
    pub fn compose(&self, cells: &[Image], labels: &Labels, style: &Style) -> Result<Image> {
        let n = (self.rows * self.cols) as usize;
        let count = |what: &str, got: usize, want: usize| {
            if got == want {
                Ok(())
            } else {
                Err(Error::invalid("sheet", format!("{got} {what} for a {}x{} grid", self.rows, self.cols)))
            }
        };
        count("cells", cells.len(), n)?;
        if !labels.rows.is_empty() {
            count("row labels", labels.rows.len(), self.rows as usize)?;
        }
        if !labels.cols.is_empty() {
            count("column labels", labels.cols.len(), self.cols as usize)?;
        }
        if !labels.captions.is_empty() {
            count("captions", labels.captions.len(), n)?;
        }
        let (width, height) = self.size();
        if width > crate::MAX_SIZE || height > crate::MAX_SIZE {
            return Err(Error::invalid(
                "sheet",
                format!("{width}x{height} is over {}; use smaller cells", crate::MAX_SIZE),
            ));
        }
        let mut sheet = Image { width, height, data: style.background.repeat(width as usize * height as usize) };
        for (i, cell) in cells.iter().enumerate() {
            if (cell.width, cell.height) != (self.cell_width, self.cell_height) {
                return Err(Error::invalid(
                    "sheet",
                    format!(
                        "cell {} is {}x{}, not {}x{}",
                        i + 1,
                        cell.width,
                        cell.height,
                        self.cell_width,
                        self.cell_height
                    ),
                ));
            }
            let r = self.cell(i as u32 / self.cols, i as u32 % self.cols);
            let (w, x) = (3 * r.w as usize, 3 * r.x as usize);
            for y in 0..r.h as usize {
                let dst = 3 * (r.y as usize + y) * width as usize + x;
                sheet.data[dst..dst + w].copy_from_slice(&cell.data[y * w..(y + 1) * w]);
            }
        }
        let mut label = |area: Rect, words: &str, px: f32, align: Align| {
            let px = text::fit(words, px, area.w as f32);
            text::draw(&mut sheet, area, words, px, style.ink, align);
        };
        if !labels.title.is_empty() {
            label(self.title(), &labels.title, style.title_px, Align::Center);
        }
        for (c, words) in labels.cols.iter().enumerate() {
            label(self.col_label(c as u32), words, style.label_px, Align::Center);
        }
        for (r, words) in labels.rows.iter().enumerate() {
            label(self.row_label(r as u32), words, style.label_px, Align::Right);
        }
        for (i, words) in labels.captions.iter().enumerate() {
            label(self.caption(i as u32 / self.cols, i as u32 % self.cols), words, style.label_px, Align::Center);
        }
        Ok(sheet)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn layout() -> SheetLayout {
        SheetLayout {
            rows: 3,
            cols: 4,
            cell_width: 50,
            cell_height: 40,
            gap: 5,
            margin: 7,
            title_height: 20,
            header_height: 15,
            label_width: 30,
            caption_height: 10,
        }
    }

    /// Positions and size worked out by hand from the diagram at the top of this file.
    #[test]
    fn geometry_by_hand() {
        let l = layout();
        // x: margin 7 + labels 30 + gap 5 = 42, then 55 per column; y: 7 + 20 + 15 = 42,
        // then 40 + 10 + 5 = 55 per row.
        assert_eq!(l.cell(0, 0), Rect { x: 42, y: 42, w: 50, h: 40 });
        assert_eq!(l.cell(2, 3), Rect { x: 42 + 3 * 55, y: 42 + 2 * 55, w: 50, h: 40 });
        assert_eq!(l.caption(1, 0), Rect { x: 42, y: 42 + 55 + 40, w: 50, h: 10 });
        assert_eq!(l.col_label(1), Rect { x: 97, y: 27, w: 50, h: 15 });
        assert_eq!(l.row_label(2), Rect { x: 7, y: 152, w: 30, h: 40 });
        // Right edge 207 + 50 + 7; bottom 152 + 40 + 10 + 7.
        assert_eq!(l.size(), (264, 209));
        assert_eq!(l.title(), Rect { x: 7, y: 7, w: 250, h: 20 });
        // Cells never overlap each other or the bands.
        for r in 0..3 {
            for c in 0..4 {
                let a = l.cell(r, c);
                assert!(!overlaps(&a, &l.col_label(c)) && !overlaps(&a, &l.row_label(r)) && !overlaps(&a, &l.title()));
                if c + 1 < 4 {
                    assert!(!overlaps(&a, &l.cell(r, c + 1)));
                }
            }
        }
    }

    fn overlaps(a: &Rect, b: &Rect) -> bool {
        a.x < b.x + b.w as i32 && b.x < a.x + a.w as i32 && a.y < b.y + b.h as i32 && b.y < a.y + a.h as i32
    }

    /// Each cell's pixels land at its rectangle, and every label inks its own band.
    #[test]
    fn cells_and_labels_land_where_the_layout_says() {
        let labels = Labels {
            title: "Title".into(),
            rows: vec!["one".into(), "two".into()],
            cols: vec!["A".into(), "B".into(), "C".into()],
            captions: (0..6).map(|i| format!("c{i}")).collect(),
        };
        let style = Style::for_cells(64);
        let l = SheetLayout::fit(2, 3, 64, 48, 6, &labels, &style);
        let cells: Vec<Image> =
            (0..6u8).map(|i| Image { width: 64, height: 48, data: [10 + i, 100, 200 - i].repeat(64 * 48) }).collect();
        let sheet = l.compose(&cells, &labels, &style).unwrap();
        assert_eq!((sheet.width, sheet.height), l.size());
        for i in 0..6u8 {
            let r = l.cell(u32::from(i) / 3, u32::from(i) % 3);
            for (x, y) in [(r.x, r.y), (r.x + 63, r.y + 47), (r.x + 30, r.y + 20)] {
                assert_eq!(sheet.pixel(x as u32, y as u32), [10 + i, 100, 200 - i]);
            }
            // Just outside the cell is paper.
            assert_eq!(sheet.pixel(r.x as u32 - 1, r.y as u32), style.background);
        }
        let inked = |area: Rect| {
            (area.y..area.y + area.h as i32)
                .flat_map(|y| (area.x..area.x + area.w as i32).map(move |x| (x, y)))
                .filter(|&(x, y)| sheet.pixel(x as u32, y as u32) != style.background)
                .count()
        };
        assert!(inked(l.title()) > 20);
        for c in 0..3 {
            assert!(inked(l.col_label(c)) > 10, "column {c}");
        }
        for r in 0..2 {
            assert!(inked(l.row_label(r)) > 10, "row {r}");
            for c in 0..3 {
                assert!(inked(l.caption(r, c)) > 10, "caption {r},{c}");
            }
        }
        assert!(l.compose(&cells[..5], &labels, &style).is_err());
    }
}
