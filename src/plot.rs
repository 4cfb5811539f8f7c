//! The pictures: a flown comparison ([`plot_run`]: top and side views of the map, the plans and
//! the flights) and the paper's Figure 11 ([`plot_figure11`]: plan time against obstacle count).
//!
//! Both are PNGs drawn with plotters and written to a temporary file beside the target, renamed
//! into place once complete. All text comes from a font embedded in the program, so no system
//! font is needed.

use std::path::Path;

use dastar_grid::PendingFile;

use crate::fly::Comparison;
use crate::reproduce::Table2;
use crate::{Error, Result};

mod figure;
mod run;
mod text;

/// Draws a run as a PNG at `path`: a top view (x–y) and a side view (x–z) with the obstacles as
/// filled rectangles, the Original A\* path, the DA\* raw path and smoothed curve, and the
/// flown trajectories of the Original A\* and both DA\* rows (those that flew: a picture is drawn
/// whatever failed).
///
/// # Errors
/// [`Error::Plot`] when drawing or encoding fails (for example an unwritable path).
pub fn plot_run(comparison: &Comparison, path: &Path) -> Result<()> {
    draw_atomically(path, |pending| run::draw(comparison, pending))
}

/// Draws Figure 11: plan time against obstacle count, A\* and DA\*, the mean with min–max bars,
/// as a 900×600 PNG at `path`.
///
/// # Errors
/// [`Error::Plot`] when drawing or encoding fails (for example an unwritable path).
pub fn plot_figure11(table: &Table2, path: &Path) -> Result<()> {
    draw_atomically(path, |pending| figure::draw(table, pending))
}

/// Runs `draw` on a temporary PNG beside `path`, then renames it into place.
fn draw_atomically(
    path: &Path,
    draw: impl FnOnce(&Path) -> std::result::Result<(), String>,
) -> Result<()> {
    let io = |source| Error::Io {
        path: path.to_path_buf(),
        source,
    };
    let pending = PendingFile::beside(path).map_err(io)?;
    draw(pending.path()).map_err(|reason| Error::Plot {
        path: path.to_path_buf(),
        reason,
    })?;
    pending.commit().map_err(io)
}
