//! The search's queue entries.

use std::cmp::Ordering;

use super::lattice::Vertex;

/// What a queue entry stands for.
#[derive(Clone, Copy, Debug)]
pub(super) enum Item {
    /// A move from a state, not yet evaluated; `clear` when it is known to keep the UAV radius
    /// from the obstacles.
    Move {
        from: usize,
        to: Vertex,
        clear: bool,
    },
    /// A state reached.
    State(usize),
}

/// A queue entry: ordered by `f`, then by `h` (deeper first), then by insertion.
#[derive(Clone, Copy, Debug)]
pub(super) struct Queued {
    pub f: f64,
    pub h: f64,
    pub tie: u64,
    pub item: Item,
}

impl PartialEq for Queued {
    fn eq(&self, other: &Self) -> bool {
        self.cmp(other) == Ordering::Equal
    }
}

impl Eq for Queued {}

impl PartialOrd for Queued {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}

impl Ord for Queued {
    fn cmp(&self, other: &Self) -> Ordering {
        self.f
            .total_cmp(&other.f)
            .then(self.h.total_cmp(&other.h))
            .then(self.tie.cmp(&other.tie))
    }
}
