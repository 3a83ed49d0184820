//! `sobot run`: one map's robots to the end, the trajectory, the plot and
//! the animation.

use crate::common::{prepare_output_dir, robot_option, write, BrainArgs, NoiseArgs};
use anyhow::{bail, Context, Result};
use clap::Args;
use sobot::map::Map;
use sobot::plot::ImageFormat;
use sobot::sim::{self, RunOptions, Simulation};
use std::path::PathBuf;

#[derive(Args)]
pub(crate) struct RunArgs {
    /// The map file (TOML).
    #[arg(long, value_name = "FILE")]
    pub(crate) map: PathBuf,
    /// Directory to write trajectory.csv and plot.png into (created if needed).
    #[arg(long, value_name = "DIR", default_value = "out")]
    pub(crate) out: PathBuf,
    /// Simulated time limit before a timeout (seconds).
    #[arg(long, value_name = "SECONDS", default_value_t = 120.0)]
    pub(crate) max_time: f64,
    /// Print the summary as a JSON object instead of a sentence.
    #[arg(long)]
    pub(crate) json: bool,
    /// Also write an animated GIF of the run to FILE.
    #[arg(long, value_name = "FILE")]
    pub(crate) gif: Option<PathBuf>,
    /// Playback speed of the GIF: 1 = real time, 2 = twice as fast.
    #[arg(
        long,
        value_name = "X",
        default_value_t = 1.0,
        allow_negative_numbers = true
    )]
    pub(crate) speed: f64,
    /// Show the rays, headings and wall estimate in plot.png at this
    /// simulated time (seconds; default: the end of the run).
    #[arg(long, value_name = "T", allow_negative_numbers = true)]
    pub(crate) snapshot_at: Option<f64>,
    /// Run this robot for every robot of the map, whatever the map names:
    /// `khepera-iii`, `khepera-iv` or a robot file.
    #[arg(long, value_name = "NAME|FILE")]
    pub(crate) robot: Option<String>,
    /// The plot's format: png, or svg (plot.svg: vector shapes, text as text).
    #[arg(long, value_name = "png|svg", default_value_t = ImageFormat::Png)]
    pub(crate) format: ImageFormat,
    /// Also judge the map with the evaluation oracle (as `batch --oracle`):
    /// print whether each goal is reachable, the shortest path and the
    /// path ratio, and draw the shortest path in the plot and the GIF.
    #[arg(long)]
    pub(crate) oracle: bool,
    #[command(flatten)]
    pub(crate) brain: BrainArgs,
    #[command(flatten)]
    pub(crate) noise: NoiseArgs,
}

/// The most robot-steps `sobot run` records (about 2.5 GB).
pub(crate) const MAX_RECORDED_SAMPLES: u64 = 5_000_000;

pub(crate) fn run(args: &RunArgs) -> Result<()> {
    if !(args.speed.is_finite() && args.speed > 0.0) {
        bail!(
            "--speed {}: the playback speed must be a positive number (1 = real time)",
            args.speed
        );
    }
    if let Some(t) = args.snapshot_at {
        if !(t.is_finite() && t >= 0.0) {
            bail!("--snapshot-at {t}: the snapshot time must be a non-negative number of seconds");
        }
    }
    if let Some(gif) = &args.gif {
        if gif.is_dir() {
            bail!("--gif {}: is a directory, not a file", gif.display());
        }
        if let Some(parent) = gif.parent().filter(|p| !p.as_os_str().is_empty()) {
            std::fs::create_dir_all(parent)
                .with_context(|| format!("{}: cannot create", parent.display()))?;
        }
    }
    let brain = args.brain.config()?;
    let noise = args.noise.options()?;
    let robot = robot_option(args.robot.as_deref())?;
    let (map, descriptions) = Map::load_with_robots(&args.map, robot.as_ref())?;
    for warning in map.warnings() {
        eprintln!("warning: {}: {warning}", args.map.display());
    }
    let options = RunOptions {
        max_time_s: args.max_time,
        ..RunOptions::default()
    };
    let specs = map.robot_specs(descriptions.clone(), &brain);
    let mut simulation = Simulation::with_robots(&map, &specs, options)
        .with_context(|| format!("{}", args.map.display()))?;
    if !noise.is_default() {
        simulation = simulation
            .with_noise(&noise.for_map(&map))
            .with_context(|| format!("{}", args.map.display()))?;
    }
    // With noise, the CSV also shows how far the odometry has drifted.
    let columns = sim::CsvColumns {
        est_err: simulation.noisy(),
    };
    // `run` keeps every robot's every step for the CSV, the plot and the
    // GIF (about half a kilobyte each): refuse what would not fit.
    let robots = map.placements().len();
    let samples = (robots as u64).saturating_mul(options.max_steps().saturating_add(1));
    if samples > MAX_RECORDED_SAMPLES {
        bail!(
            "{}: {robots} robots for up to {} steps would record {samples} samples, more than the \
             {MAX_RECORDED_SAMPLES} `sobot run` keeps in memory; lower --max-time, or use `sobot batch`, \
             which records nothing",
            args.map.display(),
            options.max_steps()
        );
    }
    prepare_output_dir(&args.out)?;

    let result = simulation.run(true);
    let verdict = args
        .oracle
        .then(|| sobot::oracle::evaluate_each(&map, &descriptions, brain.goal_radius_m()));
    let shortest: Vec<Vec<[f64; 2]>> = verdict
        .iter()
        .flat_map(|v| v.robots.iter().map(|r| r.path.clone()))
        .collect();

    let mut csv = Vec::new();
    sim::write_trajectory_csv_with(&result.samples, columns, &mut csv)?;
    let png = sobot::plot::render_robots_image_with_shortest(
        &map,
        &descriptions,
        &result,
        args.snapshot_at,
        args.format,
        &shortest,
    )
    .context("drawing the plot")?;
    let csv_path = args.out.join("trajectory.csv");
    let png_path = args.out.join(format!("plot.{}", args.format.extension()));
    write(&csv_path, &csv)?;
    write(&png_path, &png)?;
    if let Some(gif_path) = &args.gif {
        let options = sobot::plot::GifOptions {
            speed: args.speed,
            ..sobot::plot::GifOptions::default()
        };
        let gif = sobot::plot::render_robots_gif_with_shortest(
            &map,
            &descriptions,
            &result,
            &options,
            &shortest,
        )
        .context("drawing the animation")?;
        write(gif_path, &gif)?;
    }

    let s = result.summary();
    let oracle = verdict.as_ref().map(|v| {
        let cells = sobot::batch::OracleCells::new(v, s.outcome, s.path_length_m);
        (v, cells)
    });
    if args.json {
        match &oracle {
            // The summary's own field order, then the oracle's object.
            Some((verdict, cells)) => {
                #[derive(serde::Serialize)]
                struct Judged<'a, S> {
                    #[serde(flatten)]
                    summary: &'a S,
                    oracle: serde_json::Value,
                }
                let judged = Judged {
                    summary: &s,
                    oracle: serde_json::json!({
                        "solvable": verdict.solvable.name(),
                        "shortest_path_m": cells.shortest_path_m,
                        "path_ratio": cells.path_ratio,
                    }),
                };
                println!("{}", serde_json::to_string(&judged)?);
            }
            None => println!("{}", serde_json::to_string(&s)?),
        }
    } else {
        let why = |fault: Option<&str>| fault.map(|f| format!(": {f}")).unwrap_or_default();
        println!(
            "{}: {} after {} steps ({:.2} s simulated), path {:.3} m{}",
            s.map,
            s.outcome,
            s.steps,
            s.sim_time_s,
            s.path_length_m,
            why(s.fault.or(s.reason))
        );
        for r in s.robots.iter().flatten() {
            println!(
                "  robot {}: {} after {} steps ({:.2} s), path {:.3} m{}",
                r.robot,
                r.outcome,
                r.steps,
                r.sim_time_s,
                r.path_length_m,
                why(r.fault.as_deref().or(r.reason.as_deref()))
            );
        }
        if let Some((verdict, cells)) = &oracle {
            let mut line = format!("oracle: solvable {}", verdict.solvable);
            if let Some(m) = cells.shortest_path_m {
                line += &format!(", shortest path {m:.3} m");
            }
            if let Some(r) = cells.path_ratio {
                line += &format!(", path ratio {r:.3}");
            }
            println!("{line}");
        }
        match &args.gif {
            Some(gif) => eprintln!(
                "wrote {}, {} and {}",
                csv_path.display(),
                png_path.display(),
                gif.display()
            ),
            None => eprintln!("wrote {} and {}", csv_path.display(), png_path.display()),
        }
    }
    Ok(())
}
