//! `sobot tune`: fit a brain's parameters to a set of training maps with
//! CMA-ES, and report the result on validation maps the search never saw.
//!
//! The search runs over the chosen parameters scaled to their declared
//! bounds (each to `[0, 1]`; a candidate outside is clamped), starting at
//! the starting brain's values with a first step of a fraction of every
//! range ([`TuneOptions::step`], 0.2 by default). Each
//! candidate is the batch of the training maps on every core; its score is
//! the [`Objective`]'s. The search is sequential and seeded, and a
//! candidate's results do not depend on the thread count, so the same
//! seed and options give the same tuned brain on any machine.
//!
//! Every evaluation is appended to a log (`tune.csv`) as it finishes. A
//! search resumed from its log replays the same candidates in the same
//! order and takes the logged scores instead of simulating them again, so
//! a killed search resumes to the same bytes.
//!
//! The optimiser is the `cmaes` crate's (CMA-ES, the usual choice for a
//! few to a few dozen continuous parameters with a noisy-looking,
//! derivative-free objective).

mod evaluate;
mod log;
mod objective;

pub use evaluate::evaluate;
pub use log::{header as log_header, read_log, Evaluation};
pub use objective::{Objective, Stats};

use crate::brain::BrainConfig;
use crate::hal::RobotDescription;
use crate::map::Map;
use crate::sim::{RunOptions, SimError};
use std::io::Write;
use std::path::{Path, PathBuf};

/// How to search.
#[derive(Debug, Clone)]
pub struct TuneOptions {
    /// The brain to start from (its kind and values; the untuned
    /// parameters keep these values).
    pub start: BrainConfig,
    /// The dotted keys to tune; empty for every parameter the kind declares tunable.
    pub keys: Vec<String>,
    /// How many candidates the search may evaluate.
    pub budget: usize,
    /// The search's seed.
    pub seed: u64,
    /// The search's first step, as a fraction of every parameter's range
    /// (CMA-ES's initial sigma on the scaled parameters; 0.2 by default):
    /// smaller looks closer round the starting brain.
    pub step: f64,
    /// Candidates per generation (0 for CMA-ES's usual `4 + ⌊3 ln n⌋` for
    /// `n` parameters): more sees through the maps' noise better, in fewer
    /// generations.
    pub population: usize,
    /// What to maximise.
    pub objective: Objective,
    /// Step and time limit of every run.
    pub run: RunOptions,
    /// Worker threads (0 = one per core).
    pub threads: usize,
}

/// What a search found.
#[derive(Debug, Clone)]
pub struct TuneReport {
    /// The tuned keys, in the search's order.
    pub keys: Vec<&'static str>,
    /// The starting brain.
    pub start: BrainConfig,
    /// The best brain found (the starting one if nothing beat it).
    pub best: BrainConfig,
    /// The starting brain's training figures and score.
    pub start_train: (Stats, f64),
    /// The best brain's training figures and score.
    pub best_train: (Stats, f64),
    /// Every evaluation, in order.
    pub evaluations: Vec<Evaluation>,
    /// The starting and the best brain on the validation maps (when there are any).
    pub validation: Option<(Stats, Stats)>,
    /// Evaluations taken from the log of an earlier run rather than simulated.
    pub resumed: usize,
}

/// Why a search could not run.
#[derive(Debug, thiserror::Error)]
pub enum TuneError {
    /// A key the brain does not have, or cannot be searched.
    #[error("--params: {0}")]
    Params(String),
    /// The request makes no sense (no maps, no budget).
    #[error("{0}")]
    Usage(String),
    /// A map could not be simulated.
    #[error("{map}: {source}")]
    Sim {
        /// The map.
        map: String,
        /// What went wrong.
        source: SimError,
    },
    /// The log could not be read or written.
    #[error("{0}")]
    Log(String),
    /// The optimiser refused its settings.
    #[error("the optimiser: {0}")]
    Optimiser(String),
}

/// The keys to search: `keys`, or every tunable parameter of the kind.
fn chosen_keys(options: &TuneOptions) -> Result<Vec<&'static str>, TuneError> {
    let params = options.start.kind().params();
    if options.keys.is_empty() {
        let keys: Vec<&'static str> = params.iter().filter(|p| p.tunable).map(|p| p.key).collect();
        if keys.is_empty() {
            return Err(TuneError::Params(format!(
                "{} declares no tunable parameters; name some",
                options.start.kind_name()
            )));
        }
        return Ok(keys);
    }
    let mut out = Vec::new();
    for key in &options.keys {
        let Some(p) = params.iter().find(|p| p.key == key) else {
            return Err(TuneError::Params(format!(
                "{} has no parameter `{key}`{}",
                options.start.kind_name(),
                crate::messages::suggest(key, &params.iter().map(|p| p.key).collect::<Vec<_>>())
            )));
        };
        if p.max <= p.min {
            return Err(TuneError::Params(format!("`{key}` has no range to search")));
        }
        if out.contains(&p.key) {
            return Err(TuneError::Params(format!("`{key}` is named twice")));
        }
        out.push(p.key);
    }
    Ok(out)
}

/// The population CMA-ES uses for `n` parameters (its usual default).
fn default_population(n: usize) -> usize {
    4 + (3.0 * (n as f64).ln()).floor() as usize
}

/// Searches, logging to `log_path` (resuming from it with `resume`), and
/// evaluates the start and the best on `validate`. `progress(done,
/// budget)` is called after each evaluation.
///
/// # Errors
/// [`TuneError`] for bad keys, maps that cannot run, or a log that cannot
/// be read or written.
pub fn tune(
    train: &[(String, Map)],
    validate: &[(String, Map)],
    robot: &RobotDescription,
    options: &TuneOptions,
    log_path: &Path,
    resume: bool,
    progress: &(dyn Fn(usize, usize) + Sync),
) -> Result<TuneReport, TuneError> {
    if train.is_empty() {
        return Err(TuneError::Usage("no training maps".into()));
    }
    if options.budget == 0 {
        return Err(TuneError::Usage("--budget must be at least 1".into()));
    }
    if !(options.step > 0.0 && options.step <= 1.0) {
        return Err(TuneError::Usage(format!(
            "--step: {} is not a fraction of a range (above 0, at most 1)",
            options.step
        )));
    }
    if options.population == 1 {
        return Err(TuneError::Usage(
            "--population: 1 cannot rank candidates; give at least 2 (or 0 for the usual)".into(),
        ));
    }
    let keys = chosen_keys(options)?;
    let specs: Vec<_> = keys
        .iter()
        .map(|k| {
            *options
                .start
                .kind()
                .params()
                .iter()
                .find(|p| p.key == *k)
                .expect("chosen keys are the kind's")
        })
        .collect();
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(options.threads)
        .build()
        .map_err(|e| TuneError::Usage(format!("cannot start worker threads: {e}")))?;
    let max_time = options.run.max_time_s;
    let score_of =
        |brain: &BrainConfig, maps: &[(String, Map)]| -> Result<(Stats, f64), TuneError> {
            let rows = evaluate(maps, robot, brain, options.run, &pool)
                .map_err(|(map, source)| TuneError::Sim { map, source })?;
            let stats = Stats::of(&rows);
            Ok((stats, options.objective.score(&stats, max_time)))
        };
    let with_values = |values: &[f64]| -> BrainConfig {
        let mut b = options.start.clone();
        for (k, &v) in keys.iter().zip(values) {
            b.set(k, v).expect("values are clamped to their bounds");
        }
        b
    };

    let earlier = if resume {
        read_log(log_path, &keys, train.len())?
    } else {
        Vec::new()
    };
    let log_error = |e: std::io::Error| TuneError::Log(format!("{}: {e}", log_path.display()));
    if let Some(parent) = log_path.parent().filter(|p| !p.as_os_str().is_empty()) {
        std::fs::create_dir_all(parent).map_err(log_error)?;
    }
    let mut file = log::start_log(log_path, &keys, &earlier).map_err(log_error)?;

    let start_train = score_of(&options.start, train)?;
    let scaled: Vec<f64> = specs
        .iter()
        .map(|p| {
            let v = options.start.get(p.key).unwrap_or(p.default);
            (v - p.min) / (p.max - p.min)
        })
        .collect();
    let lambda = match options.population {
        0 => default_population(keys.len()),
        n => n,
    };
    let mut evaluations: Vec<Evaluation> = Vec::new();
    let mut failure: Option<TuneError> = None;
    let resumed = earlier.len();
    {
        let objective = |x: &cmaes::DVector<f64>| -> f64 {
            if failure.is_some() || evaluations.len() >= options.budget {
                return f64::NAN;
            }
            let index = evaluations.len();
            let values: Vec<f64> = specs
                .iter()
                .zip(x.iter())
                .map(|(p, &u)| (p.min + u.clamp(0.0, 1.0) * (p.max - p.min)).clamp(p.min, p.max))
                .collect();
            let evaluation = match earlier.get(index) {
                Some(e)
                    if e.values
                        .iter()
                        .map(|v| v.to_bits())
                        .eq(values.iter().map(|v| v.to_bits())) =>
                {
                    e.clone()
                }
                Some(_) => {
                    failure = Some(TuneError::Log(format!(
                        "{}: evaluation {index} is not the one this search asks for: \
                         the log is of another search (other maps, seed or options); \
                         choose another --out or drop --resume",
                        log_path.display()
                    )));
                    return f64::NAN;
                }
                None => {
                    let (stats, score) = match score_of(&with_values(&values), train) {
                        Ok(s) => s,
                        Err(e) => {
                            failure = Some(e);
                            return f64::NAN;
                        }
                    };
                    let e = Evaluation {
                        index,
                        generation: index / lambda,
                        values,
                        score,
                        stats,
                    };
                    if let Err(err) = file
                        .write_all(e.to_line().as_bytes())
                        .and_then(|_| file.flush())
                    {
                        failure = Some(log_error(err));
                        return f64::NAN;
                    }
                    e
                }
            };
            let score = evaluation.score;
            evaluations.push(evaluation);
            progress(evaluations.len(), options.budget);
            score
        };
        let mut search = cmaes::CMAESOptions::new(scaled, options.step)
            .mode(cmaes::Mode::Maximize)
            .population_size(lambda)
            .max_function_evals(options.budget)
            .seed(options.seed)
            .build(objective)
            .map_err(|e| TuneError::Optimiser(format!("{e:?}")))?;
        let _ = search.run();
    }
    if let Some(e) = failure {
        return Err(e);
    }
    let best_eval = evaluations.iter().filter(|e| e.score > start_train.1).fold(
        None::<&Evaluation>,
        |best, e| match best {
            Some(b) if b.score >= e.score => Some(b),
            _ => Some(e),
        },
    );
    let (best, best_train) = match best_eval {
        Some(e) => (with_values(&e.values), (e.stats, e.score)),
        None => (options.start.clone(), start_train),
    };
    let validation = if validate.is_empty() {
        None
    } else {
        Some((
            score_of(&options.start, validate)?.0,
            score_of(&best, validate)?.0,
        ))
    };
    Ok(TuneReport {
        keys,
        start: options.start.clone(),
        best,
        start_train,
        best_train,
        evaluations,
        validation,
        resumed,
    })
}

/// Where the log of a search writing the brain file `out` goes: `tune.csv` beside it.
pub fn log_path(out: &Path) -> PathBuf {
    out.with_file_name("tune.csv")
}

/// The mean and best score of each generation, in order.
pub fn generation_scores(evaluations: &[Evaluation]) -> Vec<(usize, f64, f64)> {
    let mut out: Vec<(usize, f64, f64, usize)> = Vec::new();
    for e in evaluations {
        match out.last_mut() {
            Some(g) if g.0 == e.generation => {
                g.1 += e.score;
                g.2 = g.2.max(e.score);
                g.3 += 1;
            }
            _ => out.push((e.generation, e.score, e.score, 1)),
        }
    }
    out.into_iter()
        .map(|(g, sum, best, n)| (g, sum / n as f64, best))
        .collect()
}

/// The chart of a search: the best and the mean training score of each
/// generation, against the generation.
///
/// # Errors
/// [`crate::chart::ChartError`] when the chart cannot be drawn.
pub fn chart(
    evaluations: &[Evaluation],
    format: crate::chart::ImageFormat,
) -> Result<Vec<u8>, crate::chart::ChartError> {
    use crate::chart::{palette, LineChart, Series};
    let generations = generation_scores(evaluations);
    let mut chart = LineChart::new("sobot tune: training score", "generation", "score");
    chart.x_integer = true;
    let best: Vec<[f64; 2]> = generations.iter().map(|&(g, _, b)| [g as f64, b]).collect();
    let mean: Vec<[f64; 2]> = generations.iter().map(|&(g, m, _)| [g as f64, m]).collect();
    chart.series.push(Series::new(
        "best of generation",
        palette::series_color(0),
        best,
    ));
    let mut mean = Series::new("mean of generation", palette::series_color(0), mean);
    mean.dashed = true;
    chart.series.push(mean);
    chart.render(format)
}
