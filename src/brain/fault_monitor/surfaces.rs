//! What the beams saw and where they looked, in the odometry frame: the
//! surfaces between hits, and the rays of sensors that read nothing.

use super::beam::Beam;
use super::{GRAZING_RAD, MIN_SURFACE_M, SURFACE_GAP_M};
use crate::geometry::Pose;
use nalgebra::Vector2;
use std::collections::VecDeque;

/// A surface seen: a segment in the odometry frame, and the step it was seen on.
#[derive(Debug, Clone, Copy)]
pub(super) struct Surface {
    pub(super) a: Vector2<f64>,
    pub(super) b: Vector2<f64>,
    pub(super) step: u64,
}

/// Remembers the surface from `a` to `b` (odometry frame) seen on `step`,
/// unless it has no length ([`MIN_SURFACE_M`]): a robot standing still
/// would otherwise add one for every sensor that reads something, on
/// every step, and none of them can cross a beam.
pub(super) fn remember(
    surfaces: &mut VecDeque<Surface>,
    a: Vector2<f64>,
    b: Vector2<f64>,
    step: u64,
) {
    if (b - a).norm() >= MIN_SURFACE_M {
        surfaces.push_back(Surface { a, b, step });
    }
}

/// A beam as it looked on one step, in the odometry frame: where it
/// started, which way it looked, and how far along it a surface would
/// have read clearly ([`Beam::clear_reach`]).
#[derive(Debug, Clone, Copy)]
pub(super) struct Ray {
    origin: Vector2<f64>,
    dir: Vector2<f64>,
    far: f64,
}

impl Ray {
    /// `beam` with the robot at `pose`, out to `far`.
    pub(super) fn of(beam: &Beam, pose: &Pose, far: f64) -> Ray {
        let heading = pose.theta + beam.heading_rad;
        Ray {
            origin: pose.transform_point(beam.at),
            dir: Vector2::new(heading.cos(), heading.sin()),
            far,
        }
    }

    /// The corners of the smallest box round the ray out to its `far`.
    pub(super) fn bounds(&self) -> (Vector2<f64>, Vector2<f64>) {
        let end = self.origin + self.dir * self.far;
        (self.origin.inf(&end), self.origin.sup(&end))
    }

    /// Whether surface `s` crosses the ray no farther than its `far`, at
    /// more than a grazing angle.
    pub(super) fn crossed_by(&self, s: &Surface) -> bool {
        let (origin, dir, far) = (self.origin, self.dir, self.far);
        // Every surface is shorter than SURFACE_GAP_M, so one that crosses
        // the beam within `far` has its first end within `far +
        // SURFACE_GAP_M` of the beam's origin, no more than that length
        // behind the sensor and no more than that length to either side of
        // the beam's line (a micrometre is added for rounding). Most
        // remembered surfaces fail one of these, and are passed by on a
        // product or two instead of two divisions.
        let gap = SURFACE_GAP_M + 1e-6;
        let cross = |a: Vector2<f64>, b: Vector2<f64>| a.x * b.y - a.y * b.x;
        let w = s.a - origin;
        if w.norm_squared() > (far + gap).powi(2) || w.dot(&dir) < -gap || cross(w, dir).abs() > gap
        {
            return false;
        }
        // Where the beam's line meets the surface's: first (most surfaces
        // are not in the beam's way, and this needs no square root).
        let u = s.b - s.a;
        let denom = cross(dir, u);
        let t = cross(w, u) / denom;
        let along = cross(w, dir) / denom;
        if !((0.0..=1.0).contains(&along) && t > 0.0 && t <= far) {
            return false;
        }
        // Then whether the surface is long enough and crosses at more
        // than a grazing angle.
        let len = u.norm();
        len >= MIN_SURFACE_M && cross(dir, u / len).abs() >= GRAZING_RAD.sin()
    }
}

/// A ray of a sensor that read nothing, and whether a surface seen since
/// crosses it.
#[derive(Debug, Clone, Copy)]
pub(super) struct QuietRay {
    pub(super) ray: Ray,
    /// The box round it ([`Ray::bounds`]).
    pub(super) bounds: (Vector2<f64>, Vector2<f64>),
    pub(super) sensor: usize,
    pub(super) step: u64,
    pub(super) crossed: bool,
}
