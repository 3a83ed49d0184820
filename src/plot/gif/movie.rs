//! The animation's frames: the layout, the still background, the paths
//! drawn step by step, the robots and the caption, each frame indexed on
//! the palette and handed to the writer.

use super::super::annotations::draw_annotations;
use super::super::scene::{
    at_step, draw_body, draw_goal_marker, draw_grid_lines, draw_obstacles, draw_polylines,
    draw_rays, drawn_paths, finite_pose, obstacle_bounds, Body, BodyStyle, Proj, RayStyle,
};
use super::super::style::{
    AXIS_TEXT, FRAME, GOAL, GRID_MAJOR, GRID_MINOR, INK, OBSTACLE_EDGE, OBSTACLE_FILL,
    SHORTEST as SHORTEST_RGB, WHITE,
};
use super::super::tracks::{core_bounds, tracks, Robots, GOAL_RADIUS_M};
use super::super::view::{scale_bar, Bounds, Polylines, View};
use super::super::{goals_of, outcome_color, sonar, states_of, PlotError};
use super::caption::{caption_columns, caption_item_px, caption_lines, legend_items, legend_lines};
use super::palette::Palette;
use super::schedule::{schedule, step_period};
use super::writer::GifWriter;
use super::GifOptions;
use crate::brain::{state_color, Importance, StateInfo};
use crate::draw::canvas::{
    ascii, fit_label, font_size, poly_path, rgb, stroke, text_width, Canvas, Rgba, CELL_PX,
};
use crate::hal::RobotDescription;
use crate::map::Map;
use crate::sim::{Outcome, RunResult, Sample};

/// Caption and legend text scale.
pub(super) const CAPTION_TEXT: u32 = 2;
/// Height of a caption line (px).
pub(super) const CAPTION_LINE: u32 = 24;
/// Legend text scale.
pub(super) const LEGEND_TEXT: u32 = 1;
/// Height of a legend line (px).
pub(super) const LEGEND_LINE: u32 = 16;
/// Padding around the image's parts (px).
pub(super) const PAD: u32 = 6;
/// At most this many robots are named one by one in the caption.
pub(super) const CAPTION_ROBOTS: usize = 4;
/// The path's width (px).
pub(super) const PATH_PX: f32 = 2.6;
/// The heading arrow's colour.
pub(super) const ARROW: Rgba = rgb(20, 20, 20);
/// The hollow outline at each robot's start.
pub(super) const START_EDGE: Rgba = rgb(120, 120, 120);

/// `color` laid over white with opacity `alpha` (0..1), as an opaque colour.
pub(super) fn tint(color: [u8; 3], alpha: f32) -> Rgba {
    mix(rgb(color[0], color[1], color[2]), WHITE, alpha)
}

/// `a` laid over `b` with opacity `alpha`.
pub(super) fn mix(a: Rgba, b: Rgba, alpha: f32) -> Rgba {
    let m = |x: u8, y: u8| (x as f32 * alpha + y as f32 * (1.0 - alpha)).round() as u8;
    [m(a[0], b[0]), m(a[1], b[1]), m(a[2], b[2]), 255]
}

/// The fill of a running robot in a state of this colour.
pub(super) fn state_tint(color: [u8; 3]) -> Rgba {
    tint(color, 0.3)
}

/// The fill of a robot that ended with `outcome`.
pub(super) fn outcome_tint(outcome: Outcome) -> Rgba {
    tint(outcome_color(outcome), 0.45)
}

/// The goal disc's fill.
pub(super) fn goal_tint() -> Rgba {
    tint(GOAL, 150.0 / 255.0)
}

/// One legend item: a swatch and a word.
pub(super) enum Swatch {
    Line(Rgba, f32),
    Dashed(Rgba, f32),
    Arrow(Rgba),
}

/// The oracle's shortest path, when the movie is given one: the plot's
/// colour, without its translucency (the palette has no blends of it).
pub(super) const SHORTEST: Rgba = rgb(SHORTEST_RGB[0], SHORTEST_RGB[1], SHORTEST_RGB[2]);
const SHORTEST_DASH: [f32; 2] = [6.0, 4.0];
const SHORTEST_WIDTH: f32 = 1.5;

/// Everything decided before the frames: layout, layers, schedule.
pub(super) struct Movie<'a> {
    pub(super) robots: Robots<'a>,
    pub(super) result: &'a RunResult,
    pub(super) options: &'a GifOptions,
    pub(super) proj: Proj,
    pub(super) width: u32,
    pub(super) height: u32,
    pub(super) body: Body,
    pub(super) goals: Vec<[f64; 2]>,
    pub(super) goal_radius_m: f64,
    pub(super) tracks: Vec<Vec<&'a Sample>>,
    pub(super) starts: Vec<Option<crate::geometry::Pose>>,
    pub(super) outcomes: Vec<Outcome>,
    /// Each robot's brain's states.
    pub(super) robot_states: Vec<&'static [StateInfo]>,
    /// Every state of every brain, once each, in legend order.
    pub(super) states: Vec<StateInfo>,
    pub(super) dt_s: f64,
    pub(super) name: String,
    pub(super) map: &'a Map,
    /// The oracle's shortest paths, when given (none empty).
    pub(super) shortest: Vec<&'a [[f64; 2]]>,
}

impl<'a> Movie<'a> {
    pub(super) fn new(
        map: &'a Map,
        robots: &'a [RobotDescription],
        result: &'a RunResult,
        options: &'a GifOptions,
        shortest: &'a [Vec<[f64; 2]>],
    ) -> Result<Movie<'a>, PlotError> {
        let descriptions = Robots::new(robots)?;
        let shortest = drawn_paths(shortest);
        let goal_radius_m = GOAL_RADIUS_M;
        // The first robot's body sizes the arrows and the legend.
        let body = descriptions.body(0).clone();
        let goals = goals_of(map, result);
        let all = tracks(map, result, goals.len());
        let states = states_of(result);
        let mut core = core_bounds(&all, &goals, body.radius_m, goal_radius_m);
        if !core.is_finite() {
            return Err(PlotError::NothingToPlot);
        }
        // The rays and arrows stay in view.
        let reach = descriptions.reach();
        for t in &all {
            for s in &t.samples {
                core.add_disc(s.pose.x, s.pose.y, reach);
            }
        }
        let context: Vec<Bounds> = map.obstacles.iter().map(obstacle_bounds).collect();
        let robots = all.len();
        let max_side = options.max_side_px;
        // The caption's lines depend on the width, the width on the view,
        // the view on the room the caption leaves: from the widest guess
        // down until they agree.
        let item_px = caption_item_px(&states);
        let with_shortest = !shortest.is_empty();
        let mut lines = caption_lines(robots, max_side, item_px);
        let (view, width, height, caption_h) = loop {
            let caption_h = lines * CAPTION_LINE + PAD;
            let mut long = max_side.saturating_sub(caption_h + 2 * LEGEND_LINE + 2 * PAD);
            let (view, width, height) = loop {
                let view = View::frame_sized(&core, &context, long.max(50) as f64)
                    .ok_or(PlotError::Extent)?;
                let width = view.w_px.max(max_side.min(420));
                let legend_h =
                    legend_lines(&states, with_shortest, width, view.ppm) * LEGEND_LINE + PAD;
                let height = caption_h + view.h_px + legend_h;
                if height <= max_side || long <= 50 {
                    break (view, width, height);
                }
                long -= (height - max_side).max(1);
            };
            let need = caption_lines(robots, width, item_px);
            if need <= lines {
                break (view, width, height, caption_h);
            }
            lines = need;
        };
        let origin = (((width - view.w_px) / 2) as f64, caption_h as f64);
        let name = if result.map_name.is_empty() {
            map.display_name().to_string()
        } else {
            result.map_name.clone()
        };
        Ok(Movie {
            robots: descriptions,
            result,
            options,
            proj: Proj { view, origin },
            width,
            height,
            body,
            goals,
            goal_radius_m,
            starts: all.iter().map(|t| t.start).collect(),
            outcomes: all.iter().map(|t| t.outcome).collect(),
            robot_states: all.iter().map(|t| t.states).collect(),
            states,
            tracks: all.into_iter().map(|t| t.samples).collect(),
            dt_s: step_period(result),
            name: ascii(&name),
            map,
            shortest,
        })
    }

    pub(super) fn canvas(&self) -> Result<Canvas, PlotError> {
        Canvas::new(self.width, self.height, WHITE).ok_or(PlotError::Image {
            width: self.width,
            height: self.height,
        })
    }

    /// The part of every frame that never changes.
    pub(super) fn background(&self) -> Result<Canvas, PlotError> {
        let mut c = self.canvas()?;
        let (l, t, r, b) = self.proj.area();
        c.set_clip_rect(l, t, r - l, b - t);
        draw_grid_lines(&mut c, &self.proj, GRID_MINOR, GRID_MAJOR);
        draw_obstacles(
            &mut c,
            &self.proj,
            &self.map.obstacles,
            OBSTACLE_FILL,
            OBSTACLE_EDGE,
        );
        let line = rgb(GOAL[0], GOAL[1], GOAL[2]);
        for &g in &self.goals {
            draw_goal_marker(&mut c, &self.proj, g, self.goal_radius_m, goal_tint(), line);
        }
        let dashed = stroke(SHORTEST_WIDTH, Some(SHORTEST_DASH));
        draw_polylines(&mut c, &self.proj, &self.shortest, SHORTEST, &dashed, false);
        for (i, start) in self.starts.iter().enumerate() {
            let Some(start) = start else { continue };
            let style = BodyStyle {
                fill: None,
                edge: START_EDGE,
                width: 1.2,
                tick: START_EDGE,
            };
            draw_body(&mut c, &self.proj, self.robots.body(i), start, style);
        }
        for (x0, y0, x1, y1) in [
            (l, t, r, t),
            (l, b - 1.0, r, b - 1.0),
            (l, t, l, b),
            (r - 1.0, t, r - 1.0, b),
        ] {
            c.hairline(x0, y0, x1, y1, FRAME, false);
        }
        self.draw_legend(&mut c, b + PAD as f32);
        Ok(c)
    }

    /// The legend strip below the plot: the state colours, the rays, the
    /// heading arrow and a scale bar, flowed into lines.
    pub(super) fn draw_legend(&self, c: &mut Canvas, top: f32) {
        let items = legend_items(&self.states, !self.shortest.is_empty());
        let mut x = PAD as f32;
        let mut y = top + 0.5 * LEGEND_LINE as f32;
        let right = self.width as f32 - PAD as f32;
        let text_h = CELL_PX * LEGEND_TEXT as f32;
        for (swatch, word) in &items {
            let w = 22.0 + text_width(word, LEGEND_TEXT) + 12.0;
            if x + w > right && x > PAD as f32 {
                x = PAD as f32;
                y += LEGEND_LINE as f32;
            }
            match *swatch {
                Swatch::Line(color, width) => {
                    if let Some(p) = poly_path(&[(x + 1.0, y), (x + 17.0, y)], false) {
                        c.stroke(&p, color, &stroke(width, None), false);
                    }
                }
                Swatch::Dashed(color, width) => {
                    if let Some(p) = poly_path(&[(x + 1.0, y), (x + 17.0, y)], false) {
                        c.stroke(&p, color, &stroke(width, Some(SHORTEST_DASH)), false);
                    }
                }
                Swatch::Arrow(color) => {
                    super::super::scene::draw_arrow(
                        c,
                        (x + 1.0, y),
                        (x + 18.0, y),
                        color,
                        2.0,
                        false,
                    );
                }
            }
            c.text(x + 22.0, y - 0.5 * text_h, word, LEGEND_TEXT, INK);
            x += w;
        }
        if let Some((len_m, text)) = scale_bar(self.proj.ppm(), 100.0) {
            let len = (len_m * self.proj.ppm()) as f32;
            let w = len + 8.0 + text_width(&text, LEGEND_TEXT);
            if x + w > right && x > PAD as f32 {
                x = PAD as f32;
                y += LEGEND_LINE as f32;
            }
            c.rect(x + 1.0, y - 1.0, len, 2.0, INK, false);
            c.rect(x + 1.0, y - 4.0, 1.0, 8.0, INK, false);
            c.rect(x + len, y - 4.0, 1.0, 8.0, INK, false);
            c.text(x + len + 6.0, y - 0.5 * text_h, &text, LEGEND_TEXT, INK);
        }
    }

    /// The caption: the map, the time, and each robot's state.
    pub(super) fn draw_caption(
        &self,
        c: &mut Canvas,
        step: u64,
        current: &[Option<(&Sample, bool)>],
    ) {
        let t = (step as f64 * self.dt_s * 1e9).round() / 1e9;
        let cell = CELL_PX * CAPTION_TEXT as f32;
        let y0 = PAD as f32;
        let time = format!("t = {t:.2} s");
        let robots = current.len();
        let status = |s: &Sample, done: bool, i: usize| -> (String, Rgba) {
            if done {
                let o = self.outcomes.get(i).copied().unwrap_or(self.result.outcome);
                let c = outcome_color(o);
                (o.name().to_uppercase(), rgb(c[0], c[1], c[2]))
            } else {
                let states = self.robot_states.get(i).copied().unwrap_or(&[]);
                let c = state_color(states, s.state);
                (s.state.to_string(), rgb(c[0], c[1], c[2]))
            }
        };
        // The time and state on the left; the map's name, right-aligned,
        // in what the longest state leaves (smaller, or cut, if need be).
        let longest = self
            .states
            .iter()
            .map(|s| text_width(s.name, CAPTION_TEXT))
            .fold(0.0, f32::max);
        let used = text_width(&time, CAPTION_TEXT)
            + if robots == 1 {
                text_width("  ", CAPTION_TEXT) + longest
            } else {
                0.0
            };
        let right = (self.width - PAD) as f32;
        let free = right - PAD as f32 - used - 16.0;
        if text_width(&self.name, CAPTION_TEXT) <= free {
            let x = right - text_width(&self.name, CAPTION_TEXT);
            c.text(x, y0, &self.name, CAPTION_TEXT, AXIS_TEXT);
        } else if free >= 4.0 * CELL_PX {
            let name = fit_label(&self.name, free, font_size(1));
            let x = right - text_width(&name, 1);
            c.text(x, y0 + 0.25 * cell, &name, 1, AXIS_TEXT);
        }
        if robots == 1 {
            let head = format!("{time}  ");
            c.text(PAD as f32, y0, &head, CAPTION_TEXT, INK);
            if let Some((s, done)) = current[0] {
                let (word, color) = status(s, done, 0);
                let x = PAD as f32 + text_width(&head, CAPTION_TEXT);
                c.text(x, y0, &word, CAPTION_TEXT, color);
            }
            return;
        }
        c.text(PAD as f32, y0, &time, CAPTION_TEXT, INK);
        if robots <= CAPTION_ROBOTS {
            for (i, cur) in current.iter().enumerate() {
                let Some((s, done)) = *cur else { continue };
                let (word, color) = status(s, done, i);
                let item_px = caption_item_px(&self.states);
                let cols = caption_columns(self.width, item_px) as usize;
                let x = PAD as f32 + (i % cols) as f32 * item_px as f32;
                let y = y0 + (1 + i / cols) as f32 * CAPTION_LINE as f32;
                let tag = format!("{i}: ");
                c.text(x, y, &tag, CAPTION_TEXT, INK);
                c.text(
                    x + text_width(&tag, CAPTION_TEXT),
                    y,
                    &word,
                    CAPTION_TEXT,
                    color,
                );
            }
        } else {
            let mut counts: Vec<(String, usize)> = Vec::new();
            for (i, cur) in current.iter().enumerate() {
                let Some((s, done)) = *cur else { continue };
                let word = status(s, done, i).0.to_lowercase();
                match counts.iter_mut().find(|(w, _)| *w == word) {
                    Some((_, n)) => *n += 1,
                    None => counts.push((word, 1)),
                }
            }
            let line = counts
                .iter()
                .map(|(w, n)| format!("{n} {w}"))
                .collect::<Vec<_>>()
                .join(", ");
            c.text(
                PAD as f32,
                y0 + CAPTION_LINE as f32,
                &fit_label(
                    &line,
                    (self.width - 2 * PAD) as f32,
                    font_size(CAPTION_TEXT),
                ),
                CAPTION_TEXT,
                INK,
            );
        }
    }

    /// The robots at one frame: rays, bodies, heading arrows.
    pub(super) fn draw_robots(&self, c: &mut Canvas, current: &[Option<(&Sample, bool)>]) {
        let rays = RayStyle {
            hit_width: 2.0,
            miss_width: 1.0,
            dot_px: 2.6,
        };
        let arrow_px = ((3.0 * self.body.radius_m * self.proj.ppm()) as f32).clamp(28.0, 90.0);
        for (i, cur) in current.iter().enumerate() {
            let Some((s, done)) = *cur else { continue };
            if !finite_pose(&s.pose) {
                continue;
            }
            if done {
                let o = self.outcomes.get(i).copied().unwrap_or(self.result.outcome);
                let oc = outcome_color(o);
                let style = BodyStyle {
                    fill: Some(outcome_tint(o)),
                    edge: rgb(oc[0], oc[1], oc[2]),
                    width: 1.8,
                    tick: INK,
                };
                draw_body(c, &self.proj, self.robots.body(i), &s.pose, style);
                continue;
            }
            let robot = self.robots.description(i);
            draw_rays(c, &self.proj, robot, s, rays);
            sonar::draw_beams(c, &self.proj, robot, s);
            let states = self.robot_states.get(i).copied().unwrap_or(&[]);
            let style = BodyStyle {
                fill: Some(state_tint(state_color(states, s.state))),
                edge: INK,
                width: 1.5,
                tick: INK,
            };
            draw_body(c, &self.proj, self.robots.body(i), &s.pose, style);
            let primary = s
                .annotations
                .iter()
                .filter(|a| a.importance == Importance::Primary);
            draw_annotations(c, &self.proj, &s.pose, primary, arrow_px);
        }
    }

    pub(super) fn encode(&self) -> Result<Vec<u8>, PlotError> {
        let last = self
            .tracks
            .iter()
            .filter_map(|t| t.last().map(|s| s.step))
            .max()
            .unwrap_or(0);
        let schedule = schedule(last, self.dt_s, self.options);
        let mut extra = self.annotation_colors();
        if !self.shortest.is_empty() {
            extra.push([SHORTEST[0], SHORTEST[1], SHORTEST[2]]);
        }
        let palette = Palette::new(&self.states, &extra);
        let mut layer = self.background()?;
        let (l, t, r, b) = self.proj.area();
        layer.set_clip_rect(l, t, r - l, b - t);
        let mut frame = self.canvas()?;
        frame.set_clip_rect(l, t, r - l, b - t);
        let table: Vec<[u8; 3]> = palette.colors.iter().map(|c| [c[0], c[1], c[2]]).collect();
        let mut gif = GifWriter::new(self.width as u16, self.height as u16, &table)?;
        let mut indices = vec![0u8; (self.width * self.height) as usize];
        // Each robot's last sample whose segment to the next is not yet drawn.
        let mut drawn = vec![0usize; self.tracks.len()];
        let path_stroke = stroke(PATH_PX, None);
        for (&step, &delay) in schedule.steps.iter().zip(&schedule.delays_cs) {
            // The paths up to this step, onto the layer.
            let mut runs = Polylines::new(self.proj.clip_box());
            for ((track, next), states) in self
                .tracks
                .iter()
                .zip(drawn.iter_mut())
                .zip(&self.robot_states)
            {
                while *next + 1 < track.len() && track[*next + 1].step <= step {
                    let (a, b) = (track[*next], track[*next + 1]);
                    let color = state_color(states, a.state);
                    runs.push(color, [a.pose.x, a.pose.y], [b.pose.x, b.pose.y]);
                    *next += 1;
                }
                runs.push([0; 3], [f64::NAN; 2], [f64::NAN; 2]);
            }
            for (color, points) in &runs.runs {
                let px: Vec<(f32, f32)> = points.iter().map(|&p| self.proj.px(p)).collect();
                if let Some(path) = poly_path(&px, false) {
                    let c = color;
                    layer.stroke(&path, rgb(c[0], c[1], c[2]), &path_stroke, true);
                }
            }
            frame.pixmap.data_mut().copy_from_slice(layer.pixmap.data());
            let current: Vec<Option<(&Sample, bool)>> = self
                .tracks
                .iter()
                .map(|track| {
                    let s = at_step(track, step)?;
                    // A robot's last sample is the step it finished in.
                    let done = track.last().is_some_and(|l| core::ptr::eq(*l, s));
                    Some((s, done))
                })
                .collect();
            self.draw_robots(&mut frame, &current);
            self.draw_caption(&mut frame, step, &current);
            palette.indices(frame.pixmap.data(), &mut indices);
            gif.frame(&indices, delay.min(u16::MAX as u32) as u16)?;
        }
        Ok(gif.finish()?)
    }

    /// The colours of the annotations the animation draws (the primary
    /// ones), each once, at most [`ANNOTATION_COLORS`] of them.
    pub(super) fn annotation_colors(&self) -> Vec<[u8; 3]> {
        let mut out: Vec<[u8; 3]> = Vec::new();
        let primary = self
            .tracks
            .iter()
            .flatten()
            .flat_map(|s| &s.annotations)
            .filter(|a| a.importance == Importance::Primary);
        for a in primary {
            if !out.contains(&a.style.color) {
                out.push(a.style.color);
                if out.len() == ANNOTATION_COLORS {
                    break;
                }
            }
        }
        out
    }
}

/// At most this many annotation colours get palette entries of their own.
pub(super) const ANNOTATION_COLORS: usize = 8;
