//! The plot's legend panel: states, paths, robots and the snapshot's
//! invisibles.

use super::super::annotations::{draw_legend_icon, legend_entries};
use super::super::scene;
use super::super::scene::{finite_pose, RAY_HIT, RAY_MISS};
use super::super::style::{with_alpha, GOAL, INK, OBSTACLE_EDGE, OBSTACLE_FILL};
use super::super::view::scale_bar;
use super::super::{outcome_color, states_of};
use super::*;
use crate::draw::canvas::{circle_path, poly_path, rgb, stroke, Canvas, Rgba};
use crate::sim::Sample;

impl Plot<'_> {
    pub(super) fn draw_legend(&self, c: &mut Canvas) {
        let (_, t, r, _) = self.area();
        let (x, y) = (r + GAP as f32, t);
        let h = legend_height(
            self.result,
            self.snapshot.as_ref(),
            !self.shortest.is_empty(),
        );
        let w = PANEL_W as f32;
        c.rect(x, y, w, h, rgb(250, 250, 250), false);
        for (x0, y0, x1, y1) in [
            (x, y, x + w, y),
            (x, y + h - 1.0, x + w, y + h - 1.0),
            (x, y, x, y + h),
            (x + w - 1.0, y, x + w - 1.0, y + h),
        ] {
            c.hairline(x0, y0, x1, y1, rgb(180, 180, 180), false);
        }
        let icon_x = x + 14.0;
        let text_x = icon_x + 46.0;
        let mut cy = y + 12.0 + 0.5 * ROW;
        let label = |c: &mut Canvas, cy: f32, text: &str, color: Rgba| {
            c.text(text_x, cy - 0.5 * TEXT_H + 1.0, text, TEXT, color);
        };
        let line = |c: &mut Canvas, cy: f32, color: Rgba, st: &crate::draw::canvas::Stroke| {
            if let Some(p) = poly_path(&[(icon_x + 2.0, cy), (icon_x + 34.0, cy)], false) {
                c.stroke(&p, color, st, false);
            }
        };
        let drives: Vec<&str> = self
            .tracks
            .iter()
            .flat_map(|t| t.samples.windows(2))
            .filter(|w| finite_pose(&w[0].pose) && finite_pose(&w[1].pose))
            .map(|w| w[0].state)
            .collect();
        let faint = rgb(165, 165, 165);
        for state in states_of(self.result) {
            let seen = drives.contains(&state.name);
            line(c, cy, with_alpha(state.color, 255), &stroke(4.0, None));
            label(c, cy, state.name, if seen { INK } else { faint });
            cy += ROW;
        }
        line(
            c,
            cy,
            ESTIMATE,
            &stroke(ESTIMATE_WIDTH, Some(ESTIMATE_DASH)),
        );
        label(
            c,
            cy,
            "odometry",
            if drives.is_empty() { faint } else { INK },
        );
        cy += ROW;
        if !self.shortest.is_empty() {
            line(
                c,
                cy,
                SHORTEST,
                &stroke(SHORTEST_WIDTH, Some(SHORTEST_DASH)),
            );
            label(c, cy, "shortest path (oracle)", INK);
            cy += ROW;
        }
        self.legend_robot(c, icon_x + 18.0, cy, None);
        label(c, cy, "start", INK);
        cy += ROW;
        let outcome = self.result.outcome;
        self.legend_robot(c, icon_x + 18.0, cy, Some(outcome_color(outcome)));
        let ended = self.tracks.iter().any(|t| t.end.is_some());
        label(
            c,
            cy,
            &format!("end: {}", outcome.name()),
            if ended { INK } else { faint },
        );
        cy += ROW;
        if let Some(p) = circle_path(icon_x + 18.0, cy, 4.0) {
            c.fill(&p, with_alpha(GOAL, 200), false);
        }
        if let Some(p) = circle_path(icon_x + 18.0, cy, 9.0) {
            c.stroke(&p, with_alpha(GOAL, 255), &stroke(2.0, None), false);
        }
        label(c, cy, "goal", INK);
        cy += ROW;
        if let Some(rect) = tiny_skia::Rect::from_xywh(icon_x + 6.0, cy - 8.0, 24.0, 16.0) {
            let p = tiny_skia::PathBuilder::from_rect(rect);
            c.fill(&p, OBSTACLE_FILL, false);
            c.stroke(&p, OBSTACLE_EDGE, &stroke(1.2, None), false);
        }
        label(c, cy, "obstacle", INK);
        cy += ROW;
        cy = self.legend_snapshot(c, icon_x, cy);
        // The scale bar.
        let by = cy + 6.0;
        if let Some((len_m, text)) = scale_bar(self.proj.ppm(), 160.0) {
            let len = (len_m * self.proj.ppm()) as f32;
            c.rect(icon_x + 2.0, by - 2.0, len, 4.0, INK, false);
            c.rect(icon_x + 2.0, by - 7.0, 2.0, 14.0, INK, false);
            c.rect(icon_x + 2.0 + len - 2.0, by - 7.0, 2.0, 14.0, INK, false);
            c.text(
                icon_x + len + 14.0,
                by - 0.5 * TEXT_H + 1.0,
                &text,
                TEXT,
                INK,
            );
        }
    }

    /// The snapshot's part of the legend, from row `cy`; returns the next row.
    pub(super) fn legend_snapshot(&self, c: &mut Canvas, icon_x: f32, mut cy: f32) -> f32 {
        let text_x = icon_x + 46.0;
        let faint = rgb(165, 165, 165);
        let label = |c: &mut Canvas, cy: f32, text: &str, color: Rgba| {
            c.text(text_x, cy - 0.5 * TEXT_H + 1.0, text, TEXT, color);
        };
        let snap = self.snapshot.as_ref();
        // A rule above the section.
        c.hairline(
            icon_x,
            cy - 0.5 * ROW + 2.0,
            icon_x + PANEL_W as f32 - 28.0,
            cy - 0.5 * ROW + 2.0,
            rgb(200, 200, 200),
            false,
        );
        let header = match snap {
            Some(s) => format!("at t = {:.2} s:", s.t_s),
            None => "no snapshot".to_string(),
        };
        c.text(
            icon_x,
            cy - 0.5 * TEXT_H + 1.0,
            &header,
            TEXT,
            if snap.is_some() { INK } else { faint },
        );
        cy += ROW;
        let on = |seen: bool| if seen { INK } else { faint };
        let samples: Vec<&Sample> = snap
            .map(|s| s.samples.iter().map(|x| x.0).collect())
            .unwrap_or_default();
        let hit = samples.iter().any(|s| {
            scene::rays(self.robots.description(s.robot), s)
                .iter()
                .any(|r| r.2)
        });
        // IR rays.
        let seg = |c: &mut Canvas, cy: f32, color: Rgba, st: &crate::draw::canvas::Stroke| {
            if let Some(p) = poly_path(&[(icon_x + 2.0, cy), (icon_x + 34.0, cy)], false) {
                c.stroke(&p, color, st, false);
            }
        };
        seg(c, cy, RAY_HIT, &stroke(2.2, None));
        if let Some(p) = circle_path(icon_x + 34.0, cy, 3.2) {
            c.fill(&p, RAY_HIT, false);
        }
        label(c, cy, "IR ray: hit", on(hit));
        cy += ROW;
        seg(c, cy, RAY_MISS, &stroke(1.2, None));
        label(c, cy, "IR ray: none", on(!samples.is_empty()));
        cy += ROW;
        // What the brains drew, one row a label.
        for a in legend_entries(samples.iter().flat_map(|s| &s.annotations))
            .into_iter()
            .take(LEGEND_ANNOTATIONS)
        {
            draw_legend_icon(c, icon_x, cy, a);
            label(c, cy, &a.label, INK);
            cy += ROW;
        }
        cy
    }

    /// A small robot icon centred on `(x, y)` (px), heading right.
    pub(super) fn legend_robot(&self, c: &mut Canvas, x: f32, y: f32, fill: Option<[u8; 3]>) {
        let k = 10.5 / self.body.radius_m;
        let pts: Vec<(f32, f32)> = self
            .body
            .outline
            .iter()
            .map(|p| (x + (p[0] * k) as f32, y - (p[1] * k) as f32))
            .collect();
        if let Some(path) = poly_path(&pts, true) {
            match fill {
                Some(color) => {
                    c.fill(&path, with_alpha(color, 110), false);
                    c.stroke(&path, with_alpha(color, 255), &stroke(1.6, None), false);
                }
                None => c.stroke(&path, rgb(50, 50, 50), &stroke(1.4, None), false),
            }
        }
        if let Some(p) = poly_path(&[(x, y), (x + (self.body.front_m * k) as f32, y)], false) {
            c.stroke(&p, INK, &stroke(2.0, None), false);
        }
    }
}
