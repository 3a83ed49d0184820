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
        AvoidObstacles if !c.danger => slide(AvoidObstacles, GoToGoal),
        AvoidObstacles => AvoidObstacles,
        // Sliding: leave once closer to the goal and the slide no longer leads to it.
        SlideLeft if c.progress_made && !c.slide_left => GoToGoal,
        SlideLeft => SlideLeft,
        SlideRight if c.progress_made && !c.slide_right => GoToGoal,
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
}
