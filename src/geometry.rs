//! Plane geometry shared by the brain and the simulator: poses, angle
//! normalisation, and the rotations the reference computes, in its order of
//! operations (so that an f64 port matches it bit for bit where it can).

use nalgebra::Vector2;

/// A pose in the plane: position (m) and heading (rad, counter-clockwise from +x).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Pose {
    /// x (m).
    pub x: f64,
    /// y (m).
    pub y: f64,
    /// Heading (rad).
    pub theta: f64,
}

impl Pose {
    /// A pose from its parts.
    pub const fn new(x: f64, y: f64, theta: f64) -> Self {
        Pose { x, y, theta }
    }

    /// The position as a vector (m).
    pub fn position(&self) -> Vector2<f64> {
        Vector2::new(self.x, self.y)
    }

    /// The inverse transform: the world seen from this pose.
    pub fn inverse(&self) -> Pose {
        let theta = -self.theta;
        let p = rotate(Vector2::new(-self.x, -self.y), theta);
        Pose::new(p.x, p.y, theta)
    }

    /// Maps a point given in this pose's frame into the frame this pose is in.
    pub fn transform_point(&self, p: Vector2<f64>) -> Vector2<f64> {
        rotate(p, self.theta) + self.position()
    }

    /// Composes: `local` is a pose in this pose's frame; the result is the
    /// same pose in this pose's parent frame (heading not normalised).
    pub fn compose(&self, local: &Pose) -> Pose {
        let p = self.transform_point(local.position());
        Pose::new(p.x, p.y, self.theta + local.theta)
    }

    /// Moves a differential-drive robot by wheel travels `dl`, `dr` (m) on
    /// a wheel base `base` (m): the reference's one-step kinematics, with
    /// the heading taken before the step and normalised after it.
    pub fn drive(&self, dl: f64, dr: f64, base: f64) -> Pose {
        let dc = 0.5 * (dl + dr);
        Pose::new(
            self.x + dc * self.theta.cos(),
            self.y + dc * self.theta.sin(),
            normalize_angle(self.theta + (dr - dl) / base),
        )
    }
}

/// Rotates `v` by `theta` (rad) counter-clockwise.
pub fn rotate(v: Vector2<f64>, theta: f64) -> Vector2<f64> {
    let (s, c) = (theta.sin(), theta.cos());
    Vector2::new(c * v.x - s * v.y, s * v.x + c * v.y)
}

/// An angle folded into [-π, π] with `atan2(sin θ, cos θ)`, as the reference does.
pub fn normalize_angle(theta: f64) -> f64 {
    theta.sin().atan2(theta.cos())
}

/// The z component of the cross product `a × b`.
pub fn cross(a: Vector2<f64>, b: Vector2<f64>) -> f64 {
    a.x * b.y - a.y * b.x
}

/// Whether `points` is a convex polygon of at least three distinct corners,
/// wound either way (consistently), with every coordinate finite.
/// Collinear corners are allowed; a polygon of zero area is not.
pub fn is_convex(points: &[[f64; 2]]) -> bool {
    let n = points.len();
    if n < 3 || points.iter().flatten().any(|c| !c.is_finite()) {
        return false;
    }
    let (mut left, mut right, mut turning) = (false, false, 0.0);
    for i in 0..n {
        let a = Vector2::from(points[i]);
        let b = Vector2::from(points[(i + 1) % n]);
        let c = Vector2::from(points[(i + 2) % n]);
        if a == b {
            return false;
        }
        let (u, v) = (b - a, c - b);
        let turn = cross(u, v);
        left |= turn > 0.0;
        right |= turn < 0.0;
        turning += turn.atan2(u.dot(&v));
    }
    // Convex: every turn the same way, and the boundary winds exactly once.
    (left != right) && (turning.abs() - core::f64::consts::TAU).abs() < 1e-6
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn inverse_undoes_the_pose() {
        let p = Pose::new(1.0, -2.0, 0.7);
        let q = p.inverse().transform_point(p.transform_point(Vector2::new(0.3, 0.4)));
        assert!((q - Vector2::new(0.3, 0.4)).norm() < 1e-12);
    }

    #[test]
    fn angles_fold_into_minus_pi_pi() {
        assert!((normalize_angle(3.0 * core::f64::consts::PI) - core::f64::consts::PI).abs() < 1e-12);
        assert!((normalize_angle(-0.5) + 0.5).abs() < 1e-15);
    }

    #[test]
    fn convexity() {
        let square = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]];
        assert!(is_convex(&square));
        let mut cw = square;
        cw.reverse();
        assert!(is_convex(&cw));
        let bowtie = [[0.0, 0.0], [1.0, 1.0], [1.0, 0.0], [0.0, 1.0]];
        assert!(!is_convex(&bowtie));
        let flat = [[0.0, 0.0], [1.0, 0.0], [2.0, 0.0]];
        assert!(!is_convex(&flat));
        let dart = [[0.0, 0.0], [2.0, 1.0], [0.0, 2.0], [1.0, 1.0]];
        assert!(!is_convex(&dart));
        // A star pentagon turns left everywhere but winds twice.
        let star: Vec<[f64; 2]> = (0..5)
            .map(|k| {
                let a = k as f64 * 4.0 * core::f64::consts::PI / 5.0;
                [a.cos(), a.sin()]
            })
            .collect();
        assert!(!is_convex(&star));
        assert!(!is_convex(&square[..2]));
    }
}
