//! The navigator's settings, each a declared parameter with its bounds,
//! unit and meaning.

use crate::brain::ParamSpec;
use std::sync::LazyLock;

/// Everything the navigator can be tuned by. [`Default`] gives the
/// parameters' defaults.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NavigatorSettings {
    /// IR hits farther than this count as nothing (m).
    pub ir_trust_m: f64,
    /// Sonar echoes within this count as evidence; farther ones, as
    /// nothing out to here (m).
    pub sonar_trust_m: f64,
    /// The IR noise expected before any is measured, as a fraction of a
    /// sensor's reading span.
    pub ir_noise_sd: f64,
    /// Whether a fault monitor watches the sensors and encoders (1) or not (0).
    pub fault_monitor: f64,
    /// A map cell's side (m).
    pub cell_m: f64,
    /// The map window's side, in cells.
    pub window_cells: f64,
    /// The planning radius is the body's circumscribed radius plus this (m).
    pub margin_m: f64,
    /// Cells this far beyond the planning radius cost more (m).
    pub soft_band_m: f64,
    /// The extra cost, in steps, of a cell at the planning radius.
    pub soft_weight: f64,
    /// Straightened routes keep the planning radius plus this where they can (m).
    pub prefer_clearance_m: f64,
    /// The extra cost, in steps, of a cell in a squeeze.
    pub tight_penalty: f64,
    /// The squeeze radius is the body's half width plus this (m).
    pub squeeze_margin_m: f64,
    /// The tight radius is the circumscribed radius less half a cell
    /// diagonal less this (m).
    pub tight_tolerance_m: f64,
    /// Replan when this far from the segment being driven (m).
    pub off_route_m: f64,
    /// Turn rate per radian of heading error (1/s).
    pub kp: f64,
    /// Heading errors beyond this turn on the spot (rad).
    pub turn_in_place_rad: f64,
    /// Heading errors below this drive at full speed (rad).
    pub full_speed_rad: f64,
    /// A waypoint counts as reached this close (m).
    pub waypoint_radius_m: f64,
    /// Top speed in a tight passage, as a fraction of the top speed.
    pub squeeze_speed_fraction: f64,
    /// Held by the guard this long with no way forward, the robot marks
    /// the way ahead blocked (s).
    pub stuck_s: f64,
    /// The radius of what it marks blocked (m).
    pub block_radius_m: f64,
    /// The goal counts as reached this close (m).
    pub goal_radius_m: f64,
    /// Top speed as a fraction of the robot's.
    pub speed_fraction: f64,
    /// Top turn rate as a fraction of the robot's.
    pub turn_rate_fraction: f64,
    /// The clearance guard's stop distance (m).
    pub guard_stop_m: f64,
    /// How far ahead the guard looks (s).
    pub guard_horizon_s: f64,
    /// The navigator's commands keep the body this far from the obstacle
    /// points its map remembers (m).
    pub map_stop_m: f64,
    /// Driving budget before anything is seen (m).
    pub budget_base_m: f64,
    /// Driving budget per square metre seen (m/m²).
    pub budget_per_m2: f64,
    /// The largest driving budget (m).
    pub budget_cap_m: f64,
    /// Seconds without progress before giving up.
    pub stall_s: f64,
    /// How many times the navigator, left with routes only through places
    /// it got stuck, forgets those places and tries again.
    pub retries: f64,
    /// The extra cost, in steps, of a cell of the greatest sonar evidence.
    pub echo_weight: f64,
    /// Beams that must cross an obstacle point with no hit before it is
    /// forgotten (0: never).
    pub forget_misses: f64,
    /// How many times one map cell's obstacle may be forgotten.
    pub forget_limit: f64,
    /// A beam that read nothing crosses the points this near its sensor (m).
    pub forget_empty_m: f64,
}

/// One parameter: its declaration and the setting it stands for.
struct Param {
    spec: ParamSpec,
    field: fn(&mut NavigatorSettings) -> &mut f64,
}

#[allow(clippy::too_many_arguments)]
const fn spec(
    key: &'static str,
    default: f64,
    min: f64,
    max: f64,
    unit: &'static str,
    tunable: bool,
    doc: &'static str,
) -> ParamSpec {
    let spec = ParamSpec::new(key, default, min, max, unit, doc);
    if tunable {
        spec
    } else {
        spec.fixed()
    }
}

const PARAMS: &[Param] = &[
    Param {
        spec: spec("map.cell_m", 0.025, 0.01, 0.1, "m", false, "A map cell's side: finer resolves narrower passages, coarser plans faster."),
        field: |s| &mut s.cell_m,
    },
    Param {
        spec: spec("map.window_cells", 512.0, 64.0, 2048.0, "cells", false, "The map window's side in cells (about 19 bytes a cell); the window follows the robot and forgets what falls off."),
        field: |s| &mut s.window_cells,
    },
    Param {
        spec: spec("plan.margin_m", 0.02, 0.0, 0.08, "m", true, "Routes keep the robot's centre the body's circumscribed radius plus this from every mapped obstacle point (the planning radius)."),
        field: |s| &mut s.margin_m,
    },
    Param {
        spec: spec("plan.soft_band_m", 0.06, 0.0, 0.09, "m", true, "Cells within this band beyond the planning radius cost more the nearer they are, so routes keep off obstacles where there is room."),
        field: |s| &mut s.soft_band_m,
    },
    Param {
        spec: spec("plan.soft_weight", 2.0, 0.0, 20.0, "1", true, "The extra cost, as a multiple of the step, of a cell at the planning radius; it falls quadratically to 0 across the soft band."),
        field: |s| &mut s.soft_weight,
    },
    Param {
        spec: spec("plan.prefer_clearance_m", 0.03, 0.0, 0.09, "m", true, "Straightening a route keeps it the planning radius plus this from mapped obstacles, or as clear as the grid route was where that was less."),
        field: |s| &mut s.prefer_clearance_m,
    },
    Param {
        spec: spec("plan.tight_penalty", 12.0, 0.0, 50.0, "1", true, "The extra cost, in steps, of a cell in a squeeze (a passage narrower than the planning radius allows), rising to twice that at the squeeze radius: a short squeeze is taken rather than a long detour."),
        field: |s| &mut s.tight_penalty,
    },
    Param {
        spec: spec("plan.squeeze_margin_m", 0.006, 0.0, 0.05, "m", true, "No route goes where the robot's centre would be nearer an obstacle point than the body's half width plus this (the squeeze radius): the narrowest passage it drives through, lined up and slowly."),
        field: |s| &mut s.squeeze_margin_m,
    },
    Param {
        spec: spec("plan.tight_tolerance_m", 0.004, 0.0, 0.02, "m", false, "The tight radius, below which no route goes, is the circumscribed radius less half a cell diagonal less this (the sensors' decoding error); the goal is unreachable only when no route keeps even that on what the sensors saw."),
        field: |s| &mut s.tight_tolerance_m,
    },
    Param {
        spec: spec("plan.off_route_m", 0.08, 0.02, 0.5, "m", true, "Replan when the robot is this far from the segment it drives along."),
        field: |s| &mut s.off_route_m,
    },
    Param {
        spec: spec("plan.block_radius_m", 0.05, 0.01, 0.3, "m", true, "The radius of the disc, just ahead of a stuck robot, that it marks blocked."),
        field: |s| &mut s.block_radius_m,
    },
    Param {
        spec: spec("follow.kp", 4.0, 0.5, 20.0, "1/s", true, "The follower's turn rate per radian of heading error to the next waypoint."),
        field: |s| &mut s.kp,
    },
    Param {
        spec: spec("follow.turn_in_place_rad", 0.6, 0.1, 3.1, "rad", true, "Heading errors beyond this turn on the spot; below it the speed rises smoothly to full at zero error."),
        field: |s| &mut s.turn_in_place_rad,
    },
    Param {
        spec: spec("follow.full_speed_rad", FULL_SPEED_RAD, 0.0, 3.1, "rad", true, "Heading errors below this drive at full speed; from here the speed falls smoothly to zero at `follow.turn_in_place_rad` (0, the default: it falls from zero error on). Measured on seeds 0..1000: 0.3 with `follow.kp` 6 drives the Khepera IV 4.5% faster, but driving on at full speed while a turn's tail is taken out cuts unseen corners: neighbouring settings collide on 1 to 4 maps, and 7 under realistic noise."),
        field: |s| &mut s.full_speed_rad,
    },
    Param {
        spec: spec("follow.waypoint_radius_m", 0.02, 0.005, 0.2, "m", true, "A waypoint counts as reached this close (or once passed)."),
        field: |s| &mut s.waypoint_radius_m,
    },
    Param {
        spec: spec("follow.squeeze_speed_fraction", 0.4, 0.05, 1.0, "1", true, "In a passage narrower than the planning radius allows, the top speed is this fraction of the top speed, and the robot lines up more closely before driving on."),
        field: |s| &mut s.squeeze_speed_fraction,
    },
    Param {
        spec: spec("follow.stuck_s", 0.5, 0.05, 10.0, "s", true, "Held back by the clearance guard this long with no command that makes progress, the robot marks the way ahead blocked and plans round it."),
        field: |s| &mut s.stuck_s,
    },
    Param {
        spec: spec("goal.radius_m", 0.05, 0.01, 0.5, "m", false, "The goal counts as reached when the estimated position is this close."),
        field: |s| &mut s.goal_radius_m,
    },
    Param {
        spec: spec("limits.speed_fraction", 1.0, 0.05, 1.0, "1", true, "The top forward speed, as a fraction of the robot's (0.3148 m/s for the Khepera III)."),
        field: |s| &mut s.speed_fraction,
    },
    Param {
        spec: spec("limits.turn_rate_fraction", 1.0, 0.05, 1.0, "1", true, "The top turn rate, as a fraction of the robot's (2.2763 rad/s for the Khepera III)."),
        field: |s| &mut s.turn_rate_fraction,
    },
    Param {
        spec: spec("guard.stop_m", 0.004, 0.0, 0.05, "m", true, "The clearance guard never lets a command bring the body nearer than this to a point a sensor reads."),
        field: |s| &mut s.guard_stop_m,
    },
    Param {
        spec: spec("guard.horizon_s", 0.25, 0.05, 2.0, "s", true, "The guard keeps the clearance over this much of the commanded motion above its stop distance: the robot slows as the clearance ahead shrinks."),
        field: |s| &mut s.guard_horizon_s,
    },
    Param {
        spec: spec("guard.map_stop_m", 0.002, 0.0, 0.05, "m", true, "The navigator's own commands keep the body this far, over the guard's horizon, from the obstacle points its map remembers (which the sensors may no longer see), by a bound that errs low by up to half a cell diagonal."),
        field: |s| &mut s.map_stop_m,
    },
    Param {
        spec: spec("termination.budget_base_m", 20.0, 1.0, 1e4, "m", false, "The driving budget before anything is seen; the navigator gives up when it has driven its budget."),
        field: |s| &mut s.budget_base_m,
    },
    Param {
        spec: spec("termination.budget_per_m2", 4.0, 0.0, 1000.0, "m/m²", false, "The driving budget grows by this for every square metre the sensors have seen."),
        field: |s| &mut s.budget_per_m2,
    },
    Param {
        spec: spec("termination.budget_cap_m", 1000.0, 1.0, 1e6, "m", false, "The driving budget never exceeds this."),
        field: |s| &mut s.budget_cap_m,
    },
    Param {
        spec: spec("termination.stall_s", 30.0, 1.0, 1e5, "s", false, "The navigator gives up after this long without progress (no new closest approach to the goal, no new cell seen or obstacle mapped)."),
        field: |s| &mut s.stall_s,
    },
    Param {
        spec: spec("termination.retries", 1.0, 0.0, 10.0, "times", false, "How many times the navigator, finding routes left only through places it got stuck (marked blocked), forgets those places and tries them again before it gives up; each try ends as any run does (see the termination argument). Under noise a robot gets stuck where it need not: measured in docs/noise.md."),
        field: |s| &mut s.retries,
    },
    Param {
        spec: spec("sense.ir_trust_m", 0.2, 0.03, 1.0, "m", true, "An infrared reading farther than this counts as nothing (0.2 m, the default, is the Khepera III's whole range); a shorter trust ignores the faint far readings, where noise matters most."),
        field: |s| &mut s.ir_trust_m,
    },
    Param {
        spec: spec("sense.sonar_trust_m", SONAR_TRUST_M, 0.0, 2.0, "m", true, "A sonar echo within this raises the evidence that something lies on its arc (the cone's width at its range) and lowers it in the cone before; an echo farther than this, or none, lowers it in the cone out to here. The evidence is a soft cost (`sonar.echo_weight`), never an obstacle: a ranger reports the nearest object anywhere in its cone, so the farther the echo, the wider the arc it may lie on. 0 ignores the sonar; a robot without rangers is not affected."),
        field: |s| &mut s.sonar_trust_m,
    },
    Param {
        spec: spec("sense.ir_noise_sd", 1.0 / 60.0, 0.0, 0.2, "1", true, "The noise on an IR reading expected before any is measured, as a fraction of the sensor's reading span (1/60, the realistic noise profile's); the navigator learns each sensor's floor and the noise online from then on, and a reading is an obstacle only well above the floor or above it on two steps running (see docs/noise.md)."),
        field: |s| &mut s.ir_noise_sd,
    },
    Param {
        spec: spec("monitor.enabled", 1.0, 0.0, 1.0, "1", false, "1: a fault monitor watches the sensors and encoders and stops the robot with outcome `fault` when one fails (a sensor dead or stuck, an encoder that stops counting); 0: none."),
        field: |s| &mut s.fault_monitor,
    },
    Param {
        spec: spec("sonar.echo_weight", ECHO_WEIGHT, 0.0, 50.0, "1", true, "The extra cost, in steps, of a map cell of the greatest sonar evidence (many echoes' arcs crossed it, no cone did); it scales with the evidence. A soft cost: a route goes round what the sonar heard where it can, and through it where it must, and the verdict that the goal is out of reach never counts it. 0 ignores the echoes; a robot without rangers is not affected."),
        field: |s| &mut s.echo_weight,
    },
    Param {
        spec: spec("forget.misses", 0.0, 0.0, 20.0, "beams", true, "0 (the default): obstacle points are never forgotten. N > 0: an obstacle point is forgotten once this many beams (traced at least half a cell or a tenth of a radian apart) have passed within 12 mm of it and on beyond it with no hit in its cell in between; a hit there starts the count again. With drifting odometry, points seen long ago no longer lie where the robot now believes the walls are, and would otherwise close real gaps; 3 is what docs/noise.md measures (off by default: at noise scale 2 it let the robot into tighter spots and cost collisions)."),
        field: |s| &mut s.forget_misses,
    },
    Param {
        spec: spec("forget.limit", 3.0, 1.0, 20.0, "times", false, "How many times one map cell's obstacle may be forgotten; after that it stays (so that every run ends: see the termination argument)."),
        field: |s| &mut s.forget_limit,
    },
    Param {
        spec: spec("forget.empty_m", 0.1, 0.0, 1.0, "m", true, "A beam that read nothing counts as crossing the points this near its sensor (beyond it, a faint real reading may have drowned in the noise); a beam that hit something crosses those it passed 1.5 cm or more before the hit."),
        field: |s| &mut s.forget_empty_m,
    },
];

/// The default of `follow.full_speed_rad` (rad).
const FULL_SPEED_RAD: f64 = 0.0;

/// The default of `sonar.echo_weight`.
const ECHO_WEIGHT: f64 = 4.0;

/// The default of `sense.sonar_trust_m` (m).
const SONAR_TRUST_M: f64 = 1.5;

/// Every parameter's declaration, in order.
pub(crate) static SPECS: LazyLock<Vec<ParamSpec>> =
    LazyLock::new(|| PARAMS.iter().map(|p| p.spec).collect());

impl NavigatorSettings {
    /// The settings for these parameter values (one per
    /// [`Navigator`](super::Navigator)'s parameters, in order; missing
    /// ones keep their defaults).
    pub fn from_values(values: &[f64]) -> Self {
        let mut settings = Self::zeroed();
        for (i, param) in PARAMS.iter().enumerate() {
            *(param.field)(&mut settings) = values.get(i).copied().unwrap_or(param.spec.default);
        }
        settings
    }

    fn zeroed() -> Self {
        NavigatorSettings {
            ir_trust_m: 0.0,
            sonar_trust_m: 0.0,
            ir_noise_sd: 0.0,
            fault_monitor: 0.0,
            cell_m: 0.0,
            window_cells: 0.0,
            margin_m: 0.0,
            soft_band_m: 0.0,
            soft_weight: 0.0,
            prefer_clearance_m: 0.0,
            tight_penalty: 0.0,
            squeeze_margin_m: 0.0,
            tight_tolerance_m: 0.0,
            off_route_m: 0.0,
            kp: 0.0,
            turn_in_place_rad: 0.0,
            full_speed_rad: 0.0,
            waypoint_radius_m: 0.0,
            squeeze_speed_fraction: 0.0,
            stuck_s: 0.0,
            block_radius_m: 0.0,
            goal_radius_m: 0.0,
            speed_fraction: 0.0,
            turn_rate_fraction: 0.0,
            guard_stop_m: 0.0,
            guard_horizon_s: 0.0,
            map_stop_m: 0.0,
            budget_base_m: 0.0,
            budget_per_m2: 0.0,
            budget_cap_m: 0.0,
            stall_s: 0.0,
            retries: 0.0,
            echo_weight: 0.0,
            forget_misses: 0.0,
            forget_limit: 0.0,
            forget_empty_m: 0.0,
        }
    }
}

impl Default for NavigatorSettings {
    fn default() -> Self {
        Self::from_values(&[])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_parameter_has_its_default_within_bounds_and_its_own_setting() {
        let defaults = NavigatorSettings::default();
        for (i, p) in SPECS.iter().enumerate() {
            assert!(p.min <= p.default && p.default <= p.max, "{}", p.key);
            let mut values: Vec<f64> = SPECS.iter().map(|p| p.default).collect();
            values[i] = (p.min + p.max) / 2.0;
            if values[i] == p.default {
                values[i] = p.min;
            }
            assert_ne!(
                NavigatorSettings::from_values(&values),
                defaults,
                "{}",
                p.key
            );
        }
        let keys: std::collections::HashSet<_> = SPECS.iter().map(|p| p.key).collect();
        assert_eq!(keys.len(), SPECS.len(), "keys are unique");
    }

    #[test]
    fn each_table_is_one_run_of_keys_so_a_brain_file_lists_it_once() {
        let tables: Vec<&str> = SPECS
            .iter()
            .map(|p| p.key.split('.').next().unwrap())
            .collect();
        let mut seen = Vec::new();
        for (i, t) in tables.iter().enumerate() {
            if i == 0 || tables[i - 1] != *t {
                assert!(!seen.contains(t), "`{t}` comes back after another table");
                seen.push(*t);
            }
        }
    }
}
