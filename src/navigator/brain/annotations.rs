//! What the navigator would like drawn (`Brain::annotations`): its map,
//! its plan, the waypoint it drives to and its heading there. Drawing
//! only: nothing here changes what it does.

use super::NavigatorBrain;
use crate::brain::{Annotation, Frame, Importance, Shape, Style};
use crate::navigator::grid::{BLOCKED, OCCUPIED, SEEN, VISITED};
use nalgebra::Vector2;

impl NavigatorBrain {
    /// What it would like drawn: its map, its plan, the waypoint and the
    /// heading to it.
    pub(super) fn draw(&self, out: &mut Vec<Annotation>) {
        self.map_annotations(out);
        let color = self.state.info().color;
        if let Some(target) = self.plan.target() {
            let here = self.odometry.pose.position();
            let mut line = vec![[here.x, here.y]];
            line.extend(
                self.plan.waypoints[self.plan.next..]
                    .iter()
                    .map(|w| [w.x, w.y]),
            );
            out.push(Annotation {
                frame: Frame::Odometry,
                shape: Shape::Polyline(line),
                style: Style {
                    color,
                    width_px: 2.0,
                    dashed: true,
                },
                importance: Importance::Primary,
                label: "plan".into(),
            });
            out.push(Annotation {
                frame: Frame::Odometry,
                shape: Shape::Point([target.x, target.y]),
                style: Style {
                    color,
                    width_px: 4.0,
                    dashed: false,
                },
                importance: Importance::Primary,
                label: "waypoint".into(),
            });
        }
        if self.heading != Vector2::zeros() {
            out.push(Annotation {
                frame: Frame::Robot,
                shape: Shape::Heading([self.heading.x, self.heading.y]),
                style: Style {
                    color,
                    width_px: 3.6,
                    dashed: false,
                },
                importance: Importance::Primary,
                label: "heading to waypoint".into(),
            });
        }
    }

    /// The map as annotations: obstacles and the zone routes keep out of;
    /// the cells seen and visited. A window over everything mapped, in
    /// blocks of cells so that it is at most 100 × 100.
    fn map_annotations(&self, out: &mut Vec<Annotation>) {
        let g = &self.grid;
        let (lo, hi) = g.touched;
        if lo[0] > hi[0] || lo[1] > hi[1] {
            return;
        }
        let span = (hi[0] - lo[0] + 1).max(hi[1] - lo[1] + 1);
        let k = ((span + 99) / 100).max(1);
        let columns = ((hi[0] - lo[0]) / k + 1) as usize;
        let rows = ((hi[1] - lo[1]) / k + 1) as usize;
        let plan_mm = (self.plan_radius_m * 1000.0).round() as u8;
        let mut obstacles = vec![0u8; columns * rows];
        let mut known = vec![0u8; columns * rows];
        let mut echoes = vec![0u8; columns * rows];
        for y in lo[1]..=hi[1] {
            for x in lo[0]..=hi[0] {
                let Some(i) = g.interior_index_of([x, y]) else {
                    continue;
                };
                let cell = ((y - lo[1]) / k) as usize * columns + ((x - lo[0]) / k) as usize;
                let flags = g.flags[i];
                let o = if flags & OCCUPIED != 0 {
                    255
                } else if g.clearance_mm(i) < plan_mm {
                    70
                } else {
                    0
                };
                let seen = if flags & BLOCKED != 0 {
                    255
                } else if flags & VISITED != 0 {
                    130
                } else if flags & SEEN != 0 {
                    45
                } else {
                    0
                };
                obstacles[cell] = obstacles[cell].max(o);
                known[cell] = known[cell].max(seen);
                echoes[cell] = echoes[cell].max(g.echo[i]);
            }
        }
        let origin = [lo[0] as f64 * g.cell_m, lo[1] as f64 * g.cell_m];
        let cell_m = g.cell_m * k as f64;
        let layer = |values: Vec<u8>,
                     color: [u8; 3],
                     importance: Importance,
                     label: &'static str| Annotation {
            frame: Frame::Odometry,
            shape: Shape::Grid {
                origin,
                cell_m,
                columns,
                values,
            },
            style: Style {
                color,
                width_px: 1.0,
                dashed: false,
            },
            importance,
            label: label.into(),
        };
        out.push(layer(
            known,
            [90, 160, 90],
            Importance::Detail,
            "map: seen, visited",
        ));
        out.push(layer(
            obstacles,
            [60, 60, 60],
            Importance::Primary,
            "map: obstacles, keep-out zone",
        ));
        if echoes.iter().any(|&e| e > 0) {
            out.push(layer(
                echoes,
                [150, 60, 190],
                Importance::Detail,
                "map: sonar echoes",
            ));
        }
    }
}
