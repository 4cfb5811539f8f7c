//! The A* engine.

use std::sync::Arc;
use std::time::Instant;

use dastar_grid::{GridIndex, OutsideCells, VoxelGrid};
use nalgebra::Point3;

use crate::jps::Jps;
use crate::moves::{DIRECTIONS, Move, Neighbourhood, moves};
use crate::penalty::PenaltyLayer;
use crate::reach::Reachability;
use crate::workspace::{
    CLOSED, NO_PARENT, NOT_OPEN, ON_STACK, OpenEntry, UNKNOWN_DENSITY, Workspace,
};
use crate::{
    Algorithm, Endpoint, Heuristic, PenaltyPlacement, PlanError, PlannedPath, PlannerConfig, Result,
};

const SQRT2: f64 = std::f64::consts::SQRT_2;
const SQRT3: f64 = 1.732_050_807_568_877_2;

/// Relative slack under which two `f` values count as a tie: rounding makes `g + h` of nodes
/// on one optimal plateau differ in the last bits. Bounds the cost error at this fraction.
pub(crate) const TIE_TOLERANCE: f64 = 1e-12;

/// `d_obs` per occupied neighbour.
const INV_26: f64 = 1.0 / 26.0;

/// A* and Density-A* over one voxel grid.
///
/// The planner keeps its own (cheap, shared) copy of the grid, the connected components of the
/// free space, and a search workspace that later queries reuse. Plan on the grid the UAV may
/// occupy, that is, with the safety zone already added ([`VoxelGrid::inflate`]).
///
/// ```
/// use dastar_grid::{GridIndex, VoxelGrid};
/// use dastar_planner::{Planner, PlannerConfig};
/// use nalgebra::Point3;
///
/// let mut grid = VoxelGrid::new([10, 10, 3], 1.0, Point3::origin())?;
/// for j in 0..9 {
///     for k in 0..3 {
///         grid.set(GridIndex::new(5, j, k), true)?; // a wall with a gap at j = 9
///     }
/// }
/// let mut planner = Planner::new(&grid, PlannerConfig::default())?;
/// let path = planner.plan(GridIndex::new(0, 0, 0), GridIndex::new(9, 0, 0))?;
/// assert_eq!(path.cells.first(), Some(&GridIndex::new(0, 0, 0)));
/// assert!(path.cells.iter().any(|c| c.i == 5 && c.j == 9));
/// assert!(path.cost > 9.0 * 2.0);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug)]
pub struct Planner {
    grid: VoxelGrid,
    config: PlannerConfig,
    moves: Vec<Move>,
    reach: Arc<Reachability>,
    workspace: Workspace,
    /// Jump point search, when the configuration runs it.
    jps: Option<Jps>,
    /// Cells that cost extra to fly through ([`Planner::with_penalty`]).
    penalty: Option<PenaltyLayer>,
    /// The planners of the extra threads of [`Planner::plan_many`], kept for later batches: each
    /// shares the grid and components and owns its workspace.
    helpers: Vec<Planner>,
}

impl Planner {
    /// A planner for `grid` (cloned cheaply: the occupancy bits are shared).
    ///
    /// Labels the free space's connected components once, so unreachable goals are reported
    /// without a search.
    ///
    /// # Errors
    /// [`PlanError::InvalidConfig`] when `config` does not validate;
    /// [`PlanError::MapTooLarge`] when the search structures for this grid's shape would not be
    /// addressable or would need an absurd allocation (checked before allocating).
    pub fn new(grid: &VoxelGrid, config: PlannerConfig) -> Result<Self> {
        Self::build(grid, config, None)
    }

    /// A planner for `grid` whose steps cost extra in the cells of `penalty` (see
    /// [`PenaltyLayer`]); the penalised cells do not block. `penalty` must lie on the grid's
    /// cells (for a grid with the safety zone added, inflate the layer by the same radius,
    /// [`PenaltyLayer::inflate`]).
    ///
    /// Jump point search assumes every step costs its length, so a penalised planner runs A*:
    /// [`Algorithm::Auto`] picks it, and [`Algorithm::Jps`] is refused. A layer of weight 0
    /// changes no cost and is dropped, leaving the planner of [`Planner::new`].
    ///
    /// # Errors
    /// As [`Planner::new`]; [`PlanError::InvalidConfig`] (field `penalty`) for a layer of
    /// another shape, resolution or origin than `grid`, and (field `algorithm`) for
    /// [`Algorithm::Jps`] with a weight above 0.
    pub fn with_penalty(
        grid: &VoxelGrid,
        config: PlannerConfig,
        penalty: PenaltyLayer,
    ) -> Result<Self> {
        penalty.check_fits(grid)?;
        if penalty.weight_per_m() == 0.0 {
            return Self::build(grid, config, None);
        }
        if config.algorithm == Algorithm::Jps {
            return Err(PlanError::InvalidConfig {
                field: "algorithm",
                reason: "jump point search needs every step to cost its length; a penalty layer needs A* (AStar or Auto)".to_owned(),
            });
        }
        Self::build(grid, config, Some(penalty))
    }

    fn build(
        grid: &VoxelGrid,
        config: PlannerConfig,
        penalty: Option<PenaltyLayer>,
    ) -> Result<Self> {
        config.validate()?;
        Workspace::check_dims(grid.dims())?;
        Reachability::check_dims(grid.dims())?;
        let max_axes = config.connectivity.max_axes();
        let jps = if penalty.is_none() && config.resolved_algorithm() == Algorithm::Jps {
            Jps::check_dims(grid.dims())?;
            Some(Jps::new(grid, max_axes, config.corner_cutting))
        } else {
            None
        };
        Ok(Self {
            grid: grid.clone(),
            config,
            moves: moves(max_axes, config.corner_cutting, grid.resolution_m()),
            reach: Arc::new(Reachability::new(grid, max_axes, config.corner_cutting)),
            workspace: Workspace::new(grid.dims()),
            jps,
            penalty,
            helpers: Vec::new(),
        })
    }

    /// Follows a change of the grid this planner searches: `patch` holds the new occupancy of
    /// the box of cells from `first` (for example [`VoxelGrid::crop`] of a changed grid, or an
    /// occupancy map's [`dastar_grid::occupancy::OccupancyMap::to_voxel_grid_in`], inflated).
    /// Returns the box of cells that changed, or `None` when the patch changes nothing.
    ///
    /// Only that box is written, and only the layers it touches are redone: the free-space
    /// components of the rows that cross it (and, where it may have split a component, searches
    /// around it), and the jump point layouts of the lines around it. Afterwards the planner
    /// equals one built anew on the changed grid, layer for layer, so it plans the same paths
    /// (docs/design.md, decision 19). The density of Density-A* is read from the grid as a
    /// search goes, so it follows by itself. [`Planner::plan_many`]'s extra threads are
    /// dropped, to be made again on the next batch.
    ///
    /// ```
    /// use dastar_grid::{GridIndex, VoxelGrid};
    /// use dastar_planner::{PlanError, Planner, PlannerConfig};
    /// use nalgebra::Point3;
    ///
    /// let grid = VoxelGrid::new([12, 6, 2], 1.0, Point3::origin())?;
    /// let mut planner = Planner::new(&grid, PlannerConfig::default())?;
    /// // A wall across the map at x = 6 cuts the goal off.
    /// let mut wall = VoxelGrid::new([1, 6, 2], 1.0, Point3::new(6.0, 0.0, 0.0))?;
    /// wall.fill_flat_range(0, wall.cell_count(), true);
    /// planner.update(GridIndex::new(6, 0, 0), &wall)?;
    /// let goal = GridIndex::new(11, 0, 0);
    /// assert!(matches!(planner.plan(GridIndex::new(0, 0, 0), goal), Err(PlanError::Unreachable { .. })));
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    ///
    /// # Errors
    /// [`PlanError::PatchMismatch`] when the patch's resolution or origin does not fit the
    /// grid at `first`, [`PlanError::Grid`] when it reaches past the grid.
    pub fn update(
        &mut self,
        first: GridIndex,
        patch: &VoxelGrid,
    ) -> Result<Option<dastar_grid::CellBox>> {
        check_patch(&self.grid, first, patch)?;
        let Some(changed) = self.grid.changed_box(first, patch)? else {
            return Ok(None);
        };
        // The extra threads share the components and layouts; dropping them first lets both be
        // updated in place instead of copied.
        self.helpers.clear();
        let (f, c) = (first.to_array(), changed.first.to_array());
        let from = GridIndex::from([0, 1, 2].map(|a| c[a] - f[a]));
        self.grid.copy_box_from(patch, from, changed)?;
        Arc::make_mut(&mut self.reach).update(&self.grid, changed);
        if let Some(jps) = &mut self.jps {
            jps.update(&self.grid, changed);
        }
        Ok(Some(changed))
    }

    /// The free-space components (runs and labels) and the jump layouts, for comparing an
    /// updated planner with a fresh one.
    #[cfg(test)]
    pub(crate) fn layers(&self) -> (crate::reach::RunLabels, Option<&crate::jps::Layouts>) {
        (self.reach.canonical(), self.jps.as_ref().map(Jps::layouts))
    }

    /// The search this planner runs: [`Algorithm::AStar`] or [`Algorithm::Jps`] (what
    /// [`Algorithm::Auto`] picked for the configuration).
    pub fn algorithm(&self) -> Algorithm {
        if self.jps.is_some() {
            Algorithm::Jps
        } else {
            Algorithm::AStar
        }
    }

    /// The penalty layer the search costs, if any ([`Planner::with_penalty`]).
    pub fn penalty(&self) -> Option<&PenaltyLayer> {
        self.penalty.as_ref()
    }

    /// The grid searched.
    pub fn grid(&self) -> &VoxelGrid {
        &self.grid
    }

    /// The configuration.
    pub fn config(&self) -> &PlannerConfig {
        &self.config
    }

    /// Bytes of heap memory the planner holds beyond the grid: component labels and search
    /// workspaces (its own and those of [`Planner::plan_many`]'s extra threads).
    pub fn memory_bytes(&self) -> usize {
        self.reach.bytes()
            + self.workspace.bytes()
            + self.moves.capacity() * size_of::<Move>()
            + self.jps.as_ref().map_or(0, Jps::bytes)
            + self
                .helpers
                .iter()
                .map(|h| {
                    h.workspace.bytes()
                        + h.moves.capacity() * size_of::<Move>()
                        + h.jps.as_ref().map_or(0, Jps::thread_bytes)
                })
                .sum::<usize>()
    }

    /// The cells one legal step away from `cell` under the planner's connectivity and corner
    /// rule, with each step's length in metres, appended to `out` (cleared first). Empty for a
    /// cell outside the grid or occupied. Lets other search code (or a peer library in a
    /// benchmark) walk exactly the graph this planner searches.
    pub fn successors(&self, cell: GridIndex, out: &mut Vec<(GridIndex, f64)>) {
        out.clear();
        if self.grid.is_occupied(cell) {
            return;
        }
        let hood = Neighbourhood::read(&self.grid, cell.to_array());
        for mv in &self.moves {
            if hood.occupied & mv.required == 0 {
                let next = GridIndex::new(
                    cell.i.wrapping_add_signed(mv.delta[0]),
                    cell.j.wrapping_add_signed(mv.delta[1]),
                    cell.k.wrapping_add_signed(mv.delta[2]),
                );
                out.push((next, mv.length_m));
            }
        }
    }

    /// Plans from the cell containing world point `start` to the one containing `goal`.
    ///
    /// # Errors
    /// [`PlanError::BadPoint`] for a non-finite point or one outside the map, then as
    /// [`Planner::plan`].
    pub fn plan_world(&mut self, start: Point3<f64>, goal: Point3<f64>) -> Result<PlannedPath> {
        let to_cell = |which, p| {
            self.grid
                .world_to_cell(p)
                .map_err(|source| PlanError::BadPoint { which, source })
        };
        let (s, g) = (
            to_cell(Endpoint::Start, start)?,
            to_cell(Endpoint::Goal, goal)?,
        );
        self.plan(s, g)
    }

    /// Plans from cell `start` to cell `goal`.
    ///
    /// # Errors
    /// [`PlanError::OutsideGrid`] or [`PlanError::Blocked`] naming the endpoint and cell,
    /// [`PlanError::Unreachable`] when no path exists (found without searching), and
    /// [`PlanError::BudgetExhausted`] when `max_expansions` runs out.
    pub fn plan(&mut self, start: GridIndex, goal: GridIndex) -> Result<PlannedPath> {
        let mut path = PlannedPath::default();
        self.plan_into(start, goal, &mut path)?;
        Ok(path)
    }

    /// As [`Planner::plan`], writing into `path` and reusing its buffers, so repeated queries
    /// allocate nothing once the workspace and `path` have grown to the largest query.
    ///
    /// # Errors
    /// As [`Planner::plan`]; `path` is left cleared.
    pub fn plan_into(
        &mut self,
        start: GridIndex,
        goal: GridIndex,
        path: &mut PlannedPath,
    ) -> Result<()> {
        let clock = Instant::now();
        path.clear();
        let start_component = self.check_endpoint(Endpoint::Start, start)?;
        let goal_component = self.check_endpoint(Endpoint::Goal, goal)?;
        if start_component != goal_component {
            return Err(PlanError::Unreachable { start, goal });
        }
        if let Some(jps) = &mut self.jps {
            let estimate = Estimator::new(&self.config, self.grid.resolution_m(), goal.to_array());
            let budget = self.config.max_expansions.unwrap_or(u64::MAX);
            let goal_node = jps.search(
                &self.grid,
                &mut self.workspace,
                &estimate,
                start,
                goal,
                budget,
                path,
            )?;
            jps.trace(&self.workspace, goal_node, &mut path.cells);
            self.describe(path);
        } else {
            // Monomorphised apart, so a search without a layer runs no penalty code at all.
            let goal_node = if self.penalty.is_some() {
                self.search::<true>(start, goal, path)?
            } else {
                self.search::<false>(start, goal, path)?
            };
            self.trace(goal_node, path);
        }
        path.stats.elapsed = clock.elapsed();
        Ok(())
    }

    fn check_endpoint(&self, which: Endpoint, cell: GridIndex) -> Result<u32> {
        if !self.grid.contains(cell) {
            return Err(PlanError::OutsideGrid {
                which,
                cell,
                dims: self.grid.dims(),
            });
        }
        self.reach
            .component(cell)
            .ok_or(PlanError::Blocked { which, cell })
    }

    /// Runs A*, with the penalty layer's step costs when `PENALISED`; returns the goal's node.
    #[expect(clippy::too_many_lines, reason = "the A* loop reads best in one piece")]
    fn search<const PENALISED: bool>(
        &mut self,
        start: GridIndex,
        goal: GridIndex,
        path: &mut PlannedPath,
    ) -> Result<u32> {
        let cfg = self.config;
        let res = self.grid.resolution_m();
        let goal = goal.to_array();
        let density_mode = cfg.heuristic == Heuristic::Density;
        let edge_penalties = density_mode && cfg.penalty == PenaltyPlacement::EdgeCost;
        let outside_occupied = cfg.density_outside == OutsideCells::Occupied;
        let budget = cfg.max_expansions.unwrap_or(u64::MAX);
        // Both shortcuts rely on a consistent heuristic (f never drops along an edge); the
        // paper's Eq. 5 is not one, so its search stays plain best-first. A weighted search
        // (weight > 1) skips closed nodes too: without re-expansions its bound still holds.
        let check_closed = !cfg.is_admissible();
        let use_tie_stack = cfg.is_admissible();
        let estimate = Estimator::new(&cfg, res, goal);
        let penalty = self.penalty.as_ref();
        let [nx, ny, _] = self.grid.dims().map(|n| n as usize);
        let flat = |c: [u32; 3]| c[0] as usize + nx * (c[1] as usize + ny * c[2] as usize);
        // Half a step's length times the weight, per penalised end of the step.
        let half_weight = 0.5 * penalty.map_or(0.0, PenaltyLayer::weight_per_m);

        let ws = &mut self.workspace;
        ws.reset();
        let start_node = ws.node(start.to_array());
        ws.state[start_node as usize].g = 0.0;
        let h0 = if density_mode {
            let d = density(
                ws,
                &self.grid,
                start_node,
                start.to_array(),
                outside_occupied,
            );
            estimate.get(start.to_array(), d)
        } else {
            estimate.get(start.to_array(), 0.0)
        };
        ws.open_push(OpenEntry {
            f: h0,
            h: h0 as f32,
            node: start_node,
        });
        path.stats.generated = 1;

        // f of the last node taken off the heap, plus the tie slack: a node generated at or
        // below it would be the heap's next pick anyway, so it goes on the tie stack instead.
        let mut tie_limit = f64::NEG_INFINITY;
        loop {
            let node = if let Some(node) = ws.stack.pop() {
                ws.state[node as usize].position = NOT_OPEN;
                node
            } else if let Some(top) = ws.open_pop() {
                tie_limit = top.f + top.f.abs() * TIE_TOLERANCE;
                top.node
            } else {
                break;
            };
            let n = node as usize;
            ws.state[n].meta |= CLOSED;
            let g = ws.state[n].g;
            let cell = ws.cell(node);
            if cell == goal {
                path.cost = g;
                return Ok(node);
            }
            if path.stats.expanded == budget {
                return Err(PlanError::BudgetExhausted { budget });
            }
            path.stats.expanded += 1;
            let hood = Neighbourhood::read(&self.grid, cell);
            let interior = Workspace::is_page_interior(node);
            let here_penalised =
                PENALISED && penalty.is_some_and(|p| p.is_penalised_flat(flat(cell)));
            for mv in &self.moves {
                if hood.occupied & mv.required != 0 {
                    continue;
                }
                let next = [
                    cell[0].wrapping_add_signed(mv.delta[0]),
                    cell[1].wrapping_add_signed(mv.delta[1]),
                    cell[2].wrapping_add_signed(mv.delta[2]),
                ];
                let m = if interior {
                    node.wrapping_add_signed(mv.page_delta)
                } else {
                    ws.node(next)
                };
                let state = &mut ws.state[m as usize];
                // With a consistent heuristic a closed node's cost is already optimal, so the
                // cost test below rejects it; testing the flag too would only add a branch the
                // CPU cannot predict.
                if check_closed && state.meta & CLOSED != 0 {
                    continue;
                }
                let mut step = mv.length_m;
                let mut d_next = 0.0;
                if density_mode {
                    if state.density == UNKNOWN_DENSITY {
                        state.density = Neighbourhood::read(&self.grid, next)
                            .occupied_neighbours(outside_occupied)
                            as u8;
                    }
                    d_next = f64::from(state.density) * INV_26;
                    if edge_penalties {
                        step += mv.climb_m * cfg.w_alt + cfg.w_obs * d_next;
                    }
                }
                if PENALISED && let Some(p) = penalty {
                    let ends =
                        u32::from(here_penalised) + u32::from(p.is_penalised_flat(flat(next)));
                    step += mv.length_m * half_weight * f64::from(ends);
                }
                let ng = g + step;
                // An improvement must beat rounding: without the slack, closed nodes (whose flag
                // is not tested with a consistent heuristic) reopen on last-bit differences.
                if ng >= state.g * (1.0 - TIE_TOLERANCE) {
                    continue;
                }
                state.g = ng;
                state.meta = mv.direction;
                let position = state.position;
                let h = estimate.get(next, d_next);
                let f = ng + h;
                path.stats.generated += 1;
                if use_tie_stack && position == NOT_OPEN && f <= tie_limit {
                    state.position = ON_STACK;
                    ws.stack.push(m);
                } else if position != ON_STACK {
                    ws.open_push(OpenEntry {
                        f,
                        h: h as f32,
                        node: m,
                    });
                }
            }
        }
        // Components said the goal is reachable; an empty open list would contradict that.
        debug_assert!(false, "open list exhausted between connected cells");
        Err(PlanError::Unreachable {
            start,
            goal: GridIndex::from(goal),
        })
    }

    /// Fills `path` by walking parent directions back from the goal.
    fn trace(&self, goal_node: u32, path: &mut PlannedPath) {
        let ws = &self.workspace;
        let mut cell = ws.cell(goal_node);
        let mut node = goal_node;
        loop {
            path.cells.push(GridIndex::from(cell));
            let parent = ws.state[node as usize].meta & !CLOSED;
            if parent == NO_PARENT {
                break;
            }
            let d = DIRECTIONS[parent as usize];
            cell = [
                cell[0].wrapping_add_signed(-d[0]),
                cell[1].wrapping_add_signed(-d[1]),
                cell[2].wrapping_add_signed(-d[2]),
            ];
            let Some(n) = ws.existing_node(cell) else {
                debug_assert!(false, "parent of a reached node has no state");
                break;
            };
            node = n;
        }
        path.cells.reverse();
        self.describe(path);
    }

    /// Fills in the length, points and densities of `path.cells`.
    fn describe(&self, path: &mut PlannedPath) {
        let outside_occupied = self.config.density_outside == OutsideCells::Occupied;
        let res = self.grid.resolution_m();
        for w in path.cells.windows(2) {
            let axes = u32::from(w[0].i != w[1].i)
                + u32::from(w[0].j != w[1].j)
                + u32::from(w[0].k != w[1].k);
            path.length_m += f64::from(axes).sqrt() * res;
        }
        for &c in &path.cells {
            path.points.push(self.grid.cell_center_unchecked(c));
            let hood = Neighbourhood::read(&self.grid, c.to_array());
            path.d_obs
                .push(f64::from(hood.occupied_neighbours(outside_occupied)) / 26.0);
        }
    }
}

/// [`PlanError::PatchMismatch`] unless `patch` has the resolution of `grid` and its origin at
/// the corner of cell `first` (to a billionth of a cell, or of the coordinate).
pub(crate) fn check_patch(grid: &VoxelGrid, first: GridIndex, patch: &VoxelGrid) -> Result<()> {
    let res = grid.resolution_m();
    let expected = grid.origin() + nalgebra::Vector3::from(first.to_array().map(f64::from)) * res;
    let tolerance = (1e-9 * res).max(1e-12 * expected.coords.amax());
    if (patch.resolution_m() - res).abs() > 1e-9 * res
        || (patch.origin() - expected).amax() > tolerance
    {
        return Err(PlanError::PatchMismatch {
            first,
            resolution_m: res,
            patch_resolution_m: patch.resolution_m(),
            expected_origin: expected.coords.into(),
            patch_origin: patch.origin().coords.into(),
        });
    }
    Ok(())
}

/// The occupied-neighbour share of `node` at `cell`, cached in the workspace.
#[inline]
fn density(
    ws: &mut Workspace,
    grid: &VoxelGrid,
    node: u32,
    cell: [u32; 3],
    outside_occupied: bool,
) -> f64 {
    let slot = &mut ws.state[node as usize].density;
    if *slot == UNKNOWN_DENSITY {
        *slot = Neighbourhood::read(grid, cell).occupied_neighbours(outside_occupied) as u8;
    }
    f64::from(*slot) / 26.0
}

/// The heuristic of a configuration, towards a fixed goal.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Estimator {
    heuristic: Heuristic,
    penalty: PenaltyPlacement,
    six: bool,
    res: f64,
    w_alt: f64,
    w_obs: f64,
    weight: f64,
    goal: [u32; 3],
}

impl Estimator {
    pub(crate) fn new(cfg: &PlannerConfig, res: f64, goal: [u32; 3]) -> Self {
        Self {
            heuristic: cfg.heuristic,
            penalty: cfg.penalty,
            six: cfg.connectivity.max_axes() == 1,
            res,
            w_alt: cfg.w_alt,
            w_obs: cfg.w_obs,
            weight: cfg.weight,
            goal,
        }
    }

    /// `weight·h` at `cell`, whose density is `d_obs` (used by the paper's Density mode only).
    /// A weight of 1 multiplies exactly, so unweighted searches are unchanged bit for bit.
    #[inline]
    pub(crate) fn get(&self, cell: [u32; 3], d_obs: f64) -> f64 {
        self.weight * self.unweighted(cell, d_obs)
    }

    /// `h` at `cell`, whose density is `d_obs`.
    #[inline]
    fn unweighted(&self, cell: [u32; 3], d_obs: f64) -> f64 {
        let d = [0, 1, 2].map(|a| f64::from(cell[a].abs_diff(self.goal[a])));
        let cells = match self.heuristic {
            Heuristic::Euclidean => (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt(),
            Heuristic::Manhattan => d[0] + d[1] + d[2],
            Heuristic::Chebyshev => d[0].max(d[1]).max(d[2]),
            Heuristic::Octile => octile(d),
            Heuristic::Density => match self.penalty {
                // Eq. 5 as printed: Chebyshev base, penalties in the estimate.
                PenaltyPlacement::Heuristic => {
                    return (d[0].max(d[1]).max(d[2]) + self.w_alt * d[2]) * self.res
                        + self.w_obs * d_obs;
                }
                // Consistent for edge costs length + w_alt·|Δz| + w_obs·d_obs(next).
                PenaltyPlacement::EdgeCost => {
                    let base = if self.six {
                        d[0] + d[1] + d[2]
                    } else {
                        octile(d)
                    };
                    base + self.w_alt * d[2]
                }
            },
        };
        cells * self.res
    }
}

/// Obstacle-free 26-connected distance in cells.
#[inline]
fn octile(d: [f64; 3]) -> f64 {
    let (lo, hi) = (d[0].min(d[1]), d[0].max(d[1]));
    let (min, mid, max) = if d[2] <= lo {
        (d[2], lo, hi)
    } else if d[2] <= hi {
        (lo, d[2], hi)
    } else {
        (lo, hi, d[2])
    };
    (SQRT3 - SQRT2) * min + (SQRT2 - 1.0) * mid + max
}

mod batch;
#[cfg(test)]
mod penalty_tests;
#[cfg(test)]
mod tests;
