//! The canonical ordering of jump point search: which moves may follow a move, derived from the
//! move set itself rather than written out by hand.
//!
//! A path's moves are ordered by the key `(−axes, direction index)`, and paths of one length by
//! the lexicographic order of their keys: diagonal first. A transition "arrive at `u` by `d`,
//! leave by `e`" is *dominated* when a legal path from `u − d` to `u + e` inside `u`'s 3×3×3
//! neighbourhood (a *witness*) is strictly shorter, or has two moves of the same length and a
//! smaller key sequence. Among the optimal paths to a goal, the lexicographically least one
//! contains no dominated transition: replacing one by its witness would give an optimal path
//! that is smaller still (two moves of equal total length have the same kinds, because 1, √2 and
//! √3 are rationally independent, so a tie keeps the number of moves). Searching only the
//! transitions that are not dominated therefore keeps an optimal path.
//!
//! A transition without any witness is *natural*: it is never dominated. The others are
//! *forced* where every witness is blocked. With 26-connectivity this reproduces Nobes et al.'s
//! diagonal-first rule: a straight move has 1 natural successor, a 2D diagonal 3, a 3D diagonal
//! 7. Witnesses only ever make the search prune less when they are missing, never more, so the
//! enumeration below needs to be sound (every witness a real legal path), not complete.

use std::sync::OnceLock;

use crate::moves::{CENTRE, DIRECTIONS, bit, moves};

/// Number of step directions.
pub(crate) const DIRS: usize = 26;

/// The rules of one connectivity and corner rule.
#[derive(Debug)]
pub(crate) struct Rules {
    /// Neighbourhood cells each direction's step needs free (`u32::MAX` for a direction the
    /// connectivity does not have, so it is never legal).
    pub required: [u32; DIRS],
    /// Directions the connectivity has.
    pub available: u32,
    /// Per incoming direction, the natural successors (the direction itself included).
    pub natural: [u32; DIRS],
    /// Per incoming direction, the natural successors other than the direction itself: the
    /// sub-jumps a jump along it makes at every cell.
    pub sub: [u32; DIRS],
    /// Where a straight jump can have forced successors.
    pub stops: Stops,
    /// Per incoming direction, the successors that are forced where all their witnesses are
    /// blocked: `(direction, range into witnesses)`.
    candidates: [Vec<(u8, u32, u32)>; DIRS],
    /// Witness masks: the cells a witness path needs free.
    witnesses: Vec<u32>,
}

/// The cells of a straight jump where something can be forced: those whose 3×3 cross-section
/// differs from a neighbour's along the jump. Elsewhere the jump passes on.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Stops {
    /// Cells that differ from the cell behind them. The strict rule, and any rule without
    /// diagonal moves: a move is forced past an obstacle the jump has just passed, as in
    /// Nobes et al.
    Behind,
    /// Cells that differ from the cell behind or the cell ahead. With corner cutting a move
    /// is also forced by an obstacle beside the cell next to one beyond, as in 2D JPS.
    BehindOrAhead,
}

/// log2 of the number of [`ForcedCache`] slots.
const CACHE_BITS: u32 = 16;

/// A direct-mapped cache of [`Rules::forced`]: the same few neighbourhood shapes recur
/// all over a map, and a lookup is cheaper than testing every witness.
#[derive(Debug)]
pub(crate) struct ForcedCache {
    /// `occupied | dir << 27` of each slot (`u32::MAX` when empty: no direction is 31).
    keys: Vec<u32>,
    values: Vec<u32>,
}

impl ForcedCache {
    /// An empty cache.
    pub fn new() -> Self {
        Self {
            keys: vec![u32::MAX; 1 << CACHE_BITS],
            values: vec![0; 1 << CACHE_BITS],
        }
    }

    /// Heap bytes held.
    pub fn bytes(&self) -> usize {
        (self.keys.capacity() + self.values.capacity()) * 4
    }

    /// [`Rules::forced`] through the cache.
    #[inline]
    pub fn forced(&mut self, rules: &Rules, dir: usize, occupied: u32) -> u32 {
        if occupied == 0 {
            return 0; // every witness is free
        }
        let key = occupied | (dir as u32) << 27;
        let slot = (key.wrapping_mul(0x9E37_79B1) >> (32 - CACHE_BITS)) as usize;
        if self.keys[slot] == key {
            return self.values[slot];
        }
        let value = rules.forced(dir, occupied);
        self.keys[slot] = key;
        self.values[slot] = value;
        value
    }
}

/// A move's key in the canonical order: more axes first, then the direction index.
fn key(dir: usize) -> (i32, usize) {
    let axes = DIRECTIONS[dir].iter().filter(|&&v| v != 0).count() as i32;
    (-axes, dir)
}

/// Move counts by kind (straight, 2D diagonal, 3D diagonal): equal counts are equal lengths.
type Kinds = [u8; 3];

fn kinds_of(dir: usize) -> Kinds {
    let mut k = [0; 3];
    k[DIRECTIONS[dir].iter().filter(|&&v| v != 0).count() - 1] = 1;
    k
}

fn add(a: Kinds, b: Kinds) -> Kinds {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}

fn length(k: Kinds) -> f64 {
    f64::from(k[0]) + f64::from(k[1]) * 2f64.sqrt() + f64::from(k[2]) * 3f64.sqrt()
}

/// The bits of the neighbourhood cells a step by `dir` from offset `from` needs free, or `None`
/// when the step leaves the 3×3×3 neighbourhood.
fn step_mask(rel_required: &[u32; DIRS], from: [i32; 3], dir: usize) -> Option<u32> {
    let d = DIRECTIONS[dir];
    let to = [from[0] + d[0], from[1] + d[1], from[2] + d[2]];
    if to.iter().any(|v| v.abs() > 1) {
        return None;
    }
    // Translate the step's mask (relative to its own source) to `from`.
    let mut mask = 0;
    let rel = rel_required[dir];
    for dz in -1..=1 {
        for dy in -1..=1 {
            for dx in -1..=1 {
                if rel & bit(dx, dy, dz) != 0 {
                    let c = [from[0] + dx, from[1] + dy, from[2] + dz];
                    if c.iter().any(|v| v.abs() > 1) {
                        return None;
                    }
                    mask |= bit(c[0], c[1], c[2]);
                }
            }
        }
    }
    Some(mask)
}

impl Rules {
    /// The rules for steps changing at most `max_axes` coordinates under the corner rule.
    pub fn get(max_axes: u32, corner_cutting: bool) -> &'static Self {
        static CACHE: [OnceLock<Rules>; 6] = [const { OnceLock::new() }; 6];
        let slot = (max_axes.clamp(1, 3) as usize - 1) * 2 + usize::from(corner_cutting);
        CACHE[slot].get_or_init(|| Self::build(max_axes, corner_cutting))
    }

    fn build(max_axes: u32, corner_cutting: bool) -> Self {
        let mut required = [u32::MAX; DIRS];
        let mut available = 0;
        for mv in moves(max_axes, corner_cutting, 1.0) {
            required[mv.direction as usize] = mv.required;
            available |= 1 << mv.direction;
        }
        let mut natural = [0; DIRS];
        let mut candidates: [Vec<(u8, u32, u32)>; DIRS] = Default::default();
        let mut witnesses = Vec::new();
        for d in (0..DIRS).filter(|&d| available & (1 << d) != 0) {
            for e in (0..DIRS).filter(|&e| available & (1 << e) != 0) {
                let de = DIRECTIONS[d];
                let ee = DIRECTIONS[e];
                if (0..3).all(|a| de[a] + ee[a] == 0) {
                    continue; // straight back to where we came from: never useful
                }
                let found = witnesses_of(&required, available, d, e);
                if found.is_empty() {
                    natural[d] |= 1 << e;
                } else {
                    let first = witnesses.len() as u32;
                    witnesses.extend(found);
                    candidates[d].push((e as u8, first, witnesses.len() as u32));
                }
            }
        }
        let sub = std::array::from_fn(|d| natural[d] & !(1 << d));
        // The tests check both cases against the forced rules on every neighbourhood.
        let stops = if corner_cutting && max_axes > 1 {
            Stops::BehindOrAhead
        } else {
            Stops::Behind
        };
        Self {
            required,
            available,
            natural,
            sub,
            stops,
            candidates,
            witnesses,
        }
    }

    /// The forced successors of a cell entered by `dir` whose neighbourhood has `occupied`
    /// cells: legal, not natural, every witness blocked.
    #[inline]
    pub fn forced(&self, dir: usize, occupied: u32) -> u32 {
        let mut out = 0;
        for &(e, first, last) in &self.candidates[dir] {
            if occupied & self.required[e as usize] == 0
                && self.witnesses[first as usize..last as usize]
                    .iter()
                    .all(|&w| occupied & w != 0)
            {
                out |= 1 << e;
            }
        }
        out
    }
}

/// Every minimal witness against the transition `d` then `e` (see the module docs), as masks of
/// the neighbourhood cells it needs free.
fn witnesses_of(required: &[u32; DIRS], available: u32, d: usize, e: usize) -> Vec<u32> {
    let p = DIRECTIONS[d].map(|v| -v);
    let m = DIRECTIONS[e];
    let budget = add(kinds_of(d), kinds_of(e));
    let limit = length(budget) - 1e-9;
    let mut found = Vec::new();
    // Depth-first over paths of at most 3 moves from p (longer ones cannot be shorter than two
    // moves of at most √3 each).
    let mut stack: Vec<([i32; 3], u32, Kinds, Vec<usize>)> = vec![(p, 0, [0; 3], Vec::new())];
    while let Some((at, mask, kinds, moves_so_far)) = stack.pop() {
        if !moves_so_far.is_empty() && at == m {
            let shorter = length(kinds) < limit;
            let tie = kinds == budget
                && moves_so_far.len() == 2
                && (key(moves_so_far[0]), key(moves_so_far[1])) < (key(d), key(e));
            if shorter || tie {
                found.push(mask);
            }
            continue;
        }
        if moves_so_far.len() == 3 {
            continue;
        }
        for q in (0..DIRS).filter(|&q| available & (1 << q) != 0) {
            let next_kinds = add(kinds, kinds_of(q));
            if length(next_kinds) > length(budget) + 1e-9 {
                continue;
            }
            let Some(step) = step_mask(required, at, q) else {
                continue;
            };
            let dq = DIRECTIONS[q];
            let next = [at[0] + dq[0], at[1] + dq[1], at[2] + dq[2]];
            let mut path = moves_so_far.clone();
            path.push(q);
            stack.push((next, mask | step, next_kinds, path));
        }
    }
    // Keep the minimal masks: a witness needing a superset of another's cells adds nothing.
    found.sort_by_key(|w| w.count_ones());
    let mut minimal: Vec<u32> = Vec::new();
    for w in found {
        let w = w & !CENTRE; // the centre is the cell being expanded: always free
        if !minimal.iter().any(|&k| k & !w == 0) {
            minimal.push(w);
        }
    }
    minimal
}

#[cfg(test)]
mod tests {
    use super::*;

    fn axes(dir: usize) -> usize {
        DIRECTIONS[dir].iter().filter(|&&v| v != 0).count()
    }

    #[test]
    #[expect(clippy::needless_range_loop, reason = "d indexes three tables")]
    fn diagonal_first_successor_counts_match_nobes_et_al() {
        for corner_cutting in [false, true] {
            let rules = Rules::get(3, corner_cutting);
            for d in 0..DIRS {
                let expected = match axes(d) {
                    1 => 1,
                    2 => 3,
                    _ => 7,
                };
                assert_eq!(rules.natural[d].count_ones(), expected, "direction {d}");
                // Natural successors are the moves whose axes and signs are a subset of d's.
                let mut rest = rules.natural[d];
                while rest != 0 {
                    let e = rest.trailing_zeros() as usize;
                    rest &= rest - 1;
                    for (&dv, &ev) in DIRECTIONS[d].iter().zip(&DIRECTIONS[e]) {
                        assert!(ev == 0 || ev == dv, "{e} is not a sub-move of {d}");
                    }
                }
            }
        }
    }

    #[test]
    fn sub_jumps_only_go_to_later_keys() {
        for max_axes in 1..=3 {
            for corner_cutting in [false, true] {
                let rules = Rules::get(max_axes, corner_cutting);
                for d in 0..DIRS {
                    let mut rest = rules.sub[d];
                    while rest != 0 {
                        let e = rest.trailing_zeros() as usize;
                        rest &= rest - 1;
                        assert!(key(e) > key(d), "the sub-jump recursion must terminate");
                    }
                }
            }
        }
    }

    /// A straight jump passes cells where [`Rules::stops`] sees no difference: nothing is
    /// forced there, and the step on needs only the cell ahead. Every neighbourhood whose
    /// cross-section behind equals its own is tried with every cross-section ahead (2¹⁷ per
    /// direction): none forces anything exactly under the rules that use [`Stops::Behind`].
    /// Prisms (three equal cross-sections) force nothing under every rule.
    #[test]
    fn straight_jumps_stop_where_something_can_be_forced() {
        for max_axes in 1..=3 {
            for corner_cutting in [false, true] {
                let rules = Rules::get(max_axes, corner_cutting);
                let mut behind_enough = true;
                for axis in 0..3 {
                    for sign in [-1, 1] {
                        let mut delta = [0; 3];
                        delta[axis] = sign;
                        let dir = DIRECTIONS.iter().position(|&d| d == delta).unwrap();
                        assert_eq!(rules.required[dir], bit(delta[0], delta[1], delta[2]));
                        let (b, c) = ((axis + 1) % 3, (axis + 2) % 3);
                        // The cells of `layer` (bit 3·(db + 1) + dc + 1) in the cross-section at
                        // offset `t` along the axis.
                        let section = |t: i32, layer: u32| {
                            let mut mask = 0;
                            for db in -1..=1i32 {
                                for dc in -1..=1i32 {
                                    if layer & (1 << (3 * (db + 1) + dc + 1)) != 0 {
                                        let mut o = [0; 3];
                                        o[axis] = t;
                                        o[b] = db;
                                        o[c] = dc;
                                        mask |= bit(o[0], o[1], o[2]);
                                    }
                                }
                            }
                            mask
                        };
                        // Bit 4 is the line itself: free here and behind.
                        for here in (0..512u32).filter(|l| l & (1 << 4) == 0) {
                            let around = section(-sign, here) | section(0, here);
                            assert_eq!(rules.forced(dir, around | section(sign, here)), 0);
                            for ahead in 0..512 {
                                let forced = rules.forced(dir, around | section(sign, ahead));
                                behind_enough &= forced == 0;
                            }
                        }
                    }
                }
                assert_eq!(
                    behind_enough,
                    rules.stops == Stops::Behind,
                    "{max_axes} axes, corner cutting {corner_cutting}"
                );
            }
        }
    }
}
