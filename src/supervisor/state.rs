//! The supervisor's hybrid automaton: which controller runs, and when it changes.

use core::fmt;

/// The supervisor's state: which controller is active.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum State {
    /// Heading straight for the goal.
    GoToGoal,
    /// Too close to something: backing off.
    AvoidObstacles,
    /// Following a wall, sliding left (the wall on the right).
    SlideLeft,
    /// Following a wall, sliding right (the wall on the left).
    SlideRight,
    /// At the goal: the run is over.
    AtGoal,
}

impl State {
    /// Every state, in a fixed order (for legends and tables).
    pub const ALL: [State; 5] = [
        State::GoToGoal,
        State::AvoidObstacles,
        State::SlideLeft,
        State::SlideRight,
        State::AtGoal,
    ];

    /// The reference's name for the state, e.g. `GO_TO_GOAL`.
    pub fn name(self) -> &'static str {
        match self {
            State::GoToGoal => "GO_TO_GOAL",
            State::AvoidObstacles => "AVOID_OBSTACLES",
            State::SlideLeft => "SLIDE_LEFT",
            State::SlideRight => "SLIDE_RIGHT",
            State::AtGoal => "AT_GOAL",
        }
    }
}

impl fmt::Display for State {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// What the state machine looks at, evaluated on the estimated pose and
/// this loop's sensor distances.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Conditions {
    /// Within the goal radius.
    pub at_goal: bool,
    /// A forward sensor sees something closer than the danger distance.
    pub danger: bool,
    /// A forward sensor sees something closer than the obstacle distance.
    pub at_obstacle: bool,
    /// Closer to the goal than the best distance recorded on entering a slide, by a margin.
    pub progress_made: bool,
    /// Sliding left would lead between the obstacle and the goal.
    pub slide_left: bool,
    /// Sliding right would lead between the obstacle and the goal.
    pub slide_right: bool,
    /// The loop breaker's call: the robot has slid too far without
    /// progress, so a slide may end without it (never set when the loop
    /// breaker is off).
    pub slid_too_far: bool,
    /// The wedge escape's call: the robot has backed off too often without
    /// progress, so leaving avoid-obstacles should slide even when neither
    /// side leads to the goal (never set when the wedge escape is off).
    pub backed_off_too_often: bool,
    /// Of the two slides, the left one heads nearer the goal's direction.
    pub left_nearer_goal: bool,
}

/// The transition table: the state after `state` given `c`. The first
/// condition that holds wins, in the reference's order.
pub fn next_state(state: State, c: &Conditions) -> State {
    use State::*;
    let slide = |stay: State, neither: State| match (c.slide_left, c.slide_right) {
        (true, false) => SlideLeft,
        (false, true) => SlideRight,
        (false, false) => neither,
        // Both directions look as good: keep what we are doing.
        (true, true) => stay,
    };
    match state {
        // The goal is terminal.
        AtGoal => AtGoal,
        // Every other state ends at the goal first.
        _ if c.at_goal => AtGoal,
        // Too close: back off, from wherever we are...
        GoToGoal | SlideLeft | SlideRight if c.danger => AvoidObstacles,
        // ...near an obstacle, pick the side to slide on (or go on if unclear).
        GoToGoal if c.at_obstacle => slide(GoToGoal, GoToGoal),
        GoToGoal => GoToGoal,
        // Out of danger: slide on the better side, or head for the goal if neither.
        // The wedge escape (not in the reference): out of a wedge along a wall.
        AvoidObstacles if !c.danger && c.backed_off_too_often => {
            let nearer = if c.left_nearer_goal {
                SlideLeft
            } else {
                SlideRight
            };
            slide(AvoidObstacles, nearer)
        }
        AvoidObstacles if !c.danger => slide(AvoidObstacles, GoToGoal),
        AvoidObstacles => AvoidObstacles,
        // Sliding: leave once closer to the goal and the slide no longer leads to it.
        SlideLeft if c.progress_made && !c.slide_left => GoToGoal,
        // The loop breaker (not in the reference): after sliding too far,
        // back to the goal as soon as the slide no longer leads to it.
        SlideLeft if c.slid_too_far && !c.slide_left => GoToGoal,
        SlideLeft => SlideLeft,
        SlideRight if c.progress_made && !c.slide_right => GoToGoal,
        SlideRight if c.slid_too_far && !c.slide_right => GoToGoal,
        SlideRight => SlideRight,
    }
}

#[cfg(test)]
mod tests {
    use super::State::*;
    use super::*;

    fn c(f: impl FnOnce(&mut Conditions)) -> Conditions {
        let mut c = Conditions::default();
        f(&mut c);
        c
    }

    #[test]
    fn the_goal_wins_over_everything() {
        for s in State::ALL {
            let all = c(|c| {
                c.at_goal = true;
                c.danger = true;
                c.at_obstacle = true;
            });
            assert_eq!(next_state(s, &all), AtGoal);
        }
    }

    #[test]
    fn regression_goal_reached_in_slide_right_is_goal() {
        // The reference crashes here (a misspelt method name); sobot ends at the goal.
        let mut at_goal = c(|c| c.at_goal = true);
        assert_eq!(next_state(SlideRight, &at_goal), AtGoal);
        at_goal.slide_right = true;
        assert_eq!(next_state(SlideRight, &at_goal), AtGoal);
    }

    #[test]
    fn go_to_goal_transitions() {
        assert_eq!(
            next_state(GoToGoal, &c(|c| c.danger = true)),
            AvoidObstacles
        );
        let near = |sl, sr| {
            c(|c| {
                c.at_obstacle = true;
                c.slide_left = sl;
                c.slide_right = sr;
            })
        };
        assert_eq!(next_state(GoToGoal, &near(true, false)), SlideLeft);
        assert_eq!(next_state(GoToGoal, &near(false, true)), SlideRight);
        assert_eq!(next_state(GoToGoal, &near(true, true)), GoToGoal);
        assert_eq!(next_state(GoToGoal, &near(false, false)), GoToGoal);
        assert_eq!(next_state(GoToGoal, &c(|c| c.slide_left = true)), GoToGoal);
    }

    #[test]
    fn avoid_obstacles_transitions() {
        assert_eq!(
            next_state(
                AvoidObstacles,
                &c(|c| {
                    c.danger = true;
                    c.slide_left = true;
                })
            ),
            AvoidObstacles
        );
        assert_eq!(
            next_state(AvoidObstacles, &c(|c| c.slide_left = true)),
            SlideLeft
        );
        assert_eq!(
            next_state(AvoidObstacles, &c(|c| c.slide_right = true)),
            SlideRight
        );
        assert_eq!(next_state(AvoidObstacles, &c(|_| {})), GoToGoal);
        assert_eq!(
            next_state(
                AvoidObstacles,
                &c(|c| {
                    c.slide_left = true;
                    c.slide_right = true;
                })
            ),
            AvoidObstacles
        );
    }

    #[test]
    fn slide_transitions() {
        assert_eq!(
            next_state(SlideLeft, &c(|c| c.danger = true)),
            AvoidObstacles
        );
        assert_eq!(
            next_state(SlideLeft, &c(|c| c.progress_made = true)),
            GoToGoal
        );
        assert_eq!(
            next_state(
                SlideLeft,
                &c(|c| {
                    c.progress_made = true;
                    c.slide_left = true;
                })
            ),
            SlideLeft
        );
        assert_eq!(
            next_state(SlideLeft, &c(|c| c.slide_right = true)),
            SlideLeft
        );
        assert_eq!(
            next_state(SlideRight, &c(|c| c.progress_made = true)),
            GoToGoal
        );
        assert_eq!(
            next_state(
                SlideRight,
                &c(|c| {
                    c.progress_made = true;
                    c.slide_right = true;
                })
            ),
            SlideRight
        );
    }

    #[test]
    fn sliding_too_far_ends_a_slide_that_no_longer_leads_to_the_goal_without_progress() {
        let too_far = |f: fn(&mut Conditions)| {
            c(|c| {
                c.slid_too_far = true;
                f(c)
            })
        };
        // Without the loop breaker a slide waits for progress (above).
        assert_eq!(next_state(SlideLeft, &too_far(|_| {})), GoToGoal);
        assert_eq!(next_state(SlideRight, &too_far(|_| {})), GoToGoal);
        // A slide that still leads to the goal goes on.
        assert_eq!(
            next_state(SlideLeft, &too_far(|c| c.slide_left = true)),
            SlideLeft
        );
        assert_eq!(
            next_state(SlideRight, &too_far(|c| c.slide_right = true)),
            SlideRight
        );
        // Danger still comes first.
        assert_eq!(
            next_state(SlideLeft, &too_far(|c| c.danger = true)),
            AvoidObstacles
        );
        // The other states do not look at it.
        assert_eq!(next_state(GoToGoal, &too_far(|_| {})), GoToGoal);
        assert_eq!(next_state(AvoidObstacles, &too_far(|_| {})), GoToGoal);
    }

    #[test]
    fn backed_off_too_often_leaves_avoidance_along_the_side_nearer_the_goal() {
        let stuck = |left_nearer: bool| {
            c(|c| {
                c.backed_off_too_often = true;
                c.left_nearer_goal = left_nearer;
            })
        };
        // The reference would head for the goal, back into the wedge.
        assert_eq!(next_state(AvoidObstacles, &stuck(true)), SlideLeft);
        assert_eq!(next_state(AvoidObstacles, &stuck(false)), SlideRight);
        // A side that leads to the goal still wins; both keep avoiding.
        let mut right_leads = stuck(true);
        right_leads.slide_right = true;
        assert_eq!(next_state(AvoidObstacles, &right_leads), SlideRight);
        let mut both = stuck(false);
        (both.slide_left, both.slide_right) = (true, true);
        assert_eq!(next_state(AvoidObstacles, &both), AvoidObstacles);
        // Not while in danger, and only avoidance looks at it.
        let mut danger = stuck(true);
        danger.danger = true;
        assert_eq!(next_state(AvoidObstacles, &danger), AvoidObstacles);
        assert_eq!(next_state(GoToGoal, &stuck(true)), GoToGoal);
    }
}
