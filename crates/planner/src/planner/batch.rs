//! Batches of queries on several threads: one planner (so one workspace) per thread, results in
//! input order.

use std::collections::VecDeque;
use std::sync::Arc;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::mpsc;

use dastar_grid::GridIndex;
use nalgebra::Point3;

use super::Planner;
use crate::jps::Jps;
use crate::workspace::Workspace;
use crate::{Endpoint, PlanError, PlannedPath, Result};

impl Planner {
    /// A planner for another thread: the same grid, configuration and components (shared), and
    /// a workspace of its own that grows only with what its searches touch.
    fn helper(&self) -> Planner {
        Planner {
            grid: self.grid.clone(),
            config: self.config,
            moves: self.moves.clone(),
            reach: Arc::clone(&self.reach),
            workspace: Workspace::new(self.grid.dims()),
            helpers: Vec::new(),
            jps: self.jps.as_ref().map(Jps::for_another_thread),
            penalty: self.penalty.clone(),
        }
    }

    /// The number of threads a batch of `queries` runs on when `threads` are asked for: every
    /// core for 0, never more threads than queries, at least 1.
    pub fn batch_threads(threads: usize, queries: usize) -> usize {
        let threads = if threads == 0 {
            std::thread::available_parallelism().map_or(1, std::num::NonZero::get)
        } else {
            threads
        };
        threads.min(queries).max(1)
    }

    /// Plans every `(start, goal)` cell pair of `queries` on `threads` threads (0: every core)
    /// and returns the outcomes in input order, each exactly what [`Planner::plan`] returns for
    /// that query.
    ///
    /// Each thread owns one search workspace, which grows only with what its own searches touch;
    /// the workspaces of the extra threads are kept in the planner for later batches. Queries are
    /// handed out one at a time, so a few slow ones do not hold the others up.
    ///
    /// ```
    /// use dastar_grid::{GridIndex, VoxelGrid};
    /// use dastar_planner::{Planner, PlannerConfig};
    /// use nalgebra::Point3;
    ///
    /// let grid = VoxelGrid::new([20, 20, 5], 1.0, Point3::origin())?;
    /// let mut planner = Planner::new(&grid, PlannerConfig::default())?;
    /// let queries = [
    ///     (GridIndex::new(0, 0, 0), GridIndex::new(19, 19, 4)),
    ///     (GridIndex::new(3, 0, 0), GridIndex::new(3, 40, 0)), // goal outside the grid
    /// ];
    /// let results = planner.plan_many(&queries, 2);
    /// assert_eq!(results[0].as_ref().unwrap().cost, planner.plan(queries[0].0, queries[0].1)?.cost);
    /// assert!(results[1].is_err());
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn plan_many(
        &mut self,
        queries: &[(GridIndex, GridIndex)],
        threads: usize,
    ) -> Vec<Result<PlannedPath>> {
        let mut out = Vec::with_capacity(queries.len());
        self.plan_many_each(queries, threads, |_, result| out.push(result));
        out
    }

    /// As [`Planner::plan_many`] for world points (metres), each converted as
    /// [`Planner::plan_world`] does; a point outside the map fails its own query only.
    pub fn plan_many_world(
        &mut self,
        queries: &[(Point3<f64>, Point3<f64>)],
        threads: usize,
    ) -> Vec<Result<PlannedPath>> {
        let to_cell = |which, p| {
            self.grid
                .world_to_cell(p)
                .map_err(|source| PlanError::BadPoint { which, source })
        };
        let mut out: Vec<Option<Result<PlannedPath>>> = Vec::with_capacity(queries.len());
        let (mut valid, mut at) = (Vec::new(), Vec::new());
        for (index, &(s, g)) in queries.iter().enumerate() {
            match to_cell(Endpoint::Start, s).and_then(|s| Ok((s, to_cell(Endpoint::Goal, g)?))) {
                Ok(cells) => {
                    valid.push(cells);
                    at.push(index);
                    out.push(None);
                }
                Err(e) => out.push(Some(Err(e))),
            }
        }
        self.plan_many_each(&valid, threads, |k, result| out[at[k]] = Some(result));
        // Every valid query's slot has just been filled.
        out.into_iter().flatten().collect()
    }

    /// As [`Planner::plan_many`], handing each outcome to `each` with its query's index, in input
    /// order, as soon as it and every earlier one are done (so output can stream while later
    /// queries are still being searched). `each` runs on the calling thread.
    pub fn plan_many_each(
        &mut self,
        queries: &[(GridIndex, GridIndex)],
        threads: usize,
        mut each: impl FnMut(usize, Result<PlannedPath>),
    ) {
        let threads = Self::batch_threads(threads, queries.len());
        if threads == 1 {
            for (index, &(start, goal)) in queries.iter().enumerate() {
                each(index, self.plan(start, goal));
            }
            return;
        }
        while self.helpers.len() + 1 < threads {
            let helper = self.helper();
            self.helpers.push(helper);
        }
        let Ok(pool) = rayon::ThreadPoolBuilder::new()
            .num_threads(threads - 1)
            .thread_name(|i| format!("dastar-plan-{i}"))
            .build()
        else {
            // No threads to be had: the same results, one by one.
            for (index, &(start, goal)) in queries.iter().enumerate() {
                each(index, self.plan(start, goal));
            }
            return;
        };
        let next = AtomicUsize::new(0);
        let (send, receive) = mpsc::channel::<(usize, Result<PlannedPath>)>();
        let (own, own_jps, helpers) = (&mut self.workspace, &mut self.jps, &mut self.helpers);
        // The calling thread's planner is split off its helpers so both can be lent out; its
        // workspace is swapped into a helper-shaped planner for the duration.
        let mut first = Planner {
            grid: self.grid.clone(),
            config: self.config,
            moves: self.moves.clone(),
            reach: Arc::clone(&self.reach),
            workspace: std::mem::replace(own, Workspace::new([1, 1, 1])),
            helpers: Vec::new(),
            jps: own_jps.take(),
            penalty: self.penalty.clone(),
        };
        pool.in_place_scope(|scope| {
            for planner in helpers.iter_mut().take(threads - 1) {
                let (send, next) = (send.clone(), &next);
                scope.spawn(move |_| {
                    loop {
                        let index = next.fetch_add(1, Ordering::Relaxed);
                        let Some(&(start, goal)) = queries.get(index) else {
                            break;
                        };
                        if send.send((index, planner.plan(start, goal))).is_err() {
                            break;
                        }
                    }
                });
            }
            drop(send);
            // The calling thread searches too (a thread that only waited for results would take
            // turns with the searching ones on every result), and hands out results in order.
            let mut order = InOrder::default();
            loop {
                let index = next.fetch_add(1, Ordering::Relaxed);
                let Some(&(start, goal)) = queries.get(index) else {
                    break;
                };
                order.put(index, first.plan(start, goal), &mut each);
                while let Ok((index, result)) = receive.try_recv() {
                    order.put(index, result, &mut each);
                }
            }
            for (index, result) in receive {
                order.put(index, result, &mut each);
            }
        });
        *own = first.workspace;
        *own_jps = first.jps;
    }
}

/// Results that finish early, held until every earlier one is in.
#[derive(Default)]
struct InOrder {
    /// Slot `i` is query `emitted + i`.
    pending: VecDeque<Option<Result<PlannedPath>>>,
    /// Queries handed out so far.
    emitted: usize,
}

impl InOrder {
    /// Takes query `index`'s result and hands every result now due to `each`.
    fn put(
        &mut self,
        index: usize,
        result: Result<PlannedPath>,
        each: &mut impl FnMut(usize, Result<PlannedPath>),
    ) {
        let slot = index - self.emitted;
        if self.pending.len() <= slot {
            self.pending.resize_with(slot + 1, || None);
        }
        self.pending[slot] = Some(result);
        while let Some(Some(_)) = self.pending.front() {
            if let Some(Some(result)) = self.pending.pop_front() {
                each(self.emitted, result);
            }
            self.emitted += 1;
        }
    }
}

#[cfg(test)]
mod tests {
    use dastar_grid::{GridIndex, VoxelGrid};
    use nalgebra::Point3;
    use rand::{RngExt, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    use crate::{PlanError, Planner, PlannerConfig};

    fn random_grid(seed: u64) -> VoxelGrid {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let dims = [24, 20, 8];
        let occ: Vec<bool> = (0..24 * 20 * 8).map(|_| rng.random_bool(0.25)).collect();
        VoxelGrid::from_occupancy(dims, 0.5, Point3::origin(), &occ).unwrap()
    }

    #[test]
    fn batches_match_one_by_one_queries_in_order() {
        let grid = random_grid(1);
        let mut rng = ChaCha8Rng::seed_from_u64(2);
        let cell = |rng: &mut ChaCha8Rng| {
            GridIndex::new(
                rng.random_range(0..24),
                rng.random_range(0..21), // sometimes outside
                rng.random_range(0..8),
            )
        };
        let queries: Vec<_> = (0..200).map(|_| (cell(&mut rng), cell(&mut rng))).collect();
        for config in [
            PlannerConfig::default(),
            PlannerConfig::paper_density(),
            PlannerConfig::density_aware(),
            PlannerConfig {
                max_expansions: Some(20),
                ..PlannerConfig::default()
            },
        ] {
            let mut single = Planner::new(&grid, config).unwrap();
            let expected: Vec<_> = queries.iter().map(|&(s, g)| single.plan(s, g)).collect();
            let mut batch = Planner::new(&grid, config).unwrap();
            for threads in [1, 2, 3, 0] {
                let got = batch.plan_many(&queries, threads);
                assert_eq!(got.len(), expected.len());
                let mut failures = 0;
                for (g, e) in got.iter().zip(&expected) {
                    match (g, e) {
                        (Ok(g), Ok(e)) => {
                            assert_eq!(g.cells, e.cells);
                            assert_eq!(g.cost.to_bits(), e.cost.to_bits());
                            assert_eq!(g.stats.expanded, e.stats.expanded);
                        }
                        (Err(g), Err(e)) => {
                            failures += 1;
                            assert_eq!(g.to_string(), e.to_string());
                        }
                        other => panic!("{threads} threads: {other:?}"),
                    }
                }
                assert!(
                    failures > 0 && failures < queries.len(),
                    "{failures} failures"
                );
            }
        }
    }

    #[test]
    fn streamed_outcomes_arrive_in_input_order() {
        let grid = VoxelGrid::new([40, 40, 4], 1.0, Point3::origin()).unwrap();
        let mut planner = Planner::new(&grid, PlannerConfig::default()).unwrap();
        // Long queries first, so later short ones finish early on the other thread.
        let queries: Vec<_> = (0..40)
            .map(|i| (GridIndex::new(0, 0, 0), GridIndex::new(39 - i, 39 - i, 3)))
            .collect();
        let mut seen = Vec::new();
        planner.plan_many_each(&queries, 2, |index, result| {
            assert_eq!(result.unwrap().cells.last(), Some(&queries[index].1));
            seen.push(index);
        });
        assert_eq!(seen, (0..40).collect::<Vec<_>>());
    }

    #[test]
    fn world_batches_fail_bad_points_alone() {
        let grid = VoxelGrid::new([10, 10, 3], 1.0, Point3::origin()).unwrap();
        let mut planner = Planner::new(&grid, PlannerConfig::default()).unwrap();
        let p = Point3::new;
        let queries = [
            (p(0.5, 0.5, 0.5), p(9.5, 9.5, 2.5)),
            (p(0.5, 0.5, 0.5), p(f64::NAN, 0.0, 0.0)),
            (p(20.0, 0.5, 0.5), p(1.5, 1.5, 1.5)),
            (p(5.5, 5.5, 0.5), p(1.5, 1.5, 1.5)),
        ];
        let got = planner.plan_many_world(&queries, 2);
        assert!(got[0].is_ok() && got[3].is_ok());
        assert!(matches!(got[1], Err(PlanError::BadPoint { .. })));
        assert!(matches!(got[2], Err(PlanError::BadPoint { .. })));
        assert_eq!(
            got[3].as_ref().unwrap().cells,
            planner
                .plan_world(queries[3].0, queries[3].1)
                .unwrap()
                .cells
        );
    }

    #[test]
    fn helper_workspaces_grow_only_with_their_searches() {
        let grid = VoxelGrid::new([64, 64, 16], 1.0, Point3::origin()).unwrap();
        // A*: its only per-thread state is the workspace. (Jump point search also keeps
        // per-node and forced-neighbour state, bounded too, whose size depends on which thread
        // happened to take which query.)
        let config = PlannerConfig::default().with_algorithm(crate::Algorithm::AStar);
        let mut planner = Planner::new(&grid, config).unwrap();
        let short: Vec<_> = (0..8)
            .map(|i| (GridIndex::new(i, 0, 0), GridIndex::new(i + 2, 2, 1)))
            .collect();
        // One thread running every query: what any one workspace can need for them.
        let mut one = Planner::new(&grid, config).unwrap();
        one.plan_many(&short, 1);
        let single = one.memory_bytes();
        // Which thread takes which query varies from batch to batch, so a workspace may still
        // grow in a later batch, but never past what the queries touch: two workspaces hold at
        // most twice the single one, however many batches run.
        for _ in 0..4 {
            planner.plan_many(&short, 2);
            let now = planner.memory_bytes();
            assert!(
                now <= 2 * single,
                "{now} bytes against {single} for one thread"
            );
            // Far below a workspace that covers the map (16 bytes per cell).
            assert!(now < 64 * 64 * 16 * 16 / 4, "{now} bytes");
        }
    }
}
