//! A* over jump points.
//!
//! A node remembers every direction it was reached by at its best cost, not only the first:
//! expanding it generates the successors of each, so no optimal path is lost when two jumps
//! arrive with equal cost from different sides (a closed node reached again that way is reopened
//! for the new direction only).

use std::sync::Arc;

use dastar_grid::{GridIndex, VoxelGrid};

use super::jump::{Bound, Jumper, Turn};
use super::rows::{AxisRows, Layouts};
use super::rules::{DIRS, ForcedCache, Rules};
use crate::moves::DIRECTIONS;
use crate::planner::{Estimator, TIE_TOLERANCE};
use crate::workspace::{CLOSED, NOT_OPEN, ON_STACK, OpenEntry, Workspace};
use crate::{PlanError, PlannedPath, Result};

/// The most bytes the layouts may take while they are built (three layouts and the occupancy
/// copy the last one is built from; about 4 bits per cell on long axes), so this only refuses
/// maps the grid itself could barely hold.
const MAX_LAYOUT_BYTES: u128 = 1 << 34;

/// Most steps of a diagonal jump along `dir`: horizontal 2D diagonals jump (within the
/// expansion's `f` level, and with 26 neighbours turning into the straight jumps they find, see
/// [`Jumper::jump`]); every other diagonal move steps one cell, a jump point each. In a city
/// horizontal diagonals run long, along streets and over roofs: on the 2 km city's corner query
/// stepping them made nearly all of its 687 k expansions, and jumping them leaves 13.4 k.
/// Vertical-plane and 3D diagonals meet floors and roofs within a few cells, and on the
/// Warframe maps jumping them (Nobes et al.'s recursive diagonal jumps) cost more scans than
/// the expansions they saved.
fn diagonal_limit(dir: usize) -> u32 {
    match DIRECTIONS[dir] {
        [x, y, 0] if x != 0 && y != 0 => u32::MAX,
        _ => 1,
    }
}

/// `dirs` flag of the start: every legal move is a successor.
const START: u32 = 1 << DIRS;
/// `parent` of a node without one.
const NO_PARENT: u32 = u32::MAX;

/// Per-node state beside the workspace's.
#[derive(Clone, Copy, Debug)]
struct Extra {
    /// Directions the node was reached by at its cost (bit per direction, [`START`]).
    dirs: u32,
    /// Directions already expanded.
    done: u32,
    /// The jump point the node was reached from.
    parent: u32,
}

/// Jump point search over one grid: its layouts, rules and per-node state.
#[derive(Debug)]
pub(crate) struct Jps {
    rules: &'static Rules,
    /// Shared by the planners of [`crate::Planner::plan_many`]'s threads.
    layouts: Arc<Layouts>,
    /// Step length of each direction in metres.
    step_m: [f64; DIRS],
    extra: Vec<Extra>,
    cache: ForcedCache,
    /// [`diagonal_limit`] of each direction.
    diagonal_limit: [u32; DIRS],
    /// The jumps' turn buffer, kept between searches.
    found: Vec<Turn>,
}

impl Jps {
    /// Refuses grids whose layouts would be absurd.
    pub fn check_dims(dims: [u32; 3]) -> Result<()> {
        let each: [u128; 3] = std::array::from_fn(|a| AxisRows::bytes_for(dims, a));
        // While a layout is built, an occupancy copy of its size sits beside it.
        let bytes = each.iter().sum::<u128>() + each.iter().copied().max().unwrap_or(0);
        if bytes > MAX_LAYOUT_BYTES {
            return Err(PlanError::MapTooLarge {
                dims,
                what: "the axis-major event layouts of jump point search",
                bytes,
            });
        }
        Ok(())
    }

    /// Jump point search on `grid` with steps changing at most `max_axes` coordinates.
    pub fn new(grid: &VoxelGrid, max_axes: u32, corner_cutting: bool) -> Self {
        let res = grid.resolution_m();
        Self {
            rules: Rules::get(max_axes, corner_cutting),
            layouts: Arc::new(Layouts::new(grid)),
            step_m: std::array::from_fn(|d| {
                f64::from(DIRECTIONS[d].iter().filter(|&&v| v != 0).count() as u32).sqrt() * res
            }),
            extra: Vec::new(),
            cache: ForcedCache::new(),
            diagonal_limit: std::array::from_fn(diagonal_limit),
            found: Vec::new(),
        }
    }

    /// Heap bytes held.
    pub fn bytes(&self) -> usize {
        self.layouts.bytes() + self.thread_bytes()
    }

    /// Follows `grid` after the cells of `bx` changed (see [`Layouts::update`]). The layouts
    /// are copied first if other threads' searches still share them.
    pub fn update(&mut self, grid: &VoxelGrid, bx: dastar_grid::CellBox) {
        Arc::make_mut(&mut self.layouts).update(grid, bx);
    }

    /// The layouts, for comparing with fresh ones.
    #[cfg(test)]
    pub fn layouts(&self) -> &Layouts {
        &self.layouts
    }

    /// Heap bytes of this search's own state (the layouts aside, which threads share).
    pub fn thread_bytes(&self) -> usize {
        self.extra.capacity() * size_of::<Extra>() + self.cache.bytes()
    }

    /// The same search for another thread: the layouts shared, the per-node state its own.
    pub fn for_another_thread(&self) -> Self {
        Self {
            rules: self.rules,
            layouts: Arc::clone(&self.layouts),
            step_m: self.step_m,
            extra: Vec::new(),
            cache: ForcedCache::new(),
            diagonal_limit: self.diagonal_limit,
            found: Vec::new(),
        }
    }

    /// Runs the search; returns the goal's node, the cost in `path.cost` and the counters in
    /// `path.stats`.
    #[expect(
        clippy::too_many_arguments,
        reason = "the planner's parts, borrowed separately"
    )]
    #[expect(
        clippy::too_many_lines,
        reason = "one best-first loop; relaxing, passing and tracing are functions already"
    )]
    pub fn search(
        &mut self,
        grid: &VoxelGrid,
        ws: &mut Workspace,
        estimate: &Estimator,
        start: GridIndex,
        goal: GridIndex,
        budget: u64,
        path: &mut PlannedPath,
    ) -> Result<u32> {
        let mut jumper = Jumper {
            grid,
            layouts: &self.layouts,
            rules: self.rules,
            cache: &mut self.cache,
            goal: goal.to_array(),
            scans: 0,
            diagonal_limit: &self.diagonal_limit,
            found: std::mem::take(&mut self.found),
        };
        ws.reset();
        let start_node = ws.node(start.to_array());
        grow(&mut self.extra, ws.state.len());
        ws.state[start_node as usize].g = 0.0;
        self.extra[start_node as usize] = Extra {
            dirs: START,
            done: 0,
            parent: NO_PARENT,
        };
        let h0 = estimate.get(start.to_array(), 0.0);
        ws.open_push(OpenEntry {
            f: h0,
            h: h0 as f32,
            node: start_node,
        });
        path.stats.generated = 1;
        // As in A*: a node whose f ties the last heap pop is expanded next anyway, so it goes on
        // a LIFO stack instead of the heap (the heuristic is consistent along jumps too).
        let mut tie_limit = f64::NEG_INFINITY;
        let outcome = loop {
            let node = if let Some(node) = ws.stack.pop() {
                ws.state[node as usize].position = NOT_OPEN;
                node
            } else if let Some(top) = ws.open_pop() {
                tie_limit = top.f + top.f.abs() * TIE_TOLERANCE;
                debug_assert!(
                    {
                        let at = ws.cell(top.node);
                        let f = ws.state[top.node as usize].g + estimate.get(at, 0.0);
                        (top.f - f).abs() <= 1e-9 * f.max(1.0)
                    },
                    "a queued node's key follows its cost"
                );
                top.node
            } else {
                debug_assert!(false, "open list exhausted between connected cells");
                break Err(PlanError::Unreachable { start, goal });
            };
            let n = node as usize;
            let cell = ws.cell(node);
            let g = ws.state[n].g;
            if cell == jumper.goal {
                path.cost = g;
                break Ok(node);
            }
            if path.stats.expanded == budget {
                break Err(PlanError::BudgetExhausted { budget });
            }
            path.stats.expanded += 1;
            ws.state[n].meta |= CLOSED;
            let pending = self.extra[n].dirs & !self.extra[n].done;
            self.extra[n].done |= pending;
            let occupied = jumper.occupied(cell);
            // Illegal successors are dropped by the jump's first test.
            let mut successors = if pending & START != 0 {
                self.rules.available
            } else {
                0
            };
            let mut rest = pending & !START;
            while rest != 0 {
                let d = rest.trailing_zeros() as usize;
                rest &= rest - 1;
                successors |= self.rules.natural[d] | jumper.cache.forced(self.rules, d, occupied);
            }
            while successors != 0 {
                let e = successors.trailing_zeros() as usize;
                successors &= successors - 1;
                let extra = &mut self.extra;
                let mut pass =
                    |at: [u32; 3], cost: f64| pass(extra, ws, estimate, node, at, e, cost);
                let bound = Bound {
                    g,
                    step_m: self.step_m[e],
                    estimate,
                    f_limit: tie_limit,
                    pass: &mut pass,
                };
                let reached = jumper.jump(cell, e, occupied, Some(bound));
                if let Some((next, steps)) = reached {
                    let ng = g + f64::from(steps) * self.step_m[e];
                    relax(
                        &mut self.extra,
                        ws,
                        estimate,
                        &mut path.stats,
                        node,
                        next,
                        e,
                        ng,
                        tie_limit,
                    );
                }
                for turn in jumper.found.drain(..) {
                    let dir = turn.dir as usize;
                    let ng = g
                        + f64::from(turn.diagonal) * self.step_m[e]
                        + f64::from(turn.straight) * self.step_m[dir];
                    relax(
                        &mut self.extra,
                        ws,
                        estimate,
                        &mut path.stats,
                        node,
                        turn.cell,
                        dir,
                        ng,
                        tie_limit,
                    );
                }
            }
        };
        path.stats.scans = jumper.scans;
        self.found = jumper.found;
        outcome
    }

    /// The cells from the start to `goal_node`, every step a single legal move: the cells
    /// between jump points are filled in. Appended to `cells`.
    ///
    /// Between two jump points the search moved diagonally and then, after a turn, straight
    /// along one of the diagonal's axes: diagonal first, so every coordinate moves one cell a
    /// step towards the later point until it is reached.
    pub fn trace(&self, ws: &Workspace, goal_node: u32, cells: &mut Vec<GridIndex>) {
        let mut node = goal_node;
        loop {
            let cell = ws.cell(node);
            cells.push(GridIndex::from(cell));
            let parent = self.extra[node as usize].parent;
            if parent == NO_PARENT {
                break;
            }
            let from = ws.cell(parent);
            let steps = (0..3).map(|a| cell[a].abs_diff(from[a])).max().unwrap_or(0);
            // Cell `i` after `from` on the way to `cell`, from the last one back.
            for i in (1..steps).rev() {
                cells.push(GridIndex::from(std::array::from_fn::<u32, 3, _>(|a| {
                    let moved = i.min(cell[a].abs_diff(from[a]));
                    if cell[a] >= from[a] {
                        from[a] + moved
                    } else {
                        from[a] - moved
                    }
                })));
            }
            node = parent;
        }
        cells.reverse();
    }
}

/// Queues `node` (cost `g`, estimate `h`) on the tie stack when its `f` ties the last heap pop,
/// else on the heap (or moves it up there); a node already on the stack stays.
#[inline]
fn enqueue(ws: &mut Workspace, node: u32, g: f64, h: f64, tie_limit: f64) {
    let position = ws.state[node as usize].position;
    let f = g + h;
    if position == NOT_OPEN && f <= tie_limit {
        ws.state[node as usize].position = ON_STACK;
        ws.stack.push(node);
    } else if position != ON_STACK {
        ws.open_push(OpenEntry {
            f,
            h: h as f32,
            node,
        });
    }
}

/// Grows the per-node state with the workspace's pages (fresh pages are recognised by their
/// infinite cost, so stale entries are never read).
#[inline]
fn grow(extra: &mut Vec<Extra>, len: usize) {
    if extra.len() < len {
        extra.resize(
            len,
            Extra {
                dirs: 0,
                done: 0,
                parent: NO_PARENT,
            },
        );
    }
}

/// Offers `next`, reached from `node` at cost `ng` by a last move along `dir`: a better cost
/// replaces its state, an equal one from a new direction adds that direction.
#[expect(
    clippy::too_many_arguments,
    reason = "the search's parts, borrowed separately"
)]
#[inline]
fn relax(
    extra: &mut Vec<Extra>,
    ws: &mut Workspace,
    estimate: &Estimator,
    stats: &mut crate::SearchStats,
    node: u32,
    next: [u32; 3],
    dir: usize,
    ng: f64,
    tie_limit: f64,
) {
    let m = ws.node(next);
    grow(extra, ws.state.len());
    match arrival(ws, extra, m, dir, ng) {
        Arrival::Better => {
            take(ws, extra, m, dir, ng, node, 0);
            stats.generated += 1;
            enqueue(ws, m, ng, estimate.get(next, 0.0), tie_limit);
        }
        Arrival::NewDirection => {
            // An equally good arrival from another side: its successors count too.
            extra[m as usize].dirs |= 1 << dir;
            if ws.state[m as usize].position == NOT_OPEN {
                stats.generated += 1;
                let old = ws.state[m as usize].g;
                enqueue(ws, m, old, estimate.get(next, 0.0), tie_limit);
            }
        }
        Arrival::Covered => {}
    }
}

/// Records that a diagonal jump from `node` along `dir` passed `cell` at cost `g` and turned
/// there (see [`Bound::pass`]): as a node expanded along `dir`, so that a later arrival by the
/// same direction, no better, stops there. False when an arrival as good by `dir`, or a better
/// one, is already known.
fn pass(
    extra: &mut [Extra],
    ws: &mut Workspace,
    estimate: &Estimator,
    node: u32,
    cell: [u32; 3],
    dir: usize,
    g: f64,
) -> bool {
    let Some(m) = ws.existing_node(cell) else {
        return true;
    };
    match arrival(ws, extra, m, dir, g) {
        Arrival::Better => {
            take(ws, extra, m, dir, g, node, 1 << dir);
            let position = ws.state[m as usize].position;
            if position != NOT_OPEN && position != ON_STACK {
                // Queued at its old cost: the key falls with it, so that a direction an equal
                // arrival adds later is expanded at this level, not the old one.
                let h = estimate.get(cell, 0.0);
                ws.open_push(OpenEntry {
                    f: g + h,
                    h: h as f32,
                    node: m,
                });
            }
            true
        }
        Arrival::NewDirection => {
            let e = &mut extra[m as usize];
            e.dirs |= 1 << dir;
            e.done |= 1 << dir;
            true
        }
        Arrival::Covered => false,
    }
}

/// How an arrival at a node compares with what the search has there.
enum Arrival {
    /// Cheaper (beyond rounding): it replaces the node's cost, parent and directions.
    Better,
    /// As cheap, by a direction the node was not reached by yet.
    NewDirection,
    /// Nothing new.
    Covered,
}

/// How reaching node `m` by `dir` at cost `g` compares with its state (fresh pages read as
/// infinitely costly, so their stale `extra` is never looked at).
fn arrival(ws: &Workspace, extra: &[Extra], m: u32, dir: usize, g: f64) -> Arrival {
    let old = ws.state[m as usize].g;
    if g < old * (1.0 - TIE_TOLERANCE) {
        Arrival::Better
    } else if g <= old * (1.0 + TIE_TOLERANCE) && extra[m as usize].dirs & (1 << dir) == 0 {
        Arrival::NewDirection
    } else {
        Arrival::Covered
    }
}

/// Gives node `m` cost `g`, reached from `parent` by `dir` only, with `done` of it expanded.
fn take(
    ws: &mut Workspace,
    extra: &mut [Extra],
    m: u32,
    dir: usize,
    g: f64,
    parent: u32,
    done: u32,
) {
    let state = &mut ws.state[m as usize];
    state.g = g;
    state.meta = dir as u8;
    extra[m as usize] = Extra {
        dirs: 1 << dir,
        done,
        parent,
    };
}
