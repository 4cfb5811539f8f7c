//! The broad phase: a spatio-temporal hash of accepted flights.
//!
//! Each flight's track is cut into chunks of at most [`CHUNK_S`] seconds; a chunk's 4D box
//! (x, y, z, t) is the hull of the track's positions at the chunk's ends and every sample
//! inside it (the track is linear between samples, so the hull holds the whole chunk), grown by
//! the flight's deviation bound. Boxes are filed under every (time bucket, x cell, y cell) they
//! touch. A query grows its own chunks' boxes by the separation and collects the flights whose
//! boxes overlap: two tracks closer than the separation at some instant have overlapping boxes
//! there, so no flight left out can conflict.

use std::collections::HashMap;

use nalgebra::Point3;

use super::flight::{Flight, interpolate};

/// Longest chunk, s: short enough that a chunk at cruise speed spans a few tens of metres.
pub const CHUNK_S: f64 = 10.0;

/// Time bucket of the hash, s.
const BUCKET_S: f64 = 60.0;

/// Horizontal cell of the hash, m.
const CELL_M: f64 = 200.0;

/// Most hash cells one box is filed under. A box that would touch more, such as a flown track
/// a gale carried far outside the map, is kept in a list that every query scans instead, so no
/// track can make the index allocate without bound.
const MAX_CELLS_PER_BOX: f64 = 4096.0;

/// An axis-aligned box in x, y, z (m) and t (s).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Box4 {
    /// Least x, y, z (m) and t (s).
    pub min: [f64; 4],
    /// Greatest x, y, z (m) and t (s).
    pub max: [f64; 4],
}

impl Box4 {
    fn overlaps(&self, other: &Self) -> bool {
        (0..4).all(|k| self.min[k] <= other.max[k] && other.min[k] <= self.max[k])
    }

    fn grown(&self, h: f64, v: f64) -> Self {
        let g = [h, h, v, 0.0];
        Self {
            min: std::array::from_fn(|k| self.min[k] - g[k]),
            max: std::array::from_fn(|k| self.max[k] + g[k]),
        }
    }
}

/// The chunk boxes of a flight's track, grown by its deviation bound.
pub(crate) fn chunk_boxes(flight: &Flight) -> Vec<Box4> {
    let (t_s, position) = flight.track();
    let (start, end) = flight.window_s();
    let count = ((end - start) / CHUNK_S).ceil().max(1.0) as usize;
    let mut out = Vec::with_capacity(count);
    let mut i = 0;
    for c in 0..count {
        let t0 = start + (end - start) * c as f64 / count as f64;
        let t1 = if c + 1 == count {
            end
        } else {
            start + (end - start) * (c + 1) as f64 / count as f64
        };
        let grow = |p: &Point3<f64>, b: &mut Box4| {
            for k in 0..3 {
                b.min[k] = b.min[k].min(p[k]);
                b.max[k] = b.max[k].max(p[k]);
            }
        };
        let mut b = Box4 {
            min: [f64::INFINITY, f64::INFINITY, f64::INFINITY, t0],
            max: [f64::NEG_INFINITY, f64::NEG_INFINITY, f64::NEG_INFINITY, t1],
        };
        grow(&interpolate(t_s, position, t0), &mut b);
        while i < t_s.len() && t_s[i] <= t0 {
            i += 1;
        }
        while i < t_s.len() && t_s[i] < t1 {
            grow(&position[i], &mut b);
            i += 1;
        }
        grow(&interpolate(t_s, position, t1), &mut b);
        out.push(b.grown(flight.deviation_m(), flight.deviation_m()));
    }
    out
}

/// Flights filed by the cells of their chunk boxes.
#[derive(Clone, Debug, Default)]
pub(crate) struct SpaceTimeIndex {
    cells: HashMap<(i64, i64, i64), Vec<(u32, Box4)>>,
    /// Boxes that touch more than [`MAX_CELLS_PER_BOX`] cells (or have a bound that is not
    /// finite), checked against every query.
    oversized: Vec<(u32, Box4)>,
}

/// Whether `b` is filed under its cells: it touches at most [`MAX_CELLS_PER_BOX`] of them.
fn fits_cells(b: &Box4) -> bool {
    let span = |lo: f64, hi: f64, size: f64| (hi / size).floor() - (lo / size).floor() + 1.0;
    let count = span(b.min[3], b.max[3], BUCKET_S)
        * span(b.min[0], b.max[0], CELL_M)
        * span(b.min[1], b.max[1], CELL_M);
    count.is_finite() && count <= MAX_CELLS_PER_BOX
}

fn keys(b: &Box4) -> impl Iterator<Item = (i64, i64, i64)> {
    let range =
        |lo: f64, hi: f64, size: f64| (lo / size).floor() as i64..=(hi / size).floor() as i64;
    let ts = range(b.min[3], b.max[3], BUCKET_S);
    let (xs, ys) = (
        range(b.min[0], b.max[0], CELL_M),
        range(b.min[1], b.max[1], CELL_M),
    );
    ts.flat_map(move |t| {
        let ys = ys.clone();
        xs.clone()
            .flat_map(move |x| ys.clone().map(move |y| (t, x, y)))
    })
}

impl SpaceTimeIndex {
    /// Files `flight` under `slot`.
    pub fn insert(&mut self, slot: u32, flight: &Flight) {
        for b in chunk_boxes(flight) {
            if !fits_cells(&b) {
                self.oversized.push((slot, b));
                continue;
            }
            for key in keys(&b) {
                self.cells.entry(key).or_default().push((slot, b));
            }
        }
    }

    /// Removes `flight`, filed under `slot`.
    pub fn remove(&mut self, slot: u32, flight: &Flight) {
        self.oversized.retain(|(s, _)| *s != slot);
        for b in chunk_boxes(flight) {
            if !fits_cells(&b) {
                continue;
            }
            for key in keys(&b) {
                if let Some(list) = self.cells.get_mut(&key) {
                    list.retain(|(s, _)| *s != slot);
                    if list.is_empty() {
                        self.cells.remove(&key);
                    }
                }
            }
        }
    }

    /// The slots of every filed flight with a chunk box that overlaps `query`; sorted, each
    /// once. Each hash cell is visited once, however long the box lasts.
    pub fn candidates_in(&self, query: &Box4, out: &mut Vec<u32>) {
        out.clear();
        self.extend_overlapping(query, out);
        out.sort_unstable();
        out.dedup();
    }

    /// The slots of every filed flight whose chunk boxes come within `h` horizontally (per
    /// axis) and `v` vertically of `flight`'s, at overlapping times; sorted, each once.
    pub fn candidates(&self, flight: &Flight, h: f64, v: f64, out: &mut Vec<u32>) {
        out.clear();
        for b in chunk_boxes(flight) {
            self.extend_overlapping(&b.grown(h, v), out);
        }
        out.sort_unstable();
        out.dedup();
    }

    /// Appends the slot of every filed chunk box that overlaps `query` (unsorted, with
    /// repeats), visiting each hash cell of `query` once.
    fn extend_overlapping(&self, query: &Box4, out: &mut Vec<u32>) {
        let near = |(_, e): &&(u32, Box4)| e.overlaps(query);
        out.extend(self.oversized.iter().filter(near).map(|(s, _)| *s));
        if fits_cells(query) {
            for key in keys(query) {
                if let Some(list) = self.cells.get(&key) {
                    out.extend(list.iter().filter(near).map(|(s, _)| *s));
                }
            }
        } else {
            for list in self.cells.values() {
                out.extend(list.iter().filter(near).map(|(s, _)| *s));
            }
        }
    }
}
