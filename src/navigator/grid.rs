//! The map's storage: a fixed-size square window of cells in the odometry
//! frame, which scrolls with the robot.
//!
//! Each cell holds four things:
//! - flags: an obstacle point fell in it ([`OCCUPIED`]), a sensor beam
//!   crossed it ([`SEEN`]), the robot's centre passed over it
//!   ([`VISITED`]), the robot got stuck trying to get through it
//!   ([`BLOCKED`]), and did so again ([`BLOCKED_AGAIN`]);
//! - its *nearness*: `255 - d`, `d` the distance in millimetres from the
//!   cell's centre to the nearest obstacle point, when that is below
//!   255 mm, else 0 (so a fresh, zeroed cell is "nothing near");
//! - a learned lower bound of its cost to the goal, for the planner
//!   (`0` = nothing learned);
//! - the sonar's evidence that something lies in it (`0` = none), a soft
//!   cost for the planner (`super::sonar`);
//! - for forgetting (see [`super::mapping`]), only in a grid made with
//!   [`Grid::keeping_points`]: where in the cell its latest obstacle point
//!   fell, how many beams have crossed that point since without a hit
//!   there (its *misses*), and how many times the cell's obstacle has been
//!   forgotten. Without forgetting these are never read, so a grid leaves
//!   them out (a fresh navigator then zeroes 1 MB less).
//!
//! The window is `side × side` cells; the outermost ring of cells (the
//! *frame*) is never mapped or entered, so that a cell's eight neighbours
//! are always in the window. Memory is fixed at construction (about 11 bytes a
//! cell, plus the planner's 9): the default 512-cell window of 0.025 m
//! cells covers 12.8 m × 12.8 m in 5.2 MB. When the robot comes within a
//! quarter of the window of its edge, the window moves (by whole cells)
//! so that it is centred between the robot and the goal again; what falls
//! off is forgotten (obstacles the robot left behind more than half a
//! window away).

/// An obstacle point fell in the cell.
pub(crate) const OCCUPIED: u8 = 1;
/// A sensor beam crossed the cell and saw nothing there.
pub(crate) const SEEN: u8 = 2;
/// The robot's centre passed over the cell.
pub(crate) const VISITED: u8 = 4;
/// The robot got stuck trying to get through here: routes avoid the cell
/// (but the verdict that the goal is out of reach does not count it).
pub(crate) const BLOCKED: u8 = 8;
/// The robot got stuck here again: the whole place it marks blocked when
/// stuck was marked so already. The route pulled taut from the planner's
/// keeps out of the cell too (see [`super::path`]). Not a progress event
/// for the stall watch (see [`super::termination`]).
pub(crate) const BLOCKED_AGAIN: u8 = 16;

/// `x.floor()` as an integer, without the library call a baseline x86-64
/// build makes for `floor` (saturating far beyond any map).
#[inline]
pub(crate) fn floor_i64(x: f64) -> i64 {
    let t = x as i64;
    t - (x < t as f64) as i64
}

/// Cell coordinates in the odometry frame: cell `(i, j)` spans
/// `[i·h, (i+1)·h) × [j·h, (j+1)·h)`.
pub(crate) type CellXy = [i64; 2];

/// The map window.
#[derive(Debug, Clone)]
pub(crate) struct Grid {
    /// A cell's side (m).
    pub cell_m: f64,
    /// Cells per side, frame included.
    pub side: usize,
    /// The odometry-frame cell of window cell (0, 0).
    pub origin: CellXy,
    /// Flags per cell ([`OCCUPIED`], [`SEEN`], [`VISITED`], [`BLOCKED`]).
    pub flags: Vec<u8>,
    /// `255 - distance to the nearest obstacle point (mm)`, 0 for none within 255 mm.
    pub nearness: Vec<u8>,
    /// A lower bound of each cell's cost to the goal learned by the
    /// planner (0: nothing learned).
    pub learned: Vec<u32>,
    /// The sonar's evidence that something lies in the cell (0: none; see
    /// `super::sonar`): a soft cost for the planner, never an obstacle.
    pub echo: Vec<u8>,
    /// How many times a cell was first seen (only grows, even when the
    /// window forgets cells).
    pub seen_cells: u64,
    /// How many times a cell got its first obstacle point (only grows).
    pub occupied_cells: u64,
    /// How many times a cell was marked blocked (only grows).
    pub blocked_cells: u64,
    /// Where in each occupied cell its latest obstacle point fell, in
    /// 256ths of the cell from its lower corner, per axis (empty, as are
    /// `misses` and `forgets`, unless the grid [keeps points](Grid::keeping_points)).
    pub point: Vec<[u8; 2]>,
    /// Beams that crossed each occupied cell's latest point since a hit
    /// last fell in the cell.
    pub misses: Vec<u8>,
    /// How many times each cell's obstacle was forgotten.
    pub forgets: Vec<u8>,
    /// How many times a cell's obstacle was forgotten (only grows).
    pub forgotten_cells: u64,
    /// The odometry-frame cells with anything mapped lie in `[lo, hi]`
    /// (empty while `lo > hi`).
    pub touched: (CellXy, CellXy),
}

impl Grid {
    /// An empty window of `side` cells (at least 8) of `cell_m` metres
    /// centred on `centre` (odometry frame, m), without the layers
    /// forgetting needs.
    pub fn new(cell_m: f64, side: usize, centre: [f64; 2]) -> Self {
        let side = side.max(8);
        let n = side * side;
        let mut grid = Grid {
            cell_m,
            side,
            origin: [0, 0],
            flags: vec![0; n],
            nearness: vec![0; n],
            learned: vec![0; n],
            echo: vec![0; n],
            seen_cells: 0,
            occupied_cells: 0,
            blocked_cells: 0,
            point: Vec::new(),
            misses: Vec::new(),
            forgets: Vec::new(),
            forgotten_cells: 0,
            touched: ([i64::MAX; 2], [i64::MIN; 2]),
        };
        let c = grid.cell_of(centre);
        let half = (side / 2) as i64;
        grid.origin = [c[0] - half, c[1] - half];
        grid
    }

    /// This grid with the layers forgetting needs: each cell's latest
    /// point, its misses and how often it was forgotten.
    pub fn keeping_points(mut self) -> Self {
        let n = self.side * self.side;
        self.point = vec![[0; 2]; n];
        self.misses = vec![0; n];
        self.forgets = vec![0; n];
        self
    }

    /// Whether the grid keeps each cell's latest point (for forgetting).
    pub fn keeps_points(&self) -> bool {
        !self.point.is_empty()
    }

    /// The odometry-frame cell containing `p`.
    pub fn cell_of(&self, p: [f64; 2]) -> CellXy {
        [floor_i64(p[0] / self.cell_m), floor_i64(p[1] / self.cell_m)]
    }

    /// The centre of odometry-frame cell `c` (m).
    pub fn centre_of(&self, c: CellXy) -> [f64; 2] {
        [
            (c[0] as f64 + 0.5) * self.cell_m,
            (c[1] as f64 + 0.5) * self.cell_m,
        ]
    }

    /// The index of odometry-frame cell `c`, if it lies in the window
    /// (frame included).
    #[cfg(test)]
    pub fn index_of(&self, c: CellXy) -> Option<usize> {
        let (x, y) = (c[0] - self.origin[0], c[1] - self.origin[1]);
        let s = self.side as i64;
        (0..s)
            .contains(&x)
            .then_some(())
            .filter(|_| (0..s).contains(&y))
            .map(|_| (x + s * y) as usize)
    }

    /// The index of `c` if it lies inside the frame (where mapping and
    /// planning happen).
    pub fn interior_index_of(&self, c: CellXy) -> Option<usize> {
        let (x, y) = (c[0] - self.origin[0], c[1] - self.origin[1]);
        let s = self.side as i64;
        let inside = (1..s - 1).contains(&x) && (1..s - 1).contains(&y);
        inside.then(|| (x + s * y) as usize)
    }

    /// The odometry-frame cell of index `i`.
    pub fn cell_at(&self, i: usize) -> CellXy {
        let s = self.side;
        [
            self.origin[0] + (i % s) as i64,
            self.origin[1] + (i / s) as i64,
        ]
    }

    /// The distance from cell `i`'s centre to the nearest obstacle point
    /// (mm, 0..=254), or 255 for none that close.
    #[inline]
    pub fn clearance_mm(&self, i: usize) -> u8 {
        255 - self.nearness[i]
    }

    /// Records an obstacle point `d_mm` millimetres from cell `i`'s centre.
    /// Returns whether the cell's clearance fell.
    #[inline]
    pub fn bring_near(&mut self, i: usize, d_mm: u8) -> bool {
        let nearness = 255 - d_mm;
        if nearness > self.nearness[i] {
            self.nearness[i] = nearness;
            true
        } else {
            false
        }
    }

    /// Sets `flag` on interior cell `i`, odometry-frame cell `c`; returns
    /// whether it was new.
    #[inline]
    pub fn mark(&mut self, i: usize, c: CellXy, flag: u8) -> bool {
        let old = self.flags[i];
        if old & flag != 0 {
            return false;
        }
        self.flags[i] = old | flag;
        match flag {
            SEEN => self.seen_cells += 1,
            OCCUPIED => self.occupied_cells += 1,
            BLOCKED => self.blocked_cells += 1,
            _ => {}
        }
        let (lo, hi) = &mut self.touched;
        for k in 0..2 {
            lo[k] = lo[k].min(c[k]);
            hi[k] = hi[k].max(c[k]);
        }
        true
    }

    /// Records `p` (odometry frame, m), which lies in interior cell `i`
    /// (odometry-frame cell `c`), as the cell's latest obstacle point: a
    /// hit there, so nothing has missed it since. (Nothing, in a grid
    /// that keeps no points.)
    #[inline]
    pub fn set_point(&mut self, i: usize, c: CellXy, p: [f64; 2]) {
        if !self.keeps_points() {
            return;
        }
        let h = self.cell_m;
        let at = |k: usize| ((p[k] / h - c[k] as f64) * 256.0).clamp(0.0, 255.0) as u8;
        self.point[i] = [at(0), at(1)];
        self.misses[i] = 0;
    }

    /// The latest obstacle point of interior cell `i` (odometry frame, m;
    /// to within a 256th of a cell).
    #[inline]
    pub fn point_of(&self, i: usize) -> [f64; 2] {
        let c = self.cell_at(i);
        let h = self.cell_m;
        let at = |k: usize| (c[k] as f64 + (self.point[i][k] as f64 + 0.5) / 256.0) * h;
        [at(0), at(1)]
    }

    /// Forgets interior cell `i`'s obstacle: it no longer holds a point
    /// (the caller recomputes the clearances round it). Everything the
    /// planner learned is forgotten too: its lower bounds of the cost to
    /// the goal held for a map with this obstacle, and a map with fewer
    /// obstacles may have cheaper routes.
    pub fn forget(&mut self, i: usize) {
        self.flags[i] &= !OCCUPIED;
        self.misses[i] = 0;
        self.forgets[i] = self.forgets[i].saturating_add(1);
        self.forgotten_cells += 1;
        self.learned.fill(0);
    }

    /// Clears every place marked blocked (and blocked again), and forgets
    /// what the planner learned (its lower bounds held for routes round
    /// those places).
    pub fn unblock(&mut self) {
        for f in &mut self.flags {
            *f &= !(BLOCKED | BLOCKED_AGAIN);
        }
        self.learned.fill(0);
    }

    /// Moves the window so that it is centred on `centre` (odometry frame,
    /// m): the cells still inside keep what they hold, the others start
    /// empty, and everything learned for planning is forgotten. Allocates
    /// nothing.
    pub fn recentre(&mut self, centre: [f64; 2]) {
        let c = self.cell_of(centre);
        let half = (self.side / 2) as i64;
        let new_origin = [c[0] - half, c[1] - half];
        let shift = [
            new_origin[0] - self.origin[0],
            new_origin[1] - self.origin[1],
        ];
        if shift == [0, 0] {
            return;
        }
        shift_layer(&mut self.flags, self.side, shift);
        shift_layer(&mut self.nearness, self.side, shift);
        shift_layer(&mut self.echo, self.side, shift);
        shift_layer(&mut self.point, self.side, shift);
        shift_layer(&mut self.misses, self.side, shift);
        shift_layer(&mut self.forgets, self.side, shift);
        self.learned.fill(0);
        self.origin = new_origin;
        let s = self.side as i64 - 2;
        let (lo, hi) = &mut self.touched;
        for k in 0..2 {
            lo[k] = lo[k].max(new_origin[k] + 1);
            hi[k] = hi[k].min(new_origin[k] + s);
        }
    }

    /// Whether `p` (odometry frame, m) lies at least `margin` cells inside the frame.
    pub fn well_inside(&self, p: [f64; 2], margin: usize) -> bool {
        let c = self.cell_of(p);
        let m = margin as i64 + 1;
        let s = self.side as i64;
        (0..2).all(|k| {
            let x = c[k] - self.origin[k];
            x >= m && x < s - m
        })
    }
}

/// Calls `visit` with every cell the segment from `from` to `to`
/// (odometry frame, m) passes through, in order, until it returns
/// `false`: a grid traversal (Amanatides & Woo). Returns whether the walk
/// reached `to`'s cell.
pub(crate) fn walk_segment(
    cell_m: f64,
    from: [f64; 2],
    to: [f64; 2],
    mut visit: impl FnMut(CellXy) -> bool,
) -> bool {
    let h = cell_m;
    let cell_of = |p: [f64; 2]| [floor_i64(p[0] / h), floor_i64(p[1] / h)];
    let mut cell = cell_of(from);
    let end = cell_of(to);
    let dir = [to[0] - from[0], to[1] - from[1]];
    let mut step = [0i64; 2];
    let mut t_max = [f64::INFINITY; 2];
    let mut t_delta = [f64::INFINITY; 2];
    for k in 0..2 {
        if dir[k] > 0.0 {
            step[k] = 1;
            t_max[k] = ((cell[k] + 1) as f64 * h - from[k]) / dir[k];
            t_delta[k] = h / dir[k];
        } else if dir[k] < 0.0 {
            step[k] = -1;
            t_max[k] = (cell[k] as f64 * h - from[k]) / dir[k];
            t_delta[k] = -h / dir[k];
        }
    }
    // The traversal takes exactly the Manhattan distance in cells; rounding
    // can only make it miss the end cell, never walk longer.
    let steps = (end[0] - cell[0]).abs() + (end[1] - cell[1]).abs();
    for _ in 0..=steps {
        if !visit(cell) {
            return false;
        }
        if cell == end {
            return true;
        }
        let k = if t_max[0] < t_max[1] { 0 } else { 1 };
        cell[k] += step[k];
        t_max[k] += t_delta[k];
    }
    false
}

/// Moves a `side × side` layer's contents by `-shift` cells (cell
/// `(x, y)` gets what `(x + sx, y + sy)` held; zero where that lies
/// outside), in place. A layer left out (empty) stays empty.
fn shift_layer<T: Copy + Default>(layer: &mut [T], side: usize, shift: [i64; 2]) {
    if layer.is_empty() {
        return;
    }
    let s = side as i64;
    let [sx, sy] = shift;
    let (src_x, dst_x, len) = if sx >= 0 {
        (sx, 0, s - sx)
    } else {
        (0, -sx, s + sx)
    };
    // Rows in the order that reads every source row before it is overwritten.
    for k in 0..s {
        let y = if sy > 0 { k } else { s - 1 - k };
        let row = (y * s) as usize;
        let src_y = y + sy;
        if !(0..s).contains(&src_y) || len <= 0 {
            layer[row..row + side].fill(T::default());
            continue;
        }
        let src = (src_y * s + src_x) as usize;
        layer.copy_within(src..src + len as usize, row + dst_x as usize);
        // What no source cell reached.
        let dst = row + dst_x as usize;
        layer[row..dst].fill(T::default());
        layer[dst + len as usize..row + side].fill(T::default());
    }
}

#[cfg(test)]
impl Grid {
    /// A grid of `cell_m` cells, `side` a side, centred on `centre`, with
    /// obstacle points at `points`, each lowering clearances out to
    /// 0.25 m, as the mapper would (for the planner's and path's tests).
    pub(crate) fn with_points(
        cell_m: f64,
        side: usize,
        centre: [f64; 2],
        points: &[[f64; 2]],
    ) -> Grid {
        let mut grid = Grid::new(cell_m, side, centre);
        for p in points {
            for i in 0..grid.nearness.len() {
                let c = grid.centre_of(grid.cell_at(i));
                let d = (c[0] - p[0]).hypot(c[1] - p[1]);
                if d < 0.254 {
                    grid.bring_near(i, (d * 1000.0) as u8);
                }
            }
        }
        grid
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cells_and_indices_round_trip() {
        let g = Grid::new(0.025, 64, [1.0, -2.0]);
        let c = g.cell_of([1.01, -1.99]);
        assert_eq!(c, [40, -80]);
        let i = g.interior_index_of(c).unwrap();
        assert_eq!(g.cell_at(i), c);
        let centre = g.centre_of(c);
        assert!((centre[0] - 1.0125).abs() < 1e-12 && (centre[1] + 1.9875).abs() < 1e-12);
        assert!(g.interior_index_of([c[0] + 100, c[1]]).is_none());
    }

    #[test]
    fn the_frame_is_not_inside_and_marks_count_once() {
        let mut g = Grid::new(0.1, 16, [0.0, 0.0]);
        assert!(g.index_of(g.origin).is_some());
        assert!(g.interior_index_of(g.origin).is_none());
        let c = g.cell_of([0.0, 0.0]);
        let inside = g.interior_index_of(c).unwrap();
        assert_eq!(g.clearance_mm(inside), 255);
        assert!(g.mark(inside, c, SEEN) && !g.mark(inside, c, SEEN));
        assert_eq!(g.seen_cells, 1);
        assert_eq!(g.touched, (c, c));
    }

    #[test]
    fn a_cell_keeps_its_latest_point_to_a_256th_of_a_cell_and_forgetting_clears_it() {
        let mut g = Grid::new(0.025, 64, [0.0, 0.0]).keeping_points();
        let p = [0.0731, -0.0412];
        let c = g.cell_of(p);
        let i = g.interior_index_of(c).unwrap();
        assert!(g.mark(i, c, OCCUPIED));
        g.misses[i] = 2;
        g.set_point(i, c, p);
        assert_eq!(g.misses[i], 0, "a hit starts the misses again");
        let q = g.point_of(i);
        assert!((q[0] - p[0]).abs() <= 0.025 / 256.0 && (q[1] - p[1]).abs() <= 0.025 / 256.0);
        g.learned[i] = 9;
        g.forget(i);
        assert_eq!(g.flags[i] & OCCUPIED, 0);
        assert_eq!((g.forgets[i], g.forgotten_cells, g.learned[i]), (1, 1, 0));
        // Mapped again, it counts as a new obstacle cell.
        assert!(g.mark(i, c, OCCUPIED));
        assert_eq!(g.occupied_cells, 2);
    }

    #[test]
    fn unblocking_clears_the_stuck_marks_and_what_was_learned_only() {
        let mut g = Grid::new(0.1, 16, [0.0, 0.0]);
        let c = g.cell_of([0.05, 0.05]);
        let i = g.interior_index_of(c).unwrap();
        for flag in [SEEN, VISITED, BLOCKED, BLOCKED_AGAIN] {
            assert!(g.mark(i, c, flag));
        }
        g.learned[i] = 5;
        g.unblock();
        assert_eq!(g.flags[i], SEEN | VISITED);
        assert_eq!(g.learned[i], 0);
        // Marked blocked again, it counts again (a retry is progress).
        assert!(g.mark(i, c, BLOCKED));
        assert_eq!(g.blocked_cells, 2);
    }

    #[test]
    fn the_fast_floor_is_floor() {
        for x in [
            -2.5, -2.0, -1e-12, 0.0, 1e-12, 0.999, 1.0, 7.5, -7.5, 1e12, -1e12,
        ] {
            assert_eq!(floor_i64(x), x.floor() as i64, "{x}");
        }
    }

    #[test]
    fn recentring_keeps_what_stays_inside_and_forgets_the_rest() {
        let mut g = Grid::new(0.1, 16, [0.0, 0.0]);
        let (nc, fc) = (g.cell_of([0.25, 0.15]), g.cell_of([-0.65, -0.65]));
        let near = g.interior_index_of(nc).unwrap();
        let far = g.interior_index_of(fc).unwrap();
        g.mark(near, nc, OCCUPIED);
        g.bring_near(near, 10);
        g.mark(far, fc, OCCUPIED);
        g.learned[near] = 7;
        g.recentre([0.4, 0.3]);
        let near = g.interior_index_of(g.cell_of([0.25, 0.15])).unwrap();
        assert_eq!(g.flags[near], OCCUPIED);
        assert_eq!(g.clearance_mm(near), 10);
        assert_eq!(g.learned[near], 0, "learned costs are forgotten");
        assert!(g.interior_index_of(g.cell_of([-0.65, -0.65])).is_none());
        let occupied = g.flags.iter().filter(|f| **f & OCCUPIED != 0).count();
        assert_eq!(occupied, 1);
        // Back again: the far cell was forgotten.
        g.recentre([0.0, 0.0]);
        let far = g.interior_index_of(g.cell_of([-0.65, -0.65])).unwrap();
        assert_eq!(g.flags[far], 0);
    }
}
