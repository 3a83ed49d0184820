//! The route to the goal through what has been mapped: A* on the map's
//! cells, 8-connected, unknown cells taken as free, replanned whenever
//! what the robot learns blocks the route it follows.
//!
//! **Why repeated A* with learned heuristics (Adaptive A*).** The map only
//! ever gains obstacles (forgetting one wipes what was learned), so costs only rise; then the cost to the goal
//! found by one search, less what it took to reach a cell, is a lower
//! bound of that cell's cost to the goal in every later search (Koenig &
//! Likhachev's Adaptive A*). Stored per cell and used as the heuristic
//! (never below the octile distance), it makes a replan after a small
//! change expand little more than a band around the old route, which is
//! what D* Lite achieves too, with a plain forward search that is easy to
//! check: each search is an ordinary A*, so it finds a route if there is
//! one (the learned values only order the search), and when it finds
//! none, none exists on the map — the termination argument needs exactly
//! that. Tangent Bug needs a range sensor longer than 0.2 m to see
//! tangents; the IR ring is closer to contact sensing, where a map and a
//! planner remember what the sensors no longer see.
//!
//! **Costs.** A cell costs its step length (100 straight, 141 diagonal)
//! times `1 + penalty`, the penalty growing as the cell's clearance falls
//! from the planning radius plus the soft band to the planning radius;
//! below the *hard* radius a cell is not entered, except by a step that
//! does not bring the robot nearer an obstacle (so a robot that finds
//! itself too close can always plan its way out, and never deeper in).
//! A cell the sonar has heard echoes from costs more again, in proportion
//! to the evidence (`super::sonar`): a soft cost, which never keeps a
//! route out and so never changes whether there is one.

use super::grid::{floor_i64, Grid, BLOCKED};
use std::cmp::Reverse;
use std::collections::BinaryHeap;

/// The cost of a straight step on free ground.
pub(crate) const STRAIGHT: u32 = 100;
/// The cost of a diagonal step on free ground.
pub(crate) const DIAGONAL: u32 = 141;
/// How much more a step inside the hard radius costs (it is only taken
/// to get away from an obstacle).
const ESCAPE_PENALTY: f64 = 10.0;
/// The search node that stands for "beyond the window, then to the goal"
/// when the goal lies outside the window.
const EXIT: u32 = u32::MAX;

/// What each clearance costs to drive through.
#[derive(Debug, Clone)]
pub(crate) struct CostTable {
    /// Cells with a clearance below this (mm) are entered only to get
    /// farther from obstacles.
    pub hard_mm: u8,
    /// `[straight, diagonal]` step costs by clearance (mm); `None` below
    /// `hard_mm`. (An array of 256: indexed by a `u8`, never out of bounds.)
    steps: [Option<[u32; 2]>; 256],
    escape: [u32; 2],
    /// `[straight, diagonal]`: the least any step costs (see
    /// [`Planner::search`]'s neighbour loop).
    least: [u32; 2],
    /// `[straight, diagonal]` extra cost of a cell of the greatest sonar
    /// evidence (255); it scales with the cell's evidence.
    echo: [u32; 2],
}

impl CostTable {
    /// A table for clearances: below `hard_mm` forbidden; from `hard_mm`
    /// to `plan_mm` a flat `soft_weight + tight_penalty` plus up to
    /// `tight_penalty` more towards `hard_mm` (a tight passage: its
    /// middle costs least); from `plan_mm` to `soft_mm` a penalty rising
    /// quadratically to `soft_weight`; beyond, nothing.
    pub fn new(
        hard_mm: u8,
        plan_mm: u8,
        soft_mm: u8,
        soft_weight: f64,
        tight_penalty: f64,
    ) -> Self {
        let penalty = |c: u8| -> Option<f64> {
            if c < hard_mm {
                None
            } else if c < plan_mm {
                let depth = (plan_mm - c) as f64 / (plan_mm - hard_mm).max(1) as f64;
                Some(soft_weight + tight_penalty * (1.0 + depth))
            } else if c < soft_mm {
                let depth = (soft_mm - c) as f64 / (soft_mm - plan_mm).max(1) as f64;
                Some(soft_weight * depth * depth)
            } else {
                Some(0.0)
            }
        };
        let cost = |base: u32, p: f64| (base as f64 * (1.0 + p)).round() as u32;
        let steps: [Option<[u32; 2]>; 256] = core::array::from_fn(|c| {
            penalty(c as u8).map(|p| [cost(STRAIGHT, p), cost(DIAGONAL, p)])
        });
        let escape = [
            cost(STRAIGHT, ESCAPE_PENALTY + soft_weight),
            cost(DIAGONAL, ESCAPE_PENALTY + soft_weight),
        ];
        // (The echo's extra cost only adds to these.)
        let least = |k: usize| {
            steps
                .iter()
                .flatten()
                .map(|c| c[k])
                .fold(escape[k], u32::min)
        };
        CostTable {
            hard_mm,
            steps,
            escape,
            least: [least(0), least(1)],
            echo: [0, 0],
        }
    }

    /// The same table, with a cell of the greatest sonar evidence costing
    /// `weight` steps more (a soft cost: it never keeps a route out).
    pub fn with_echo(mut self, weight: f64) -> Self {
        let extra = |base: u32| (base as f64 * weight.max(0.0)).round() as u32;
        self.echo = [extra(STRAIGHT), extra(DIAGONAL)];
        self
    }
}

/// The octile distance in step costs between cells `dx`, `dy` apart.
#[inline]
fn octile(dx: i64, dy: i64) -> u32 {
    let (a, b) = (dx.unsigned_abs(), dy.unsigned_abs());
    let (long, short) = if a > b { (a, b) } else { (b, a) };
    (STRAIGHT as u64 * long + (DIAGONAL - STRAIGHT) as u64 * short).min(u32::MAX as u64 / 4) as u32
}

/// Neighbour steps: `(dx, dy)`, the first four straight.
const STEPS: [(i64, i64); 8] = [
    (1, 0),
    (-1, 0),
    (0, 1),
    (0, -1),
    (1, 1),
    (-1, 1),
    (1, -1),
    (-1, -1),
];

/// What a search was asked.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Query {
    /// Where the robot is (odometry frame, m).
    pub start: [f64; 2],
    /// The goal (odometry frame, m).
    pub goal: [f64; 2],
    /// The goal counts as reached this close (m).
    pub goal_radius_m: f64,
    /// Whether the search may store what it learns of cells' costs to
    /// the goal (only for searches whose costs only ever rise).
    pub learn: bool,
    /// Whether cells marked blocked are kept out of (not for a verdict:
    /// they are the robot's experience, not obstacles seen).
    pub avoid_blocked: bool,
}

/// A found route: cells from the robot's to the goal's (or to the
/// window's edge, when the goal lies beyond it).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct Route {
    /// Its cost (step costs).
    pub cost: u32,
    /// Whether it ends at the window's edge, the goal lying beyond.
    pub leaves_window: bool,
}

/// One cell's search state, packed in a `u32` (so that a fresh array of
/// them is zeroed memory the system hands out lazily): the search's stamp
/// in the high byte (the states are wiped every 255 searches), then
/// whether the cell has been expanded, then its cost so far in the low
/// 23 bits. Valid when the stamp is the current search's.
mod visit {
    /// The most a route may cost (23 bits: 80,000 straight steps).
    pub const MAX_G: u32 = (1 << 23) - 1;

    pub fn new(stamp: u8, g: u32, closed: bool) -> u32 {
        ((stamp as u32) << 24) | ((closed as u32) << 23) | g.min(MAX_G)
    }
    pub fn stamp(v: u32) -> u8 {
        (v >> 24) as u8
    }
    pub fn closed(v: u32) -> bool {
        v & (1 << 23) != 0
    }
    pub fn g(v: u32) -> u32 {
        v & MAX_G
    }
}
use visit::MAX_G;

/// The open list: a bucket per total cost `f` over a window of costs above
/// the lowest (costs are integers, and with a consistent heuristic `f`
/// only grows as cells are expanded); entries beyond the window wait in a
/// heap. Last in, first out within a bucket, which among equal `f`
/// favours the cells found last, the deeper ones: what breaking ties
/// towards larger `g` achieves, without comparing. Each bucket is a list
/// threaded through one pool of entries, and a bitmap of the buckets in
/// use finds the next one quickly.
#[derive(Debug, Clone, Default)]
struct OpenList {
    /// Each bucket's first entry in `pool` (`NONE` for none).
    heads: Vec<u32>,
    /// Entries: a node and the next entry of its bucket.
    pool: Vec<(u32, u32)>,
    /// Bit `b` of word `b / 64`: bucket `b` holds entries.
    used: Vec<u64>,
    /// The `f` of the lowest bucket that may hold entries.
    lowest: u32,
    beyond: BinaryHeap<Reverse<(u32, u32)>>,
}

/// Buckets in the open list's window (a multiple of 64).
const BUCKETS: u32 = 4096;
/// No entry.
const NONE: u32 = u32::MAX;

impl OpenList {
    fn reset(&mut self, f: u32) {
        if self.heads.is_empty() {
            self.heads = vec![NONE; BUCKETS as usize];
            self.used = vec![0; BUCKETS as usize / 64];
        }
        for w in 0..self.used.len() {
            while self.used[w] != 0 {
                let b = w * 64 + self.used[w].trailing_zeros() as usize;
                self.heads[b] = NONE;
                self.used[w] &= self.used[w] - 1;
            }
        }
        self.pool.clear();
        self.beyond.clear();
        self.lowest = f;
    }

    /// Adds `node` at cost `f` (one below the lowest goes in the lowest
    /// bucket: a heuristic learned on an older map may be a little
    /// inconsistent).
    fn push(&mut self, f: u32, node: u32) {
        let f = f.max(self.lowest);
        if f - self.lowest < BUCKETS {
            self.put(f, node);
        } else {
            self.beyond.push(Reverse((f, node)));
        }
    }

    fn put(&mut self, f: u32, node: u32) {
        let b = (f % BUCKETS) as usize;
        self.pool.push((node, self.heads[b]));
        self.heads[b] = (self.pool.len() - 1) as u32;
        self.used[b / 64] |= 1 << (b % 64);
    }

    /// The entry of least `f`, with its `f`.
    fn pop(&mut self) -> Option<(u32, u32)> {
        if let Some(f) = self.next_used() {
            self.lowest = f;
            let b = (f % BUCKETS) as usize;
            let (node, next) = self.pool[self.heads[b] as usize];
            self.heads[b] = next;
            if next == NONE {
                self.used[b / 64] &= !(1 << (b % 64));
            }
            self.take_in();
            return Some((f, node));
        }
        let Reverse((f, node)) = self.beyond.pop()?;
        self.lowest = f;
        self.take_in();
        Some((f, node))
    }

    /// The least `f` of a used bucket, searching the window from `lowest`.
    fn next_used(&self) -> Option<u32> {
        let words = self.used.len();
        let start = (self.lowest % BUCKETS) as usize;
        let (w0, bit) = (start / 64, start % 64);
        for k in 0..=words {
            let w = (w0 + k) % words;
            let mut word = self.used[w];
            if k == 0 {
                word &= !0u64 << bit;
            } else if k == words {
                word &= (1u64 << bit).wrapping_sub(1);
            }
            if word != 0 {
                let b = (w * 64 + word.trailing_zeros() as usize) as u32;
                let offset = (b + BUCKETS - start as u32) % BUCKETS;
                return Some(self.lowest + offset);
            }
        }
        None
    }

    /// Moves the waiting entries that the window now covers into it
    /// (all of them cost more than any entry in the window: they were
    /// beyond it when they came).
    fn take_in(&mut self) {
        while let Some(&Reverse((f, node))) = self.beyond.peek() {
            if f - self.lowest >= BUCKETS {
                break;
            }
            self.beyond.pop();
            self.put(f, node);
        }
    }
}

/// A* on the map, with scratch space kept between searches.
#[derive(Debug, Clone, Default)]
pub(crate) struct Planner {
    /// Each cell's [`visit`] state.
    visits: Vec<u32>,
    parent: Vec<u8>,
    generation: u8,
    open: OpenList,
    closed: Vec<u32>,
    path: Vec<u32>,
    /// Cells expanded, all searches together.
    pub expansions: u64,
    /// Searches run.
    pub searches: u64,
}

impl Planner {
    /// The cells of the last route found, from the robot's.
    pub fn path(&self) -> &[u32] {
        &self.path
    }

    /// The cheapest route from `query.start` to the goal on `grid` under
    /// `costs`, or `None` when there is none on the map.
    pub fn search(&mut self, grid: &mut Grid, costs: &CostTable, query: &Query) -> Option<Route> {
        let n = grid.side * grid.side;
        if self.visits.len() != n {
            // Zeroed memory: every stamp 0, which no search has.
            self.visits = vec![0; n];
            self.parent = vec![0; n];
        }
        self.generation = self.generation.wrapping_add(1);
        if self.generation == 0 {
            self.visits.fill(0);
            self.generation = 1;
        }
        self.searches += 1;
        self.closed.clear();
        self.path.clear();
        let gen = self.generation;
        let side = grid.side;
        let last = side as i64 - 2;
        let start = grid.interior_index_of(grid.cell_of(query.start))?;
        let goal = grid.cell_of(query.goal);
        let goal_inside = grid.interior_index_of(goal);
        // The goal in window cells (possibly outside the window).
        let (gx, gy) = (goal[0] - grid.origin[0], goal[1] - grid.origin[1]);
        // A goal cell too close to an obstacle: any cell well within the
        // goal's radius will do.
        let tolerance = match goal_inside {
            Some(i) if grid.clearance_mm(i) < costs.hard_mm => {
                floor_i64(0.7 * query.goal_radius_m / grid.cell_m).max(0)
            }
            _ => 0,
        };
        let slack = tolerance as u32 * STRAIGHT;
        let offsets: [isize; 8] = STEPS.map(|(dx, dy)| dx as isize + dy as isize * side as isize);

        self.visits[start] = visit::new(gen, 0, false);
        self.parent[start] = u8::MAX;
        let (sx, sy) = ((start % side) as i64, (start / side) as i64);
        let h0 = octile(sx - gx, sy - gy)
            .saturating_sub(slack)
            .max(grid.learned[start]);
        self.open.reset(h0);
        self.open.push(h0, start as u32);
        // What the search reads of each neighbour, every layer `n` long
        // (so that one bounds check covers them all).
        let (flags, nearness, echo) = (&grid.flags[..n], &grid.nearness[..n], &grid.echo[..n]);
        let (visits, parent) = (&mut self.visits[..n], &mut self.parent[..n]);
        let mut exit_from: Option<(u32, u32)> = None;
        let mut found: Option<(usize, u32)> = None;
        while let Some((f, node)) = self.open.pop() {
            if node == EXIT {
                found = exit_from.map(|(from, _)| (from as usize, f));
                break;
            }
            let i = node as usize;
            let v = visits[i];
            if visit::closed(v) {
                continue; // expanded already, from a cheaper entry
            }
            let g = visit::g(v);
            visits[i] = visit::new(gen, g, true);
            let (x, y) = ((i % side) as i64, (i / side) as i64);
            if goal_inside.is_some() && (x - gx).abs() <= tolerance && (y - gy).abs() <= tolerance {
                found = Some((i, g));
                break;
            }
            self.closed.push(node);
            self.expansions += 1;
            // Only a cell next to the frame has neighbours in it.
            let by_frame = x == 1 || y == 1 || x == last || y == last;
            if goal_inside.is_none() && by_frame {
                let through = g.saturating_add(octile(x - gx, y - gy));
                if exit_from.is_none_or(|(_, best)| through < best) {
                    exit_from = Some((node, through));
                    self.open.push(through, EXIT);
                }
            }
            let here = 255 - nearness[i];
            // Out of a blocked cell the robot may move into others.
            let avoid_blocked = query.avoid_blocked && flags[i] & BLOCKED == 0;
            for (d, &(dx, dy)) in STEPS.iter().enumerate() {
                let (nx, ny) = (x + dx, y + dy);
                if by_frame && (nx < 1 || ny < 1 || nx > last || ny > last) {
                    continue;
                }
                let j = (i as isize + offsets[d]) as usize;
                let diagonal = (d >= 4) as usize;
                // A neighbour this search reached already at no more than
                // the least a step costs beyond this cell gains nothing
                // from it, whatever its cell costs: most neighbours, inside
                // the band a search spreads over, so their costs are not
                // looked up. (The same test as below, decided early.)
                let v = visits[j];
                if visit::stamp(v) == gen && visit::g(v) <= g + costs.least[diagonal] {
                    continue;
                }
                if avoid_blocked && flags[j] & BLOCKED != 0 {
                    continue;
                }
                let there = 255 - nearness[j]; // its clearance (mm)
                let step = match costs.steps[there as usize] {
                    Some(c) => c[diagonal],
                    None if there >= here => costs.escape[diagonal],
                    None => continue,
                } + ((costs.echo[diagonal] * echo[j] as u32) >> 8);
                let ng = g.saturating_add(step).min(MAX_G);
                if visit::stamp(v) != gen || ng < visit::g(v) {
                    visits[j] = visit::new(gen, ng, false);
                    parent[j] = d as u8;
                    let h = octile(nx - gx, ny - gy)
                        .saturating_sub(slack)
                        .max(grid.learned[j]);
                    self.open.push(ng.saturating_add(h), j as u32);
                }
            }
        }
        let (end, cost) = found?;
        // The cells back from the end, then in the robot's order.
        let mut i = end;
        loop {
            self.path.push(i as u32);
            let d = self.parent[i];
            if d == u8::MAX {
                break;
            }
            i = (i as isize - offsets[d as usize]) as usize;
        }
        self.path.reverse();
        if query.learn {
            for &c in &self.closed {
                let c = c as usize;
                let bound = cost - visit::g(self.visits[c]).min(cost);
                grid.learned[c] = grid.learned[c].max(bound);
            }
        }
        Some(Route {
            cost,
            leaves_window: goal_inside.is_none(),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_open_list_gives_the_least_cost_first_and_the_last_found_among_equals() {
        let mut open = OpenList::default();
        open.reset(100);
        for (f, n) in [
            (300, 1),
            (100, 2),
            (5000, 3),
            (300, 4),
            (101, 5),
            (100_000, 6),
            (4195, 7),
        ] {
            open.push(f, n);
        }
        let order: Vec<(u32, u32)> = core::iter::from_fn(|| open.pop()).collect();
        assert_eq!(
            order,
            vec![
                (100, 2),
                (101, 5),
                (300, 4),
                (300, 1),
                (4195, 7),
                (5000, 3),
                (100_000, 6)
            ]
        );
        // Used again after a search that left entries behind.
        open.reset(0);
        open.push(7, 1);
        open.reset(0);
        open.push(3, 2);
        assert_eq!(open.pop(), Some((3, 2)));
        assert_eq!(open.pop(), None);
    }

    /// A grid of 0.05 m cells with obstacle points at `points`, each
    /// lowering clearances out to 0.25 m, as the mapper would.
    fn grid_with(points: &[[f64; 2]]) -> Grid {
        Grid::with_points(0.05, 64, [0.0, 0.0], points)
    }

    fn table() -> CostTable {
        CostTable::new(90, 90, 150, 1.0, 4.0)
    }

    /// The search skips a neighbour reached already at no more than the
    /// least step cost beyond the cell it expands: that least must be no
    /// more than any step, the escape from inside the hard radius too, or
    /// the search would miss cheaper routes.
    #[test]
    fn the_least_step_cost_is_no_more_than_any_step() {
        for costs in [
            table(),
            CostTable::new(0, 0, 0, 0.0, 0.0),
            CostTable::new(60, 90, 150, 2.0, 12.0),
        ] {
            for k in 0..2 {
                let steps = costs.steps.iter().flatten().map(|c| c[k]);
                let least = steps.chain([costs.escape[k]]).min().unwrap();
                assert_eq!(costs.least[k], least);
            }
        }
        // Free ground costs its step length: nothing is cheaper.
        assert_eq!(table().least, [STRAIGHT, DIAGONAL]);
    }

    fn query(start: [f64; 2], goal: [f64; 2]) -> Query {
        Query {
            start,
            goal,
            goal_radius_m: 0.05,
            learn: true,
            avoid_blocked: true,
        }
    }

    /// A wall of points along x = 0.5 from y = `from` to `to`.
    fn wall(from: f64, to: f64) -> Vec<[f64; 2]> {
        let n = ((to - from) / 0.01).round() as usize;
        (0..=n).map(|k| [0.5, from + k as f64 * 0.01]).collect()
    }

    #[test]
    fn open_ground_is_a_straight_line() {
        let mut grid = grid_with(&[]);
        let mut planner = Planner::default();
        let route = planner
            .search(&mut grid, &table(), &query([0.01, 0.01], [1.01, 0.01]))
            .unwrap();
        assert_eq!(route.cost, 20 * STRAIGHT);
        assert_eq!(planner.path().len(), 21);
        // Only the cells on the line were expanded.
        assert_eq!(planner.expansions, 20);
    }

    #[test]
    fn a_wall_is_walked_round_and_a_gap_in_it_is_taken() {
        let mut grid = grid_with(&wall(-0.8, 0.8));
        let mut planner = Planner::default();
        let q = query([0.0, 0.0], [1.0, 0.0]);
        let route = planner.search(&mut grid, &table(), &q).unwrap();
        // Round an end: at least the detour to y = ±0.9.
        assert!(route.cost > 2 * 18 * STRAIGHT, "{}", route.cost);
        let ys: Vec<f64> = planner
            .path()
            .iter()
            .map(|&i| grid.centre_of(grid.cell_at(i as usize))[1].abs())
            .collect();
        assert!(ys.iter().any(|&y| y > 0.85));
        // A 0.3 m gap in the middle: straight through.
        let mut points = wall(-0.8, -0.15);
        points.extend(wall(0.15, 0.8));
        let mut grid = grid_with(&points);
        let route = planner.search(&mut grid, &table(), &q).unwrap();
        assert!(route.cost < 25 * STRAIGHT, "{}", route.cost);
    }

    #[test]
    fn an_enclosed_goal_has_no_route() {
        let mut points = Vec::new();
        for k in 0..80 {
            let a = k as f64 * core::f64::consts::TAU / 80.0;
            points.push([1.0 + 0.3 * a.cos(), 0.3 * a.sin()]);
        }
        let mut grid = grid_with(&points);
        let mut planner = Planner::default();
        assert_eq!(
            planner.search(&mut grid, &table(), &query([0.0, 0.0], [1.0, 0.0])),
            None
        );
        // The robot inside the ring cannot get out either.
        assert_eq!(
            planner.search(&mut grid, &table(), &query([1.0, 0.0], [0.0, 0.0])),
            None
        );
    }

    #[test]
    fn a_robot_too_close_to_a_wall_plans_its_way_out_and_never_deeper() {
        let mut grid = grid_with(&wall(-0.8, 0.8));
        let mut planner = Planner::default();
        // 0.04 m from the wall, inside the 0.09 m hard radius.
        let start = [0.46, 0.0];
        let route = planner.search(&mut grid, &table(), &query(start, [0.0, 0.5]));
        assert!(route.is_some());
        let clearances: Vec<u8> = planner
            .path()
            .iter()
            .map(|&i| grid.clearance_mm(i as usize))
            .collect();
        // Out of the hard zone without ever getting nearer the wall.
        let out = clearances.iter().position(|&c| c >= 90).unwrap();
        assert!(
            clearances[..=out].windows(2).all(|w| w[1] >= w[0]),
            "{clearances:?}"
        );
        assert!(clearances[out..].iter().all(|&c| c >= 90));
    }

    #[test]
    fn learned_costs_make_a_replan_further_along_cheap_and_keep_it_optimal() {
        let mut points = wall(-0.8, 0.3);
        let mut grid = grid_with(&points);
        let mut planner = Planner::default();
        let q = query([0.0, 0.0], [1.0, 0.0]);
        planner.search(&mut grid, &table(), &q).unwrap();
        let first = planner.expansions;
        // Replanning from a cell further along the route, the map as it
        // was: the learned costs are exact there, so only the route itself
        // is expanded.
        let along = planner.path()[planner.path().len() / 2] as usize;
        let from = grid.centre_of(grid.cell_at(along));
        let rest = planner.path().len() - planner.path().len() / 2;
        planner
            .search(&mut grid, &table(), &query(from, q.goal))
            .unwrap();
        let second = planner.expansions - first;
        assert!(
            second <= rest as u64 + 2,
            "{second} for {rest} cells (first search {first})"
        );
        // The wall turns out longer: costs rise, the route moves, and the
        // learned costs (lower bounds still) keep it optimal.
        points.extend(wall(0.3, 0.5));
        let mut longer = grid_with(&points);
        longer.learned = grid.learned.clone();
        let before = planner.expansions;
        let learned = planner.search(&mut longer, &table(), &q).unwrap();
        let with_learning = planner.expansions - before;
        let mut fresh = grid_with(&points);
        let mut other = Planner::default();
        let plain = other.search(&mut fresh, &table(), &q).unwrap();
        assert_eq!(learned.cost, plain.cost);
        assert!(
            with_learning <= other.expansions,
            "{with_learning} vs {}",
            other.expansions
        );
    }

    #[test]
    fn sonar_echoes_are_gone_round_where_there_is_room_and_never_close_the_way() {
        // Echo evidence across x = 0.5 from y = -0.4 to 0.4.
        let mut grid = grid_with(&[]);
        let mark = |grid: &mut Grid, from: f64, to: f64, level: u8| {
            let mut y = from;
            while y <= to {
                let i = grid.interior_index_of(grid.cell_of([0.5, y])).unwrap();
                grid.echo[i] = level;
                y += 0.05;
            }
        };
        mark(&mut grid, -0.4, 0.4, 255);
        // (Evidence can fall, so nothing is learned: see `super::sonar`.)
        let q = Query {
            learn: false,
            ..query([0.0, 0.0], [1.0, 0.0])
        };
        let mut planner = Planner::default();
        let soft = table().with_echo(40.0);
        planner.search(&mut grid, &soft, &q).unwrap();
        let round = planner
            .path()
            .iter()
            .any(|&i| grid.centre_of(grid.cell_at(i as usize))[1].abs() > 0.4);
        assert!(round, "a short way round costs less than the echoes");
        // Without the weight, straight through.
        let plain = planner.search(&mut grid, &table(), &q).unwrap();
        assert_eq!(plain.cost, 20 * STRAIGHT);
        // Echoes across the whole window: still a route, through them.
        mark(&mut grid, -1.5, 1.5, 255);
        assert!(planner.search(&mut grid, &soft, &q).is_some());
    }

    #[test]
    fn a_goal_beyond_the_window_is_headed_for_through_its_edge() {
        let mut grid = grid_with(&[]);
        let mut planner = Planner::default();
        let route = planner
            .search(&mut grid, &table(), &query([0.0, 0.0], [10.0, 0.0]))
            .unwrap();
        assert!(route.leaves_window);
        let last = *planner.path().last().unwrap() as usize;
        let c = grid.centre_of(grid.cell_at(last));
        assert!(c[0] > 1.4, "{c:?}");
    }
}
