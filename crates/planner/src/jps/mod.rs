//! Jump point search for uniform step costs (Nobes, Harabor, Wybrow & Walsh, *The Jump Point
//! Search Pathfinding System in 3D*, `SoCS` 2022), generalised to every connectivity and both
//! corner rules, with straight scans that move 64 cells per word.
//!
//! - [`rules`]: the canonical (diagonal-first) ordering and its forced successors, derived from
//!   the move set, with the optimality argument.
//! - [`rows`]: where straight scans stop (events), in x-, y- and z-major bit order, and the word
//!   scans.
//! - [`jump`]: straight and diagonal jumps.
//! - [`search`]: A* over jump points; the path comes back cell by cell.

mod jump;
mod rows;
mod rules;
mod search;

#[cfg(test)]
pub(crate) use rows::Layouts;
pub(crate) use search::Jps;
