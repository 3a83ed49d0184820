//! `sobot oracle`: ground truth from a map's geometry.

use crate::common::{parse_seeds, robot_option};
use anyhow::{bail, Context, Result};
use clap::Args;
use sobot::hal::RobotDescription;
use sobot::map::{random_map, Map, RandomMapSpec};
use sobot::sim::Outcome;
use std::path::PathBuf;

#[derive(Args)]
pub(crate) struct OracleArgs {
    /// The map file (TOML).
    #[arg(
        long,
        value_name = "FILE",
        conflicts_with = "seeds",
        required_unless_present = "seeds"
    )]
    pub(crate) map: Option<PathBuf>,
    /// Random maps for seeds A..B instead: count the verdicts and time them.
    #[arg(long, value_name = "A..B")]
    pub(crate) seeds: Option<String>,
    /// Print JSON instead of sentences.
    #[arg(long)]
    pub(crate) json: bool,
    /// Judge this robot's body for every robot, whatever the map names:
    /// `khepera-iii`, `khepera-iv` or a robot file. Random maps are drawn around it.
    #[arg(long, value_name = "NAME|FILE")]
    pub(crate) robot: Option<String>,
    /// The goal disc's radius (m): how close a brain declares arrival.
    #[arg(long, value_name = "M", default_value_t = 0.05)]
    pub(crate) goal_radius: f64,
    /// Also find each solvable robot's margin: how much wider than its
    /// circumscribed disc a disc may be and still reach the goal (m, to
    /// 1 mm, at most 0.256). With --seeds, print each map's and count the
    /// maps by margin.
    #[arg(long)]
    pub(crate) margin: bool,
    /// With --seeds: a batch's results file over those seeds (run with the
    /// same --robot); count its outcomes on the solvable maps by margin.
    #[arg(long, value_name = "FILE", requires = "seeds")]
    pub(crate) results: Option<PathBuf>,
}

/// The margin classes `--seeds --margin` counts the solvable maps in:
/// each class's upper end (m), the last open.
const MARGIN_CLASSES_M: [f64; 5] = [0.005, 0.01, 0.02, 0.05, f64::INFINITY];

pub(crate) fn oracle(args: &OracleArgs) -> Result<()> {
    use sobot::oracle::{evaluate, evaluate_each, margin, Solvability};
    let given = robot_option(args.robot.as_deref())?;
    let goal_radius_m = args.goal_radius;
    if !(goal_radius_m.is_finite() && goal_radius_m >= 0.0) {
        bail!("--goal-radius: {goal_radius_m} is not a distance (a finite number ≥ 0)");
    }
    let Some(map_path) = &args.map else {
        let robot = given.unwrap_or_else(RobotDescription::khepera_iii);
        let seeds = parse_seeds(args.seeds.as_deref().unwrap_or_default())?;
        let spec = RandomMapSpec::default();
        let outcomes = match &args.results {
            Some(path) => Some(read_outcomes(path)?),
            None => None,
        };
        let margins = args.margin || outcomes.is_some();
        let (mut counts, mut slowest, mut total) = ([0u64; 3], 0.0f64, 0.0f64);
        let mut by_margin = [0u64; MARGIN_CLASSES_M.len()];
        // Per margin class, each outcome's count in the results.
        let mut results_by_margin = [[0u64; Outcome::ALL.len()]; MARGIN_CLASSES_M.len()];
        let mut not_in_results = 0u64;
        for seed in seeds.clone() {
            let map = random_map(seed, &spec, &robot);
            let started = std::time::Instant::now();
            let verdict = evaluate(&map, &robot, goal_radius_m);
            let took = started.elapsed().as_secs_f64();
            (slowest, total) = (slowest.max(took), total + took);
            counts[match verdict.solvable {
                Solvability::Yes => 0,
                Solvability::No => 1,
                Solvability::Unknown => 2,
            }] += 1;
            if margins {
                let placement = &map.placements()[0];
                let first = verdict.robots.first();
                let m = margin(&map.obstacles, placement, &robot, goal_radius_m, first);
                if let Some(m) = m {
                    let class = MARGIN_CLASSES_M
                        .iter()
                        .position(|&top| m < top)
                        .unwrap_or(0);
                    by_margin[class] += 1;
                    match outcomes.as_ref().map(|o| o.get(map.display_name())) {
                        Some(Some(outcome)) => {
                            let k = Outcome::ALL.iter().position(|o| o == outcome).unwrap_or(0);
                            results_by_margin[class][k] += 1;
                        }
                        Some(None) => not_in_results += 1,
                        None => {}
                    }
                }
                if args.margin {
                    print_margin(map.display_name(), verdict.solvable, m, args.json);
                }
            }
        }
        let n = seeds.end - seeds.start;
        let share = |c: u64| 100.0 * c as f64 / n as f64;
        let mean_ms = 1e3 * total / n as f64;
        if args.json {
            let mut v = serde_json::json!({
                "maps": n, "yes": counts[0], "no": counts[1], "unknown": counts[2],
                "mean_ms": mean_ms, "max_ms": 1e3 * slowest,
            });
            if margins {
                v["yes_by_margin_mm"] = margin_classes(&by_margin)
                    .into_iter()
                    .map(|(class, count)| (class, serde_json::json!(count)))
                    .collect::<serde_json::Map<_, _>>()
                    .into();
            }
            if outcomes.is_some() {
                let names = margin_classes(&by_margin)
                    .into_iter()
                    .map(|(class, _)| class);
                v["results_by_margin_mm"] = names
                    .zip(&results_by_margin)
                    .map(|(class, each)| {
                        let maps: u64 = each.iter().sum();
                        let mut o = serde_json::json!({ "maps": maps });
                        for (outcome, count) in Outcome::ALL.iter().zip(each) {
                            o[outcome.name()] = serde_json::json!(count);
                        }
                        (class, o)
                    })
                    .collect::<serde_json::Map<_, _>>()
                    .into();
                v["yes_not_in_results"] = serde_json::json!(not_in_results);
            }
            println!("{v}");
        } else {
            println!(
                "{n} maps: yes {} ({:.1}%), no {} ({:.1}%), unknown {} ({:.1}%); \
                 {mean_ms:.2} ms per map (slowest {:.1} ms)",
                counts[0],
                share(counts[0]),
                counts[1],
                share(counts[1]),
                counts[2],
                share(counts[2]),
                1e3 * slowest
            );
            if margins {
                let classes: Vec<String> = margin_classes(&by_margin)
                    .into_iter()
                    .map(|(class, count)| format!("{class} mm {count}"))
                    .collect();
                println!("yes maps by margin: {}", classes.join(", "));
            }
            if let Some(path) = &args.results {
                println!("{} on the yes maps, by margin:", path.display());
                let names = margin_classes(&by_margin)
                    .into_iter()
                    .map(|(class, _)| class);
                for (class, each) in names.zip(&results_by_margin) {
                    let maps: u64 = each.iter().sum();
                    let parts: Vec<String> = Outcome::ALL
                        .iter()
                        .zip(each)
                        .map(|(o, &c)| match (o, maps) {
                            (Outcome::Goal, n) if n > 0 => {
                                format!("goal {c} ({:.1}%)", 100.0 * c as f64 / n as f64)
                            }
                            _ => format!("{} {c}", o.name()),
                        })
                        .collect();
                    println!("  {class} mm: {maps} maps, {}", parts.join(", "));
                }
                if not_in_results > 0 {
                    println!("  ({not_in_results} yes maps have no row in it)");
                }
            }
        }
        return Ok(());
    };
    let map = Map::load(map_path)?;
    let robots = match given {
        Some(robot) => vec![robot; map.placements().len()],
        None => map.descriptions(map_path)?,
    };
    let verdict = evaluate_each(&map, &robots, goal_radius_m);
    let placements = map.placements();
    let margins: Vec<Option<f64>> = verdict
        .robots
        .iter()
        .zip(placements.iter().zip(&robots))
        .map(|(v, (placement, robot))| {
            args.margin
                .then(|| margin(&map.obstacles, placement, robot, goal_radius_m, Some(v)))
                .flatten()
        })
        .collect();
    if args.json {
        let robots: Vec<_> = verdict
            .robots
            .iter()
            .zip(&margins)
            .map(|(r, m)| {
                let mut v = serde_json::json!({
                    "solvable": r.solvable.name(),
                    "shortest_path_m": r.shortest_path_m,
                    "shortest_path_lower_bound_m": r.shortest_path_lower_bound_m,
                    "path": r.path,
                });
                if args.margin {
                    v["margin_m"] = serde_json::json!(m);
                }
                v
            })
            .collect();
        let v = serde_json::json!({
            "map": map.display_name(),
            "solvable": verdict.solvable.name(),
            "shortest_path_m": verdict.shortest_path_m,
            "robots": robots,
        });
        println!("{v}");
        return Ok(());
    }
    let length =
        |m: Option<f64>| m.map_or_else(String::new, |m| format!(", shortest path {m:.3} m"));
    let room = |m: Option<f64>| m.map_or_else(String::new, |m| format!(", margin {m:.3} m"));
    let single = match margins.as_slice() {
        [m] => *m,
        _ => None,
    };
    println!(
        "{}: solvable {}{}{}",
        map.display_name(),
        verdict.solvable,
        length(verdict.shortest_path_m),
        room(single)
    );
    if verdict.robots.len() > 1 {
        for (i, (r, m)) in verdict.robots.iter().zip(&margins).enumerate() {
            println!(
                "  robot {i}: solvable {}{}{}",
                r.solvable,
                length(r.shortest_path_m),
                room(*m)
            );
        }
    }
    Ok(())
}

/// Each map's outcome in the results file at `path`, by map name.
fn read_outcomes(path: &std::path::Path) -> Result<std::collections::HashMap<String, Outcome>> {
    if !path.is_file() {
        bail!("--results {}: no such results file", path.display());
    }
    let recovered = sobot::batch::read_results(path)
        .with_context(|| format!("--results {}", path.display()))?;
    Ok(recovered
        .rows
        .into_iter()
        .map(|row| (row.map, row.outcome))
        .collect())
}

/// One random map's margin, as a line: a sentence, or a JSON object.
fn print_margin(
    map: &str,
    solvable: sobot::oracle::Solvability,
    margin_m: Option<f64>,
    json: bool,
) {
    if json {
        let v = serde_json::json!({"map": map, "solvable": solvable.name(), "margin_m": margin_m});
        println!("{v}");
    } else {
        match margin_m {
            Some(m) => println!("{map}: solvable {solvable}, margin {m:.3} m"),
            None => println!("{map}: solvable {solvable}"),
        }
    }
}

/// The margin classes' names (mm, e.g. `5-10`, `50+`) with their counts.
fn margin_classes(counts: &[u64]) -> Vec<(String, u64)> {
    let mut low = 0.0;
    MARGIN_CLASSES_M
        .iter()
        .zip(counts)
        .map(|(&top, &count)| {
            let name = if top.is_finite() {
                format!("{:.0}-{:.0}", 1e3 * low, 1e3 * top)
            } else {
                format!("{:.0}+", 1e3 * low)
            };
            low = top;
            (name, count)
        })
        .collect()
}
