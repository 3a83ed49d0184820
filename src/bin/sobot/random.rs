//! `sobot random`: random maps from the reference generator.

use crate::common::prepare_output_dir;
use anyhow::{bail, Context, Result};
use clap::Args;
use sobot::map::{random_map, Map, RandomMapSpec};
use sobot::robot_file::RobotChoice;
use std::path::{Path, PathBuf};

#[derive(Args)]
pub(crate) struct RandomArgs {
    /// The seed (the first seed with --count).
    #[arg(long)]
    pub(crate) seed: u64,
    /// How many maps, for seeds N..N+K; then --out is a directory.
    #[arg(long, value_name = "K")]
    pub(crate) count: Option<u64>,
    /// The map file to write (default: standard output), or the directory with --count.
    #[arg(long, value_name = "PATH")]
    pub(crate) out: Option<PathBuf>,
    /// Draw the maps around this robot's body, as `batch --robot` does, and
    /// name it in each map: `khepera-iii` (the default), `khepera-iv` or a
    /// robot file (written into the map as an absolute path).
    #[arg(long, value_name = "NAME|FILE")]
    pub(crate) robot: Option<String>,
}

pub(crate) fn random(args: &RandomArgs) -> Result<()> {
    let choice = match args.robot.as_deref() {
        Some(name) => Some(named_robot(name)?),
        None => None,
    };
    let robot = match &choice {
        Some(choice) => choice.resolve(Path::new(""))?,
        None => sobot::hal::RobotDescription::khepera_iii(),
    };
    let spec = RandomMapSpec::default();
    let draw = |seed: u64| -> Map {
        let mut map = random_map(seed, &spec, &robot);
        map.robot = choice.clone();
        map
    };
    match args.count {
        None => {
            let map = draw(args.seed);
            match &args.out {
                Some(path) => {
                    if let Some(parent) = path.parent().filter(|p| !p.as_os_str().is_empty()) {
                        std::fs::create_dir_all(parent)
                            .with_context(|| format!("{}: cannot create", parent.display()))?;
                    }
                    map.save(path)?
                }
                None => print!("{}", map.to_toml()),
            }
        }
        Some(count) => {
            let Some(dir) = &args.out else {
                bail!("--count needs --out DIR");
            };
            prepare_output_dir(dir)?;
            let end = args
                .seed
                .checked_add(count)
                .context("--seed + --count overflows")?;
            for seed in args.seed..end {
                let map = draw(seed);
                map.save(dir.join(format!("{}.toml", map.display_name())))?;
            }
            eprintln!("wrote {count} maps into {}", dir.display());
        }
    }
    Ok(())
}

/// `--robot`'s robot as the maps will name it: a robot file by its
/// absolute path, so the maps find it wherever they are written.
fn named_robot(name: &str) -> Result<RobotChoice> {
    let choice = RobotChoice::parse(name).map_err(|e| anyhow::anyhow!("--robot: {e}"))?;
    Ok(match choice {
        RobotChoice::File(path) => RobotChoice::File(
            std::fs::canonicalize(&path)
                .with_context(|| format!("--robot: {}: cannot read", path.display()))?,
        ),
        built_in => built_in,
    })
}
