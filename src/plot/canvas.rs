//! A thin drawing layer over a tiny-skia pixmap: polygons, polylines,
//! circles and 8×8 bitmap text, in pixel coordinates, optionally clipped
//! to the plot area.

use tiny_skia::{
    Color, FillRule, LineCap, LineJoin, Mask, Paint, Path, PathBuilder, Pixmap, Rect, Stroke,
    StrokeDash, Transform,
};

/// An RGBA colour (straight alpha).
pub(crate) type Rgba = [u8; 4];

/// An opaque colour.
pub(crate) const fn rgb(r: u8, g: u8, b: u8) -> Rgba {
    [r, g, b, 255]
}

/// The width of one character cell at scale 1 (px); glyphs are 8×8.
pub(crate) const CELL_PX: f32 = 8.0;

/// The width of `text` drawn at `scale` (px).
pub(crate) fn text_width(text: &str, scale: u32) -> f32 {
    text.chars().count() as f32 * CELL_PX * scale as f32
}

/// `text` with every character outside printable ASCII replaced by `?`.
pub(crate) fn ascii(text: &str) -> String {
    text.chars()
        .map(|c| if (' '..='~').contains(&c) { c } else { '?' })
        .collect()
}

/// `text` cut to at most `max_chars` characters, ending in `...` when cut.
pub(crate) fn truncate(text: &str, max_chars: usize) -> String {
    if text.chars().count() <= max_chars {
        text.to_string()
    } else if max_chars <= 3 {
        text.chars().take(max_chars).collect()
    } else {
        let mut s: String = text.chars().take(max_chars - 3).collect();
        s.push_str("...");
        s
    }
}

/// A path through `points`, closed when `close`; `None` for fewer than two
/// points or non-finite coordinates.
pub(crate) fn poly_path(points: &[(f32, f32)], close: bool) -> Option<Path> {
    if points.len() < 2 || !points.iter().all(|p| p.0.is_finite() && p.1.is_finite()) {
        return None;
    }
    let mut pb = PathBuilder::with_capacity(points.len() + 1, points.len());
    pb.move_to(points[0].0, points[0].1);
    for p in &points[1..] {
        pb.line_to(p.0, p.1);
    }
    if close {
        pb.close();
    }
    pb.finish()
}

/// A circle path; `None` for a non-finite or non-positive radius.
pub(crate) fn circle_path(x: f32, y: f32, r: f32) -> Option<Path> {
    if !(x.is_finite() && y.is_finite() && r.is_finite() && r > 0.0) {
        return None;
    }
    PathBuilder::from_circle(x, y, r)
}

/// A stroke of `width` px with round joins and caps, dashed when `dash` is given.
pub(crate) fn stroke(width: f32, dash: Option<[f32; 2]>) -> Stroke {
    Stroke {
        width,
        line_cap: LineCap::Round,
        line_join: LineJoin::Round,
        dash: dash.and_then(|[on, off]| StrokeDash::new(vec![on, off], 0.0)),
        ..Stroke::default()
    }
}

/// The image being drawn, with the plot-area clip.
pub(crate) struct Canvas {
    /// The pixels (premultiplied RGBA, opaque background).
    pub pixmap: Pixmap,
    clip: Option<Mask>,
}

fn paint(color: Rgba, anti_alias: bool) -> Paint<'static> {
    let mut p = Paint {
        anti_alias,
        ..Paint::default()
    };
    p.set_color(Color::from_rgba8(color[0], color[1], color[2], color[3]));
    p
}

impl Canvas {
    /// A `width` × `height` canvas filled with `background`; `None` when
    /// the size is zero or too large.
    pub fn new(width: u32, height: u32, background: Rgba) -> Option<Canvas> {
        let mut pixmap = Pixmap::new(width, height)?;
        pixmap.fill(Color::from_rgba8(
            background[0],
            background[1],
            background[2],
            255,
        ));
        Some(Canvas { pixmap, clip: None })
    }

    /// Sets the clip used by drawing calls with `clipped = true`: the
    /// rectangle `x, y, w, h` (px).
    pub fn set_clip_rect(&mut self, x: f32, y: f32, w: f32, h: f32) {
        let mut mask = Mask::new(self.pixmap.width(), self.pixmap.height());
        if let (Some(mask), Some(rect)) = (mask.as_mut(), Rect::from_xywh(x, y, w, h)) {
            mask.fill_path(
                &PathBuilder::from_rect(rect),
                FillRule::Winding,
                false,
                Transform::identity(),
            );
        }
        self.clip = mask;
    }

    /// Fills `path`.
    pub fn fill(&mut self, path: &Path, color: Rgba, clipped: bool) {
        let mask = if clipped { self.clip.as_ref() } else { None };
        self.pixmap.fill_path(
            path,
            &paint(color, true),
            FillRule::Winding,
            Transform::identity(),
            mask,
        );
    }

    /// Strokes `path`.
    pub fn stroke(&mut self, path: &Path, color: Rgba, stroke: &Stroke, clipped: bool) {
        let mask = if clipped { self.clip.as_ref() } else { None };
        self.pixmap.stroke_path(
            path,
            &paint(color, true),
            stroke,
            Transform::identity(),
            mask,
        );
    }

    /// Fills the rectangle `x, y, w, h` (px) without anti-aliasing.
    pub fn rect(&mut self, x: f32, y: f32, w: f32, h: f32, color: Rgba, clipped: bool) {
        if let Some(r) = Rect::from_xywh(x, y, w, h) {
            let mask = if clipped { self.clip.as_ref() } else { None };
            let p = paint(color, false);
            self.pixmap.fill_rect(r, &p, Transform::identity(), mask);
        }
    }

    /// A crisp one-pixel line from `(x0, y0)` to `(x1, y1)`, horizontal or vertical.
    pub fn hairline(&mut self, x0: f32, y0: f32, x1: f32, y1: f32, color: Rgba, clipped: bool) {
        let (x0, x1) = (x0.min(x1).round(), x0.max(x1).round());
        let (y0, y1) = (y0.min(y1).round(), y0.max(y1).round());
        self.rect(
            x0,
            y0,
            (x1 - x0).max(1.0),
            (y1 - y0).max(1.0),
            color,
            clipped,
        );
    }

    /// Draws `text` (printable ASCII; anything else as `?`) with its top-left
    /// corner at `(x, y)` (px), each font pixel `scale` × `scale`.
    pub fn text(&mut self, x: f32, y: f32, text: &str, scale: u32, color: Rgba) {
        let s = scale.max(1) as f32;
        let (x, y) = (x.round(), y.round());
        if !(x.is_finite() && y.is_finite()) {
            return;
        }
        let mut pb = PathBuilder::new();
        for (i, c) in text.chars().enumerate() {
            let code = if (' '..='~').contains(&c) {
                c as usize
            } else {
                '?' as usize
            };
            let glyph = font8x8::legacy::BASIC_LEGACY[code];
            let gx = x + i as f32 * CELL_PX * s;
            for (row, bits) in glyph.iter().enumerate() {
                let mut col = 0;
                while col < 8 {
                    if bits >> col & 1 == 0 {
                        col += 1;
                        continue;
                    }
                    let start = col;
                    while col < 8 && bits >> col & 1 == 1 {
                        col += 1;
                    }
                    let r = Rect::from_xywh(
                        gx + start as f32 * s,
                        y + row as f32 * s,
                        (col - start) as f32 * s,
                        s,
                    );
                    if let Some(r) = r {
                        pb.push_rect(r);
                    }
                }
            }
        }
        if let Some(path) = pb.finish() {
            self.pixmap.fill_path(
                &path,
                &paint(color, false),
                FillRule::Winding,
                Transform::identity(),
                None,
            );
        }
    }

    /// How many pixels of the rectangle `x, y, w, h` (px) are inked: darker
    /// than the light grey of the grid lines. Pixels outside the image count
    /// as inked.
    pub fn ink_in(&self, x: f32, y: f32, w: f32, h: f32) -> usize {
        let (x0, y0) = (x.round() as i64, y.round() as i64);
        let (x1, y1) = ((x + w).round() as i64, (y + h).round() as i64);
        let (pw, ph) = (self.pixmap.width() as i64, self.pixmap.height() as i64);
        let mut n = 0;
        for py in y0..y1 {
            for px in x0..x1 {
                let inked = if px < 0 || py < 0 || px >= pw || py >= ph {
                    true
                } else {
                    let p = self.pixmap.pixels()[(py * pw + px) as usize];
                    p.red().min(p.green()).min(p.blue()) < 190
                };
                n += usize::from(inked);
            }
        }
        n
    }

    /// Draws `text` on a box of `background` padded by `pad` px.
    pub fn text_boxed(
        &mut self,
        at: (f32, f32),
        text: &str,
        scale: u32,
        color: Rgba,
        background: Rgba,
        pad: f32,
    ) {
        let (x, y) = at;
        let w = text_width(text, scale);
        let h = CELL_PX * scale as f32;
        self.rect(
            x.round() - pad,
            y.round() - pad,
            w + 2.0 * pad,
            h + 2.0 * pad,
            background,
            false,
        );
        self.text(x, y, text, scale, color);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn text_helpers() {
        assert_eq!(ascii("m\u{e9}r \u{2014} ok"), "m?r ? ok");
        assert_eq!(truncate("abcdefgh", 6), "abc...");
        assert_eq!(truncate("abc", 6), "abc");
        assert_eq!(text_width("abc", 2), 48.0);
    }

    #[test]
    fn text_draws_pixels() {
        let mut c = Canvas::new(40, 20, rgb(255, 255, 255)).unwrap();
        c.text(2.0, 2.0, "Hi", 2, rgb(0, 0, 0));
        assert!(c.pixmap.pixels().iter().any(|p| p.red() == 0));
        c.text(f32::NAN, 0.0, "x", 1, rgb(0, 0, 0));
    }
}
