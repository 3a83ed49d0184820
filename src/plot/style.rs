//! The colours every picture of a run shares (the PNG plot and the GIF).

use crate::draw::canvas::{rgb, Rgba};

pub(super) const fn with_alpha(c: [u8; 3], a: u8) -> Rgba {
    [c[0], c[1], c[2], a]
}

pub(super) const WHITE: Rgba = rgb(255, 255, 255);
pub(super) const INK: Rgba = rgb(30, 30, 30);
pub(super) const AXIS_TEXT: Rgba = rgb(70, 70, 70);
pub(super) const GRID_MINOR: Rgba = rgb(236, 236, 236);
pub(super) const GRID_MAJOR: Rgba = rgb(200, 200, 200);
pub(super) const FRAME: Rgba = rgb(110, 110, 110);
pub(super) const OBSTACLE_FILL: Rgba = rgb(168, 168, 168);
pub(super) const OBSTACLE_EDGE: Rgba = rgb(90, 90, 90);
pub(super) const GOAL: [u8; 3] = [44, 160, 44];
/// The evaluation oracle's shortest path, when a picture is given one.
pub(super) const SHORTEST: [u8; 3] = [20, 70, 170];
