//! Following a changed grid: [`Reachability::update`] rewrites the rows that cross a box of
//! changed cells and relabels only the components that touch it.
//!
//! Rows outside the box keep their runs, and a path that avoids the box's rows existed before
//! the change, so:
//!
//! - a component without runs in the box's rows (*intact*) is still connected, with its label;
//! - two cells of *different* old components are joined only through the box's rows;
//! - a component with runs there (*suspect*) may have split: each of its pieces outside the box
//!   has a run in the *shell*, the rows next to the box's rows.
//!
//! The update unions the runs of the box's rows and the shell (the *zone*) locally, joins the
//! sets that share an intact component, and where a suspect component's runs lie in several
//! sets, runs one breadth-first search per set through the runs outside the zone, taking turns,
//! until the sets meet or all but one have run out (those are whole components, every run
//! seen). The work is the zone plus the searches, which stop once the pieces meet (around the
//! box in open space) or once the smaller side of a real split is exhausted.
//!
//! Labels stay canonical (the smallest flat index of the component): a finished set's label is
//! its smallest cell; an open set's is the smallest of its own cells and of the old labels it
//! still holds; where an old label's cell has left the set (now occupied or split off), the runs
//! after it are read in flat order up to the best candidate, which is the only work that can
//! reach beyond the change (it ends at the component's next cell).

use std::collections::VecDeque;
use std::hash::{BuildHasherDefault, Hasher};

use dastar_grid::{CellBox, VoxelGrid};

use super::{Reachability, Run, Slot, find, scan_row, union};

/// Maps keyed by pool indices and component ids: one multiply per key instead of `SipHash`
/// (the keys are ours, not an attacker's).
type HashMap<K, V> = std::collections::HashMap<K, V, BuildHasherDefault<IdHasher>>;
/// Sets of component ids, hashed as [`HashMap`].
type HashSet<K> = std::collections::HashSet<K, BuildHasherDefault<IdHasher>>;

/// Fibonacci hashing of one integer key.
#[derive(Default)]
struct IdHasher(u64);

impl Hasher for IdHasher {
    fn finish(&self) -> u64 {
        self.0
    }

    fn write(&mut self, bytes: &[u8]) {
        for &b in bytes {
            self.write_u64(u64::from(b));
        }
    }

    fn write_u32(&mut self, v: u32) {
        self.write_u64(u64::from(v));
    }

    fn write_u64(&mut self, v: u64) {
        // Both halves of the product mix every key bit into the bucket and control bits.
        self.0 = (self.0 ^ v)
            .wrapping_mul(0x9E37_79B9_7F4A_7C15)
            .rotate_left(32);
    }
}

/// Component id of a run not labelled yet.
const UNLABELLED: u32 = u32::MAX;

/// Spare runs a moved row's slot gets, so a row that grows by one run does not move again.
const SLOT_SPARE: u32 = 2;

/// The local union-find over the zone's runs and the runs the searches visit.
struct Local {
    /// Pool index → node.
    node_of: HashMap<u32, u32>,
    /// Pool index and row of each node.
    nodes: Vec<(u32, usize)>,
    forest: Vec<u32>,
    /// At a set's root: the old root ids of the components its shell runs belonged to.
    ids: Vec<Vec<u32>>,
    /// At a set's root: the runs its search has yet to expand, with their rows.
    frontier: Vec<VecDeque<(u32, usize)>>,
}

impl Local {
    fn add(&mut self, pool: u32, row: usize) -> u32 {
        let n = self.nodes.len() as u32;
        self.node_of.insert(pool, n);
        self.nodes.push((pool, row));
        self.forest.push(n);
        self.ids.push(Vec::new());
        self.frontier.push(VecDeque::new());
        n
    }

    fn root(&mut self, n: u32) -> u32 {
        find(&mut self.forest, n)
    }

    /// Joins two sets, moving the loser's ids and frontier to the new root.
    fn merge(&mut self, a: u32, b: u32) -> u32 {
        let (ra, rb) = (self.root(a), self.root(b));
        if ra == rb {
            return ra;
        }
        let root = union(&mut self.forest, ra, rb);
        let loser = if root == ra { rb } else { ra };
        let ids = std::mem::take(&mut self.ids[loser as usize]);
        self.ids[root as usize].extend(ids);
        let mut moved = std::mem::take(&mut self.frontier[loser as usize]);
        let kept = &mut self.frontier[root as usize];
        if moved.len() > kept.len() {
            std::mem::swap(&mut moved, kept);
        }
        kept.extend(moved);
        root
    }
}

impl Reachability {
    /// Follows `grid` after the cells of `bx` changed (and nothing else since this labelling
    /// was made or last updated): afterwards the runs and labels equal those of
    /// [`Reachability::new`] on `grid`.
    pub fn update(&mut self, grid: &VoxelGrid, bx: CellBox) {
        debug_assert_eq!(grid.dims(), self.dims, "a labelling follows one grid shape");
        if bx.is_empty() {
            return;
        }
        let [_, ny, nz] = self.dims;
        let (f, e) = (bx.first.to_array(), bx.end());
        let region = (f[1]..e[1], f[2]..e[2]);
        let zone = (
            f[1].saturating_sub(1)..(e[1] + 1).min(ny),
            f[2].saturating_sub(1)..(e[2] + 1).min(nz),
        );
        let row_of = |j: u32, k: u32| j as usize + ny as usize * k as usize;
        let jk = |row: usize| ((row % ny as usize) as u32, (row / ny as usize) as u32);

        let mut suspect = HashSet::default();
        let mut fresh = Vec::new();
        for k in region.1.clone() {
            for j in region.0.clone() {
                let r = row_of(j, k);
                let s = self.rows[r];
                for p in s.start..s.start + s.len {
                    suspect.insert(self.root(self.comp[p as usize]));
                }
                fresh.clear();
                scan_row(grid, r, &mut fresh);
                self.write_row(r, &fresh);
            }
        }

        // The zone's runs, and as many again for the searches, without rehashing.
        let zone_runs: usize = zone
            .1
            .clone()
            .flat_map(|k| zone.0.clone().map(move |j| row_of(j, k)))
            .map(|r| self.rows[r].len as usize)
            .sum();
        let capacity = 2 * zone_runs;
        let mut local = Local {
            node_of: HashMap::with_capacity_and_hasher(capacity, BuildHasherDefault::default()),
            nodes: Vec::with_capacity(capacity),
            forest: Vec::with_capacity(capacity),
            ids: Vec::with_capacity(capacity),
            frontier: Vec::with_capacity(capacity),
        };
        for k in zone.1.clone() {
            for j in zone.0.clone() {
                let r = row_of(j, k);
                let s = self.rows[r];
                for p in s.start..s.start + s.len {
                    local.add(p, r);
                }
            }
        }
        for k in zone.1.clone() {
            for j in zone.0.clone() {
                let r = row_of(j, k);
                for &(dj, dk) in self.forward_offsets() {
                    let Some(other) = self.offset_row(r, dj, dk) else {
                        continue;
                    };
                    let (j2, k2) = jk(other);
                    if zone.0.contains(&j2) && zone.1.contains(&k2) {
                        self.for_each_touching_pair(r, other, |a, b| {
                            let (na, nb) = (local.node_of[&a], local.node_of[&b]);
                            local.merge(na, nb);
                        });
                    }
                }
            }
        }
        // Shell runs: sets sharing an intact component are one; suspect runs seed the searches.
        let mut holder_of_intact = HashMap::default();
        for n in 0..local.nodes.len() as u32 {
            let (pool, row) = local.nodes[n as usize];
            let (j, k) = jk(row);
            if region.0.contains(&j) && region.1.contains(&k) {
                continue;
            }
            let id = self.root(self.comp[pool as usize]);
            let set = if suspect.contains(&id) {
                let set = local.root(n);
                local.frontier[set as usize].push_back((pool, row));
                set
            } else {
                let first = *holder_of_intact.entry(id).or_insert(n);
                local.merge(first, n)
            };
            local.ids[set as usize].push(id);
        }
        self.search(&mut local, &suspect);
        self.relabel(&mut local, &suspect);
        if self.runs.len() > 2 * self.live_runs + 1024
            || self.parent.len() > 2 * self.compact_ids + 1024
        {
            self.compact();
        }
    }

    /// Runs the sets' searches, in turns, until no suspect component is held by two sets that
    /// can still grow.
    fn search(&self, local: &mut Local, suspect: &HashSet<u32>) {
        let mut neighbours = Vec::new();
        loop {
            // Sets that can grow and share a suspect component with another such set.
            let mut roots: Vec<u32> = (0..local.nodes.len() as u32)
                .filter(|&n| {
                    local.forest[n as usize] == n && !local.frontier[n as usize].is_empty()
                })
                .collect();
            roots.sort_unstable();
            let mut holder = HashMap::default();
            let mut conflicted = HashSet::default();
            for &r in &roots {
                for &id in &local.ids[r as usize] {
                    if !suspect.contains(&id) {
                        continue;
                    }
                    let h = *holder.entry(id).or_insert(r);
                    if h != r {
                        conflicted.insert(h);
                        conflicted.insert(r);
                    }
                }
            }
            if conflicted.is_empty() {
                return;
            }
            let mut turn: Vec<u32> = conflicted.into_iter().collect();
            turn.sort_unstable();
            'turns: loop {
                for &set in &turn {
                    let Some((pool, row)) = local.frontier[set as usize].pop_front() else {
                        break 'turns; // a whole component: the conflicts change
                    };
                    neighbours.clear();
                    self.for_each_neighbour(row, self.runs[pool as usize], |r, q| {
                        neighbours.push((r, q));
                    });
                    let (mut met, mut set) = (false, set);
                    for &(r, q) in &neighbours {
                        if let Some(&m) = local.node_of.get(&q) {
                            if local.root(m) != set {
                                set = local.merge(m, set);
                                met = true;
                            }
                        } else {
                            let n = local.add(q, r);
                            local.forest[n as usize] = set;
                            local.frontier[set as usize].push_back((q, r));
                        }
                    }
                    if met {
                        break 'turns;
                    }
                }
            }
        }
    }

    /// Gives every set its canonical label and its runs their component id.
    fn relabel(&mut self, local: &mut Local, suspect: &HashSet<u32>) {
        let set_of: Vec<u32> = (0..local.nodes.len() as u32)
            .map(|n| local.root(n))
            .collect();
        // Per set: the old components whose unseen runs belong to it, and its smallest cell.
        let mut open: HashMap<u32, Vec<u32>> = HashMap::default();
        let mut smallest: HashMap<u32, u32> = HashMap::default();
        for (n, &(pool, row)) in local.nodes.iter().enumerate() {
            let set = set_of[n];
            let cell = self.flat(row, self.runs[pool as usize].x0);
            let s = smallest.entry(set).or_insert(cell);
            *s = (*s).min(cell);
            if set == n as u32 {
                let growing = !local.frontier[n].is_empty();
                let mut ids: Vec<u32> = local.ids[n]
                    .iter()
                    .copied()
                    .filter(|id| growing || !suspect.contains(id))
                    .collect();
                ids.sort_unstable();
                ids.dedup();
                open.insert(set, ids);
            }
        }
        let member = |me: &Self, pool: u32, set: u32, ids: &[u32]| match local.node_of.get(&pool) {
            Some(&n) => set_of[n as usize] == set,
            None => ids.binary_search(&me.root(me.comp[pool as usize])).is_ok(),
        };
        let mut labels = Vec::with_capacity(open.len());
        let mut sets: Vec<u32> = open.keys().copied().collect();
        sets.sort_unstable();
        for &set in &sets {
            let ids = &open[&set];
            let mut best = smallest[&set];
            let mut lost = Vec::new();
            for &id in ids {
                let l = self.label[id as usize];
                let here = !suspect.contains(&id)
                    || self
                        .run_at_flat(l)
                        .is_some_and(|p| member(self, p, set, ids));
                if here {
                    best = best.min(l);
                } else {
                    lost.push(l);
                }
            }
            // Where an old smallest cell left, the component's cells after it are unseen:
            // read the runs after it in flat order, up to the best candidate.
            for l in lost {
                if l < best {
                    best = self.first_member_after(l, best, |me, p| member(me, p, set, ids));
                }
            }
            labels.push(best);
        }
        // A set that holds old components takes the first one's id (the others join it);
        // a whole component found anew gets a fresh id.
        let mut id_of =
            HashMap::with_capacity_and_hasher(sets.len(), BuildHasherDefault::default());
        for (&set, &best) in sets.iter().zip(&labels) {
            let id = if let Some((&first, rest)) = open[&set].split_first() {
                for &other in rest {
                    self.parent[other as usize] = first;
                }
                first
            } else {
                self.parent.push(self.parent.len() as u32);
                self.label.push(0);
                self.parent.len() as u32 - 1
            };
            self.label[id as usize] = best;
            id_of.insert(set, id);
        }
        for (n, &(pool, _)) in local.nodes.iter().enumerate() {
            self.comp[pool as usize] = id_of[&set_of[n]];
        }
    }

    /// The pool index of the run holding flat cell `flat`, if it is free.
    fn run_at_flat(&self, flat: u32) -> Option<u32> {
        let nx = self.dims[0] as usize;
        self.run_at(flat as usize / nx, (flat as usize % nx) as u32)
    }

    /// The smallest flat index after `after` and below `bound` of a cell whose run satisfies
    /// `member`, or `bound`.
    fn first_member_after(
        &self,
        after: u32,
        bound: u32,
        member: impl Fn(&Self, u32) -> bool,
    ) -> u32 {
        let nx = self.dims[0] as usize;
        let mut row = after as usize / nx;
        let mut from = (after as usize % nx) as u32 + 1;
        while row < self.rows.len() && self.flat(row, 0) < bound {
            let start = self.rows[row].start;
            for (n, run) in self.row_runs(row).iter().enumerate() {
                if run.x1 <= from {
                    continue;
                }
                let cell = self.flat(row, run.x0.max(from));
                if cell >= bound {
                    return bound;
                }
                if member(self, start + n as u32) {
                    return cell;
                }
            }
            row += 1;
            from = 0;
        }
        bound
    }

    /// Writes `fresh` as the runs of row `row`, unlabelled, in its slot or at the pool's end.
    fn write_row(&mut self, row: usize, fresh: &[Run]) {
        let mut slot = self.rows[row];
        let len = fresh.len() as u32;
        self.live_runs = self.live_runs + fresh.len() - slot.len as usize;
        if len > slot.cap {
            slot = Slot {
                start: self.runs.len() as u32,
                len,
                cap: len + SLOT_SPARE,
            };
            let spare = Run { x0: 0, x1: 0 };
            self.runs
                .resize(self.runs.len() + (len + SLOT_SPARE) as usize, spare);
            self.comp.resize(self.runs.len(), UNLABELLED);
        }
        slot.len = len;
        let s = slot.start as usize;
        self.runs[s..s + fresh.len()].copy_from_slice(fresh);
        self.comp[s..s + fresh.len()].fill(UNLABELLED);
        self.rows[row] = slot;
    }

    /// Rewrites the pool in row order without dead slots, and the ids densely, roots only.
    fn compact(&mut self) {
        let mut runs = Vec::with_capacity(self.live_runs);
        let mut comp = Vec::with_capacity(self.live_runs);
        let mut dense = HashMap::default();
        let (mut parent, mut label) = (Vec::new(), Vec::new());
        for r in 0..self.rows.len() {
            let slot = self.rows[r];
            let start = runs.len() as u32;
            for p in slot.start..slot.start + slot.len {
                let root = self.root(self.comp[p as usize]);
                let id = *dense.entry(root).or_insert_with(|| {
                    parent.push(parent.len() as u32);
                    label.push(self.label[root as usize]);
                    parent.len() as u32 - 1
                });
                runs.push(self.runs[p as usize]);
                comp.push(id);
            }
            self.rows[r] = Slot {
                start,
                len: slot.len,
                cap: slot.len,
            };
        }
        (self.runs, self.comp, self.parent, self.label) = (runs, comp, parent, label);
        self.compact_ids = self.parent.len();
    }
}
