//! `sobot tune`: fitting a brain's parameters (CMA-ES) and validating them.

use crate::common::{load_maps, progress_bar, write, BrainArgs, RunLimitsArgs};
use anyhow::{bail, Context, Result};
use clap::Args;
use sobot::hal::RobotDescription;
use sobot::plot::ImageFormat;
use sobot::sim::RunOptions;
use std::path::PathBuf;

#[derive(Args)]
pub(crate) struct TuneArgs {
    #[command(flatten)]
    pub(crate) brain: BrainArgs,
    /// The parameters to tune, by dotted key (default: every parameter the
    /// brain declares tunable).
    #[arg(long, value_name = "KEY,KEY,...", value_delimiter = ',')]
    pub(crate) params: Vec<String>,
    /// Train on the random maps of seeds A..B.
    #[arg(
        long,
        value_name = "A..B",
        conflicts_with = "train_maps",
        required_unless_present = "train_maps"
    )]
    pub(crate) train_seeds: Option<String>,
    /// Train on every *.toml below DIR.
    #[arg(long, value_name = "DIR")]
    pub(crate) train_maps: Option<PathBuf>,
    /// Report on the random maps of seeds C..D (never used in the search).
    #[arg(long, value_name = "C..D", conflicts_with = "validate_maps")]
    pub(crate) validate_seeds: Option<String>,
    /// Report on every *.toml below DIR (never used in the search).
    #[arg(long, value_name = "DIR")]
    pub(crate) validate_maps: Option<PathBuf>,
    /// How many candidates the search may evaluate.
    #[arg(long, value_name = "N", default_value_t = 300)]
    pub(crate) budget: usize,
    /// The search's seed.
    #[arg(long, value_name = "S", default_value_t = 0)]
    pub(crate) seed: u64,
    /// The search's first step, as a fraction of each parameter's range
    /// (between 0 and 1; smaller searches closer round the starting values).
    #[arg(long, value_name = "FRACTION", default_value_t = 0.2)]
    pub(crate) step: f64,
    /// Candidates per generation (0: CMA-ES's usual 4 + 3 ln n for n
    /// parameters, 12 for the classic's 17).
    #[arg(long, value_name = "N", default_value_t = 0)]
    pub(crate) population: usize,
    /// What to maximise: balanced (goal rate − 4 × collision rate − 0.1 ×
    /// mean time to goal / time limit), goal, safe (goal rate − 10 ×
    /// collision rate), or your own weights: collision=W,time=T (goal rate
    /// − W × collision rate − T × mean time to goal / time limit).
    #[arg(long, value_name = "NAME", default_value = "balanced")]
    pub(crate) objective: String,
    /// The tuned brain file; tune.csv and tune.png go beside it.
    #[arg(long, value_name = "FILE", default_value = "tuned.toml")]
    pub(crate) out: PathBuf,
    /// Continue the search logged in tune.csv beside --out.
    #[arg(long)]
    pub(crate) resume: bool,
    #[command(flatten)]
    pub(crate) limits: RunLimitsArgs,
    /// The chart's format: png (tune.png), or svg (tune.svg).
    #[arg(long, value_name = "png|svg", default_value_t = ImageFormat::Png)]
    pub(crate) format: ImageFormat,
}

pub(crate) fn tune(args: &TuneArgs) -> Result<()> {
    use sobot::tune::{Objective, TuneOptions};
    let start = args.brain.config()?;
    let objective = match Objective::parse(&args.objective) {
        Ok(o) => o,
        Err(why) => bail!("--objective {}: {why}", args.objective),
    };
    if args.out.is_dir() {
        bail!(
            "--out {}: is a directory, not a brain file",
            args.out.display()
        );
    }
    let robot = RobotDescription::khepera_iii();
    let train = load_maps(
        args.train_seeds.as_deref(),
        args.train_maps.as_deref(),
        &robot,
    )?;
    let validate = load_maps(
        args.validate_seeds.as_deref(),
        args.validate_maps.as_deref(),
        &robot,
    )?;
    let train_names: std::collections::HashSet<&str> =
        train.iter().map(|(n, _)| n.as_str()).collect();
    if let Some((name, _)) = validate
        .iter()
        .find(|(n, _)| train_names.contains(n.as_str()))
    {
        bail!("map `{name}` is both a training and a validation map: the validation maps must be others");
    }
    let options = TuneOptions {
        start,
        keys: args.params.iter().map(|k| k.trim().to_string()).collect(),
        budget: args.budget,
        seed: args.seed,
        step: args.step,
        population: args.population,
        objective,
        run: RunOptions {
            max_time_s: args.limits.max_time,
            ..RunOptions::default()
        },
        threads: args.limits.threads,
    };
    let log = sobot::tune::log_path(&args.out);
    let bar = progress_bar(
        args.budget as u64,
        "{bar:40} {pos}/{len} candidates, {elapsed} elapsed, ETA {eta}",
    );
    let report = sobot::tune::tune(
        &train,
        &validate,
        &robot,
        &options,
        &log,
        args.resume,
        &|done, _| bar.set_position(done as u64),
    )?;
    bar.finish_and_clear();

    let pct = |r: f64| format!("{:.1}%", 100.0 * r);
    let describe = |s: &sobot::tune::Stats| {
        format!(
            "goal {}, collision {}, timeout {}, unreachable {}, mean time to goal {:.1} s",
            pct(s.goal_rate),
            pct(s.collision_rate),
            pct(s.timeout_rate),
            pct(s.unreachable_rate),
            s.mean_time_to_goal_s
        )
    };
    let mut header = vec![
        format!(
            "Tuned by `sobot tune` ({} evaluations, seed {}, objective {}) over {}.",
            report.evaluations.len(),
            args.seed,
            objective,
            report.keys.join(", ")
        ),
        format!(
            "Training ({} maps): score {:.4} -> {:.4}; {}.",
            train.len(),
            report.start_train.1,
            report.best_train.1,
            describe(&report.best_train.0)
        ),
    ];
    if let Some((before, after)) = &report.validation {
        header.push(format!(
            "Validation ({} maps, never searched): before {}; after {}.",
            validate.len(),
            describe(before),
            describe(after)
        ));
    }
    let chart_path = args
        .out
        .with_file_name(format!("tune.{}", args.format.extension()));
    let chart =
        sobot::tune::chart(&report.evaluations, args.format).context("drawing the tuning chart")?;
    write(
        &args.out,
        sobot::brain::brain_file_text(&report.best, &header).as_bytes(),
    )?;
    write(&chart_path, &chart)?;
    if report.resumed > 0 {
        eprintln!(
            "resumed: {} evaluations taken from {}",
            report.resumed,
            log.display()
        );
    }
    println!(
        "{:<12} {:>8} {:>10} {:>8} {:>12} {:>10}",
        "", "goal", "collision", "timeout", "unreachable", "time (s)"
    );
    let line = |name: &str, s: &sobot::tune::Stats| {
        println!(
            "{name:<12} {:>8} {:>10} {:>8} {:>12} {:>10.1}",
            pct(s.goal_rate),
            pct(s.collision_rate),
            pct(s.timeout_rate),
            pct(s.unreachable_rate),
            s.mean_time_to_goal_s
        )
    };
    line("train before", &report.start_train.0);
    line("train after", &report.best_train.0);
    if let Some((before, after)) = &report.validation {
        line("valid before", before);
        line("valid after", after);
    }
    for (key, value) in report.best.changed() {
        let was = report.start.get(key).unwrap_or(f64::NAN);
        println!("  {key} = {value} (was {was})");
    }
    eprintln!(
        "wrote {}, {} and {}",
        args.out.display(),
        log.display(),
        chart_path.display()
    );
    Ok(())
}
