//! Map obstacles as rapier colliders.

use crate::map::Obstacle;
use rapier2d_f64::prelude::{Collider, ColliderBuilder, Pose, Vector};

/// A fixed collider for `obstacle` (no parent body: it never moves).
pub(super) fn collider(obstacle: &Obstacle) -> Result<Collider, String> {
    let builder = match obstacle {
        Obstacle::Rectangle {
            center,
            size,
            theta,
        } => ColliderBuilder::cuboid(size[0] / 2.0, size[1] / 2.0)
            .position(Pose::new(Vector::new(center[0], center[1]), *theta)),
        Obstacle::Circle { center, radius } => {
            ColliderBuilder::ball(*radius).translation(Vector::new(center[0], center[1]))
        }
        Obstacle::Polygon { points } => {
            let points: Vec<Vector> = points.iter().map(|p| Vector::new(p[0], p[1])).collect();
            ColliderBuilder::convex_hull(&points).ok_or("the polygon has no area")?
        }
    };
    Ok(builder.build())
}
