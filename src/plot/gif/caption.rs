//! How much room the caption and the legend take: items, columns, lines.

use super::super::scene::{RAY_HIT, RAY_MISS};
use super::super::view::scale_bar;
use super::movie::{Swatch, ARROW, CAPTION_ROBOTS, CAPTION_TEXT, LEGEND_TEXT, PAD, SHORTEST};
use crate::brain::StateInfo;
use crate::draw::canvas::{rgb, text_width};
use crate::sim::Outcome;

/// The widest robot item of a caption ("3: AVOID_OBSTACLES") and the gap after it (px).
pub(super) fn caption_item_px(states: &[StateInfo]) -> u32 {
    let collision = Outcome::Collision.name().to_uppercase();
    let longest = states
        .iter()
        .map(|s| s.name)
        .chain([collision.as_str()])
        .map(|name| text_width(&format!("00: {name}"), CAPTION_TEXT))
        .fold(0.0, f32::max);
    longest.ceil() as u32 + 16
}

/// How many robots a caption line holds in an image `width` px wide.
pub(super) fn caption_columns(width: u32, item_px: u32) -> u32 {
    ((width.saturating_sub(2 * PAD) + 16) / item_px).max(1)
}

/// The caption's lines: the time, then the robots (or a count of their
/// states when there are many).
pub(super) fn caption_lines(robots: usize, width: u32, item_px: u32) -> u32 {
    if robots <= 1 {
        1
    } else if robots > CAPTION_ROBOTS {
        2
    } else {
        1 + (robots as u32).div_ceil(caption_columns(width, item_px))
    }
}

/// The legend's items: the states that drive (not the final ones), the
/// rays and the heading, and the oracle's shortest path when it is drawn.
pub(super) fn legend_items(states: &[StateInfo], shortest: bool) -> Vec<(Swatch, &'static str)> {
    let mut items: Vec<(Swatch, &'static str)> = states
        .iter()
        .filter(|s| !matches!(s.name, "AT_GOAL" | "UNREACHABLE"))
        .map(|s| {
            (
                Swatch::Line(rgb(s.color[0], s.color[1], s.color[2]), 3.0),
                s.label,
            )
        })
        .collect();
    items.extend([
        (Swatch::Line(RAY_HIT, 2.0), "IR hit"),
        (Swatch::Line(RAY_MISS, 1.0), "IR none"),
        (Swatch::Arrow(ARROW), "heading"),
    ]);
    if shortest {
        items.push((Swatch::Dashed(SHORTEST, 1.5), "shortest path"));
    }
    items
}

/// How many lines the legend takes in an image `width` px wide.
pub(super) fn legend_lines(states: &[StateInfo], shortest: bool, width: u32, ppm: f64) -> u32 {
    let right = width as f32 - PAD as f32;
    let mut x = PAD as f32;
    let mut lines = 1;
    let mut widths: Vec<f32> = legend_items(states, shortest)
        .iter()
        .map(|(_, w)| 22.0 + text_width(w, LEGEND_TEXT) + 12.0)
        .collect();
    if let Some((len_m, text)) = scale_bar(ppm, 100.0) {
        widths.push((len_m * ppm) as f32 + 8.0 + text_width(&text, LEGEND_TEXT));
    }
    for w in widths {
        if x + w > right && x > PAD as f32 {
            x = PAD as f32;
            lines += 1;
        }
        x += w;
    }
    lines
}
