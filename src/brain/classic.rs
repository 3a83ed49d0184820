//! The classic supervisor of the reference simulator as a [`Brain`], and
//! its kind with every control variable as a parameter.

use super::{
    Annotation, Brain, BrainError, BrainKind, BrainRobot, BrainSetup, Frame, Importance, ParamSpec,
    Shape, StateInfo, Status, StepReport, Style,
};
use crate::controllers::{Side, WallEstimate};
use crate::geometry::Pose;
use crate::supervisor::{State, Supervisor, SupervisorConfig, SupervisorError};
use std::sync::LazyLock;

/// The classic supervisor: go-to-goal, avoid-obstacles and follow-wall
/// (both sides) under the reference's state machine.
#[derive(Debug, Clone, Copy, Default)]
pub struct Classic;

/// The classic brain: the [`Supervisor`] itself.
pub type ClassicBrain = Supervisor;

/// One parameter: its declaration and the setting it stands for.
struct Param {
    spec: ParamSpec,
    field: fn(&mut SupervisorConfig) -> &mut f64,
}

/// Every setting of the classic supervisor, with the reference's values.
const PARAMS: &[Param] = &[
    Param {
        spec: ParamSpec::new("go_to_goal.kp", 5.0, 0.0, 50.0, "1/s", "Go-to-goal's proportional gain: turn rate per radian of heading error."),
        field: |c| &mut c.go_to_goal.kp,
    },
    Param {
        spec: ParamSpec::new("go_to_goal.ki", 0.0, 0.0, 10.0, "1/s²", "Go-to-goal's integral gain.").fixed(),
        field: |c| &mut c.go_to_goal.ki,
    },
    Param {
        spec: ParamSpec::new("go_to_goal.kd", 0.0, 0.0, 10.0, "1", "Go-to-goal's derivative gain.").fixed(),
        field: |c| &mut c.go_to_goal.kd,
    },
    Param {
        spec: ParamSpec::new("go_to_goal.speed_exponent", 0.5, 0.0, 4.0, "1", "Go-to-goal's speed law: v = v_max / (|ω| + 1)^exponent; larger slows down more in turns."),
        field: |c| &mut c.go_to_goal.speed_exponent,
    },
    Param {
        spec: ParamSpec::new("avoid_obstacles.kp", 10.0, 0.0, 50.0, "1/s", "Avoid-obstacles' proportional gain."),
        field: |c| &mut c.avoid_obstacles.kp,
    },
    Param {
        spec: ParamSpec::new("avoid_obstacles.ki", 0.0, 0.0, 10.0, "1/s²", "Avoid-obstacles' integral gain.").fixed(),
        field: |c| &mut c.avoid_obstacles.ki,
    },
    Param {
        spec: ParamSpec::new("avoid_obstacles.kd", 0.0, 0.0, 10.0, "1", "Avoid-obstacles' derivative gain.").fixed(),
        field: |c| &mut c.avoid_obstacles.kd,
    },
    Param {
        spec: ParamSpec::new("avoid_obstacles.speed_exponent", 2.0, 0.0, 4.0, "1", "Avoid-obstacles' speed law exponent."),
        field: |c| &mut c.avoid_obstacles.speed_exponent,
    },
    Param {
        spec: ParamSpec::new("avoid_obstacles.sensor_slope", 0.4, 0.0, 4.0, "1", "Sensor gains: each sensor's obstacle point weighs 1 + slope·|sensor heading|/π, so sideways and rear sensors count more."),
        field: |c| &mut c.avoid_sensor_slope,
    },
    Param {
        spec: ParamSpec::new("follow_wall.kp", 10.0, 0.0, 50.0, "1/s", "Follow-wall's proportional gain."),
        field: |c| &mut c.follow_wall.kp,
    },
    Param {
        spec: ParamSpec::new("follow_wall.ki", 0.0, 0.0, 10.0, "1/s²", "Follow-wall's integral gain.").fixed(),
        field: |c| &mut c.follow_wall.ki,
    },
    Param {
        spec: ParamSpec::new("follow_wall.kd", 0.0, 0.0, 10.0, "1", "Follow-wall's derivative gain.").fixed(),
        field: |c| &mut c.follow_wall.kd,
    },
    Param {
        spec: ParamSpec::new("follow_wall.speed_exponent", 0.7, 0.0, 4.0, "1", "Follow-wall's speed law exponent."),
        field: |c| &mut c.follow_wall.speed_exponent,
    },
    Param {
        spec: ParamSpec::new("follow_wall.distance_m", 0.15, 0.05, 0.5, "m", "The stand-off: how far from the estimated wall the robot's centre should run."),
        field: |c| &mut c.follow_distance_m,
    },
    Param {
        spec: ParamSpec::new("follow_wall.lost_wall_behind_m", 0.2, 0.01, 1.0, "m", "When the side sensors see nothing, a wall is imagined this far behind the robot so it turns to find it again."),
        field: |c| &mut c.lost_wall_behind_m,
    },
    Param {
        // Not tuned by default: a larger radius would only declare arrival sooner.
        spec: ParamSpec::new("state_machine.goal_radius_m", 0.05, 0.01, 0.5, "m", "The goal counts as reached when the estimated position is this close.").fixed(),
        field: |c| &mut c.goal_radius_m,
    },
    Param {
        spec: ParamSpec::new("state_machine.danger_distance_m", 0.04, 0.0, 0.2, "m", "A forward sensor distance below this switches to avoid-obstacles."),
        field: |c| &mut c.danger_distance_m,
    },
    Param {
        spec: ParamSpec::new("state_machine.obstacle_distance_m", 0.15, 0.0, 0.2, "m", "A forward sensor distance below this starts following the wall (the IR range is 0.2 m)."),
        field: |c| &mut c.obstacle_distance_m,
    },
    Param {
        spec: ParamSpec::new("state_machine.progress_epsilon_m", 0.05, 0.0, 1.0, "m", "Following a wall ends once the robot is this much closer to the goal than where it began following."),
        field: |c| &mut c.progress_epsilon_m,
    },
    Param {
        // Not in the article: its supervisor slides round a cluster of obstacles until it is closer to the goal, however long the way.
        spec: ParamSpec::new("state_machine.leave_slide_after_m", 0.0, 0.0, 20.0, "m", "The loop breaker (0 = off, the article's behaviour): after sliding this far without progress, a slide ends for go-to-goal as soon as it no longer leads towards the goal, closer or not."),
        field: |c| &mut c.leave_slide_after_m,
    },
    Param {
        // Not in the article: its supervisor backs out of a wedge and drives straight back in.
        spec: ParamSpec::new("state_machine.wedge_back_offs", 0.0, 0.0, 20.0, "1", "The wedge escape (0 = off, the article's behaviour): after this many back-offs without progress, leave avoid-obstacles along the wall on the side nearer the goal, even when neither side leads to it."),
        field: |c| &mut c.wedge_back_offs,
    },
    Param {
        spec: ParamSpec::new("limits.speed_fraction", 1.0, 0.05, 1.0, "1", "The top forward speed, as a fraction of the robot's (0.3148 m/s for the Khepera III)."),
        field: |c| &mut c.speed_fraction,
    },
    Param {
        spec: ParamSpec::new("limits.turn_rate_fraction", 1.0, 0.05, 1.0, "1", "The top turn rate, as a fraction of the robot's (2.2763 rad/s for the Khepera III)."),
        field: |c| &mut c.turn_rate_fraction,
    },
    Param {
        // Not in the article: its supervisor drives at full speed to within a hair of an obstacle.
        spec: ParamSpec::new("limits.slow_within_m", 0.0, 0.0, 0.2, "m", "The speed cap near obstacles (0 = off, the article's behaviour): nearer than this to what a forward sensor sees, the top forward speed shrinks in proportion to the distance."),
        field: |c| &mut c.slow_within_m,
    },
];

static SPECS: LazyLock<Vec<ParamSpec>> = LazyLock::new(|| PARAMS.iter().map(|p| p.spec).collect());

impl Classic {
    /// The classic's states, with their colours.
    pub fn states() -> &'static [StateInfo] {
        &STATES
    }

    /// The supervisor settings for `robot` with these parameter values (one
    /// per [`BrainKind::params`], in order).
    pub fn config(values: &[f64], robot: &crate::hal::RobotDescription) -> SupervisorConfig {
        let mut config = SupervisorConfig::for_robot(robot);
        for (param, &value) in PARAMS.iter().zip(values) {
            *(param.field)(&mut config) = value;
        }
        config
    }
}

impl BrainKind for Classic {
    fn name(&self) -> &'static str {
        "classic"
    }

    fn description(&self) -> &'static str {
        "The reference's supervisor: go-to-goal, avoid-obstacles and follow-wall under a state machine."
    }

    fn params(&self) -> &'static [ParamSpec] {
        &SPECS
    }

    fn goal_radius_key(&self) -> Option<&'static str> {
        Some("state_machine.goal_radius_m")
    }

    fn build(&self, values: &[f64], setup: &BrainSetup<'_>) -> Box<dyn Brain> {
        let config = Classic::config(values, setup.robot);
        Box::new(Supervisor::with_config(
            setup.robot,
            setup.start,
            setup.goal,
            config,
        ))
    }
}

/// The classic's states with their colours (those of the reference's plots).
static STATES: [StateInfo; 5] = [
    StateInfo {
        name: "GO_TO_GOAL",
        label: "go to goal",
        color: [31, 119, 180],
    },
    StateInfo {
        name: "AVOID_OBSTACLES",
        label: "avoid obstacles",
        color: [214, 39, 40],
    },
    StateInfo {
        name: "SLIDE_LEFT",
        label: "slide left",
        color: [255, 127, 14],
    },
    StateInfo {
        name: "SLIDE_RIGHT",
        label: "slide right",
        color: [148, 103, 189],
    },
    StateInfo {
        name: "AT_GOAL",
        label: "at goal",
        color: [23, 190, 207],
    },
];

fn state_info(state: State) -> &'static StateInfo {
    let i = State::ALL.iter().position(|s| *s == state).unwrap_or(0);
    &STATES[i]
}

impl Brain for Supervisor {
    fn step(&mut self, robot: &mut BrainRobot<'_>, dt_s: f64) -> Result<StepReport, BrainError> {
        match self.control_loop(&mut &mut *robot, dt_s) {
            Ok(report) => Ok(StepReport {
                status: if report.state == State::AtGoal {
                    Status::AtGoal
                } else {
                    Status::Driving
                },
                command: report.wheel_rates_rad_s.map(|_| report.command),
            }),
            Err(SupervisorError::Hardware(e)) => Err(BrainError::Hardware(e)),
            Err(e) => Err(BrainError::Fault(e.to_string())),
        }
    }

    fn state(&self) -> &'static str {
        self.state().name()
    }

    fn states(&self) -> &'static [StateInfo] {
        &STATES
    }

    fn estimated_pose(&self) -> Option<Pose> {
        Some(Supervisor::estimated_pose(self))
    }

    fn annotations(&self, out: &mut Vec<Annotation>) {
        let state = self.state();
        let h = self.headings();
        let heading = |v: nalgebra::Vector2<f64>, s: State, label: &'static str| Annotation {
            frame: Frame::Robot,
            shape: Shape::Heading([v.x, v.y]),
            style: Style {
                color: state_info(s).color,
                width_px: if s == state { 3.6 } else { 2.4 },
                dashed: false,
            },
            importance: if s == state {
                Importance::Primary
            } else {
                Importance::Detail
            },
            label: label.into(),
        };
        let wall = match state {
            State::SlideLeft => Some((Side::Left, h.follow_left)),
            State::SlideRight => Some((Side::Right, h.follow_right)),
            _ => None,
        };
        // The active controller's arrow last, on top.
        let mut arrows = vec![
            (h.avoid_obstacles, State::AvoidObstacles, "avoid-obstacles"),
            (h.go_to_goal, State::GoToGoal, "go-to-goal"),
        ];
        if let Some((_, w)) = &wall {
            arrows.push((w.heading, state, "follow-wall"));
        }
        arrows.sort_by_key(|(_, s, _)| *s == state);
        if state == State::AtGoal {
            arrows.clear();
        }
        if let Some((_, w)) = &wall {
            self.wall_annotations(w, state_info(state).color, out);
        }
        out.extend(arrows.into_iter().map(|(v, s, label)| heading(v, s, label)));
    }
}

impl Supervisor {
    /// The wall as follow-wall estimates it: the line through its two
    /// points, the points, the stand-off line where the robot's centre
    /// should run, and the perpendicular from the robot to the wall.
    fn wall_annotations(&self, w: &WallEstimate, color: [u8; 3], out: &mut Vec<Annotation>) {
        let config = self.config();
        let stand_off = config.follow_distance_m;
        // The wall follow-wall imagines when it sees none.
        let made_up = w.points[0] == nalgebra::Vector2::new(-config.lost_wall_behind_m, 0.0)
            && w.points[1].x == -config.lost_wall_behind_m;
        let along = w.along / w.along.norm();
        if !(along.x.is_finite() && along.y.is_finite()) {
            return;
        }
        let ink = [30, 30, 30];
        let (p1, p2) = (w.points[0], w.points[1]);
        // The wall line, reaching a little beyond both points.
        let reach = 0.06;
        let (a, b) = (p1 - along * reach, p2 + along * reach);
        let seg = |a: nalgebra::Vector2<f64>,
                   b: nalgebra::Vector2<f64>,
                   style: Style,
                   label: String| Annotation {
            frame: Frame::Robot,
            shape: Shape::Segment([a.x, a.y], [b.x, b.y]),
            style,
            importance: Importance::Detail,
            label: label.into(),
        };
        out.push(seg(
            a,
            b,
            Style {
                color,
                width_px: 3.0,
                dashed: false,
            },
            "wall estimate".into(),
        ));
        for p in [p1, p2] {
            out.push(Annotation {
                frame: Frame::Robot,
                shape: Shape::Point([p.x, p.y]),
                style: Style {
                    color,
                    width_px: 4.5,
                    dashed: false,
                },
                importance: Importance::Detail,
                label: "wall estimate".into(),
            });
        }
        let to_wall = w.to_wall;
        let n = to_wall.norm();
        if n > 0.0 && n.is_finite() {
            let towards_robot = -to_wall / n * stand_off;
            out.push(seg(
                a + towards_robot,
                b + towards_robot,
                Style {
                    color: [40, 40, 40],
                    width_px: 1.8,
                    dashed: true,
                },
                format!("stand-off {stand_off:.2} m"),
            ));
        }
        out.push(seg(
            nalgebra::Vector2::zeros(),
            to_wall,
            Style {
                color: ink,
                width_px: 1.2,
                dashed: true,
            },
            if made_up {
                "to wall: none seen".to_string()
            } else {
                format!("to wall {n:.3} m")
            },
        ));
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::hal::RobotDescription;

    #[test]
    fn the_defaults_are_the_reference_settings() {
        let robot = RobotDescription::khepera_iii();
        let defaults: Vec<f64> = Classic.params().iter().map(|p| p.default).collect();
        assert_eq!(
            Classic::config(&defaults, &robot),
            SupervisorConfig::for_robot(&robot)
        );
        for p in Classic.params() {
            assert!(p.min <= p.default && p.default <= p.max, "{}", p.key);
        }
    }

    #[test]
    fn every_parameter_reaches_its_own_setting() {
        let robot = RobotDescription::khepera_iii();
        let defaults: Vec<f64> = Classic.params().iter().map(|p| p.default).collect();
        let reference = Classic::config(&defaults, &robot);
        for (i, p) in Classic.params().iter().enumerate() {
            let mut values = defaults.clone();
            values[i] = if p.default < p.max {
                (p.default + p.max) / 2.0
            } else {
                (p.min + p.default) / 2.0
            };
            assert_ne!(Classic::config(&values, &robot), reference, "{}", p.key);
        }
    }
}
