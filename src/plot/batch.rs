//! Charts of a batch: how the runs ended, how long the successful ones
//! took, and where the goals of the maps lay, by outcome; drawn with the
//! chart layer ([`crate::chart`]).

use super::scene::Body;
use super::ImageFormat;
use crate::batch::{BatchSummary, ResultRow};
use crate::chart::{
    palette::outcome_color, BarChart, ChartError, Group, Histogram, Landmark, Marker, Scatter,
};
use crate::hal::RobotDescription;
use crate::sim::Outcome;

/// Every outcome, in the order charts show them.
const OUTCOMES: [Outcome; 5] = Outcome::ALL;

/// One recorded run of a batch as `plot.png` draws it, for
/// [`crate::batch::PlotRequest::render`] (the maps a batch plots by
/// outcome).
///
/// # Errors
/// As [`super::render_robots_image`].
pub fn render_batch_run_png(
    map: &crate::map::Map,
    robots: &[RobotDescription],
    result: &crate::sim::RunResult,
) -> Result<Vec<u8>, Box<dyn std::error::Error + Send + Sync>> {
    Ok(super::render_robots_image(
        map,
        robots,
        result,
        None,
        ImageFormat::Png,
    )?)
}

/// Renders the charts of a batch as PNG images or SVG documents, named
/// for the files to write (`.png` or `.svg`): `outcomes` (a bar chart of
/// how many runs ended how, with the counts and shares), `time_to_goal`
/// (a histogram of the simulated time of the runs that reached their
/// goal, with the median as [`BatchSummary`] gives it) and `goals` (where each robot's goal lay from
/// its start, from `goals` by map name: a dot per robot, coloured by its
/// map's outcome, over a metre grid with the start at the origin). On the
/// reference's random maps the robot starts at the origin, so these are
/// the goals as placed. Rows without goals in `goals` are left out of the
/// goals chart (its title says how many). The same input gives the same
/// bytes.
///
/// # Errors
/// [`ChartError::Encode`] when an image cannot be written;
/// [`ChartError::Extent`] when the goals are too far apart to draw.
pub fn render_batch_plots(
    rows: &[ResultRow],
    goals: &[(String, Vec<[f64; 2]>)],
    format: ImageFormat,
) -> Result<Vec<(String, Vec<u8>)>, ChartError> {
    let ext = format.extension();
    Ok(vec![
        (
            format!("outcomes.{ext}"),
            outcomes_chart(rows).render(format)?,
        ),
        (
            format!("time_to_goal.{ext}"),
            time_chart(rows).render(format)?,
        ),
        (
            format!("goals.{ext}"),
            goals_chart(rows, goals).render(format)?,
        ),
    ])
}

/// The bar chart of outcomes.
fn outcomes_chart(rows: &[ResultRow]) -> BarChart {
    let counts: Vec<(&str, usize, [u8; 3])> = OUTCOMES
        .iter()
        .map(|&o| {
            let n = rows.iter().filter(|r| r.outcome == o).count();
            (o.name(), n, outcome_color(o))
        })
        .collect();
    let total = rows.len();
    let title = format!(
        "outcomes of {total} {}",
        if total == 1 { "run" } else { "runs" }
    );
    let mut chart = BarChart::counts(&title, "maps", &counts);
    chart.x_name = "outcome".to_string();
    chart
}

/// The simulated times of the runs that reached their goal, sorted.
fn goal_times(rows: &[ResultRow]) -> Vec<f64> {
    let mut times: Vec<f64> = rows
        .iter()
        .filter(|r| r.outcome == Outcome::Goal && r.sim_time_s.is_finite())
        .map(|r| r.sim_time_s)
        .collect();
    times.sort_by(f64::total_cmp);
    times
}

/// The histogram of the time to goal.
fn time_chart(rows: &[ResultRow]) -> Histogram {
    let times = goal_times(rows);
    let title = match times.len() {
        0 => "time to goal: no run reached its goal".to_string(),
        n => {
            let mean = times.iter().sum::<f64>() / n as f64;
            format!("time to goal of {n} runs: mean {mean:.2} s")
        }
    };
    // The median as the batch's summary gives it (nearest rank), so the
    // chart and the summary line agree.
    let marker = BatchSummary::of(rows, None)
        .time_to_goal_median_s
        .map(|median| Marker {
            label: format!("median {median:.2} s"),
            at: median,
        });
    let mut chart = Histogram::new(&title, "simulated time to goal (s)", "maps", times);
    chart.color = outcome_color(Outcome::Goal);
    chart.marker = marker;
    chart.empty_note = "no run reached its goal".to_string();
    chart
}

/// The scatter of goal positions by outcome.
fn goals_chart(rows: &[ResultRow], goals: &[(String, Vec<[f64; 2]>)]) -> Scatter {
    let lookup: std::collections::HashMap<&str, &[[f64; 2]]> = goals
        .iter()
        .map(|(n, g)| (n.as_str(), g.as_slice()))
        .collect();
    let mut points: Vec<([f64; 2], Outcome)> = Vec::new();
    let mut missing = 0;
    for r in rows {
        let before = points.len();
        let of_map = lookup.get(r.map.as_str()).copied().unwrap_or_default();
        points.extend(
            of_map
                .iter()
                .filter(|g| g[0].is_finite() && g[1].is_finite())
                .map(|g| (*g, r.outcome)),
        );
        missing += usize::from(points.len() == before);
    }
    let maps = rows.len() - missing;
    let mut title = if points.len() == maps {
        format!("goals of {maps} maps by outcome, from the start")
    } else {
        format!(
            "goals of {} robots on {maps} maps by outcome, from each start",
            points.len()
        )
    };
    if missing > 0 {
        title.push_str(&format!(", {missing} without a goal"));
    }
    let mut chart = Scatter::new(&title, "x (m)", "y (m)");
    chart.equal_axes = true;
    chart.minor_grid = 4;
    // About square, for the square metres.
    chart.size = (880, 720);
    // Goals first, then the failures over them, so the rare ones show.
    for o in OUTCOMES {
        chart.groups.push(Group {
            name: o.name().to_string(),
            color: outcome_color(o),
            points: points
                .iter()
                .filter(|(_, x)| *x == o)
                .map(|(g, _)| *g)
                .collect(),
        });
    }
    let body = Body::of(&RobotDescription::khepera_iii());
    chart.landmark = Some(Landmark {
        label: "start".to_string(),
        outline: body.outline.clone(),
    });
    chart
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::batch::test_row as row;

    #[test]
    fn every_robot_of_a_map_gets_a_dot() {
        let rows = vec![row("m", Outcome::Collision, 3.0)];
        let dots = |goals: Vec<[f64; 2]>| {
            let chart = goals_chart(&rows, &[("m".to_string(), goals)]);
            let png = image::load_from_memory(&chart.render(ImageFormat::Png).unwrap())
                .unwrap()
                .to_rgb8();
            let red = outcome_color(Outcome::Collision);
            png.pixels().filter(|p| p.0 == red).count()
        };
        let one = dots(vec![[2.0, 1.0]]);
        let two = dots(vec![[2.0, 1.0], [-1.0, -2.0]]);
        // The legend's marker is there either way; the second robot adds a dot.
        assert!(one > 0 && two > one + one / 4, "{one} {two}");
    }

    #[test]
    fn the_median_is_marked_and_counts_are_noted() {
        let rows = vec![
            row("a", Outcome::Goal, 12.0),
            row("b", Outcome::Goal, 14.5),
            row("c", Outcome::Collision, 3.0),
        ];
        let svg = |bytes: Vec<u8>| String::from_utf8(bytes).unwrap();
        let time = svg(time_chart(&rows).render(ImageFormat::Svg).unwrap());
        assert!(time.contains(">median 12.00 s</text>"), "{time}");
        let outcomes = svg(outcomes_chart(&rows).render(ImageFormat::Svg).unwrap());
        assert!(outcomes.contains(">2 (66.7%)</text>"), "{outcomes}");
        assert!(outcomes.contains(">0 (0.0%)</text>"), "{outcomes}");
    }

    #[test]
    fn batch_plots_render_and_are_deterministic() {
        let rows = vec![
            row("a", Outcome::Goal, 12.0),
            row("b", Outcome::Goal, 14.5),
            row("c", Outcome::Collision, 3.0),
            row("d", Outcome::Timeout, 120.0),
            row("e", Outcome::Fault, 1.0),
            row("f", Outcome::Goal, 30.0),
            row("g", Outcome::Unreachable, 120.0),
        ];
        let goals: Vec<(String, Vec<[f64; 2]>)> = vec![
            ("a".into(), vec![[1.0, 0.5]]),
            ("b".into(), vec![[-1.0, 2.0]]),
            ("c".into(), vec![[2.0, -1.5]]),
            ("d".into(), vec![[0.5, 3.0]]),
            ("e".into(), vec![[-2.0, -2.0]]),
            ("g".into(), vec![[3.0, 0.0]]),
        ];
        let plots = render_batch_plots(&rows, &goals, ImageFormat::Png).unwrap();
        let names: Vec<&str> = plots.iter().map(|(n, _)| n.as_str()).collect();
        assert_eq!(names, ["outcomes.png", "time_to_goal.png", "goals.png"]);
        for (_, png) in &plots {
            let img = image::load_from_memory(png).unwrap().to_rgb8();
            assert!(img.width() >= 400 && img.height() >= 300);
        }
        let goals_png = image::load_from_memory(&plots[2].1).unwrap().to_rgb8();
        for o in OUTCOMES {
            assert!(goals_png.pixels().any(|p| p.0 == outcome_color(o)), "{o}");
        }
        assert_eq!(
            plots,
            render_batch_plots(&rows, &goals, ImageFormat::Png).unwrap()
        );
        let svgs = render_batch_plots(&rows, &goals, ImageFormat::Svg).unwrap();
        let names: Vec<&str> = svgs.iter().map(|(n, _)| n.as_str()).collect();
        assert_eq!(names, ["outcomes.svg", "time_to_goal.svg", "goals.svg"]);
        // Nothing at all still draws.
        for (_, png) in render_batch_plots(&[], &[], ImageFormat::Png).unwrap() {
            image::load_from_memory(&png).unwrap();
        }
    }
}
