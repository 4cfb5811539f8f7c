//! SRTM `.hgt` tiles: big-endian 16-bit heights in metres above the EGM96 geoid, 1201 × 1201
//! (3″) or 3601 × 3601 (1″) points covering one degree, named after their south-west corner
//! (`N47E008.hgt`); the first row is the northern edge and −32768 marks a void.

use std::path::Path;

use super::dem::{Dem, DemCrs, DemOptions};
use super::{GeoError, Result};

/// The void marker of SRTM tiles.
const VOID: i16 = -32768;

/// Reads an SRTM `.hgt` tile, 1″ or 3″, placed by its file name.
///
/// # Errors
/// [`GeoError::Io`] when the file cannot be read; [`GeoError::UnsupportedDem`] for a name that
/// is not `[NS]dd[EW]ddd.hgt` or a size that is neither 1201² nor 3601² samples (checked from
/// the file's length before reading it).
pub fn read_hgt(path: &Path, options: &DemOptions) -> Result<Dem> {
    let name = path.display().to_string();
    let unsupported = |reason: String| GeoError::UnsupportedDem {
        path: name.clone(),
        reason,
    };
    let stem = path.file_stem().and_then(|s| s.to_str()).unwrap_or("");
    let [lon, lat] = corner_of_name(stem).ok_or_else(|| {
        unsupported(format!(
            "an SRTM tile is named after its south-west corner, like N47E008.hgt, not {stem:?}"
        ))
    })?;
    let io = |e: std::io::Error| GeoError::Io {
        path: name.clone(),
        message: e.to_string(),
    };
    let bytes = std::fs::metadata(path).map_err(io)?.len();
    let n: u32 = match bytes {
        b if b == 2 * 1201 * 1201 => 1201,
        b if b == 2 * 3601 * 3601 => 3601,
        b => {
            return Err(unsupported(format!(
                "{b} bytes: an SRTM tile has 1201² (3″) or 3601² (1″) 2-byte samples"
            )));
        }
    };
    let raw = std::fs::read(path).map_err(io)?;
    let heights = raw
        .chunks_exact(2)
        .map(|b| match i16::from_be_bytes([b[0], b[1]]) {
            VOID => f32::NAN,
            h => f32::from(h),
        })
        .collect();
    let step = 1.0 / f64::from(n - 1);
    let mut dem = Dem::from_heights(
        n,
        n,
        heights,
        DemCrs::Wgs84,
        [lon, lat + 1.0],
        [step, step],
        false,
    )?;
    if let Some(fill) = options.void_fill_m {
        dem.fill_voids(fill);
    }
    Ok(dem)
}

/// The south-west corner `(lon, lat)` of a tile named like `N47E008` or `s12w077`.
fn corner_of_name(stem: &str) -> Option<[f64; 2]> {
    let s = stem.to_ascii_uppercase();
    let b = s.as_bytes();
    if b.len() != 7 {
        return None;
    }
    let lat: f64 = s.get(1..3)?.parse::<u8>().ok()?.into();
    let lon: f64 = s.get(4..7)?.parse::<u16>().ok()?.into();
    let lat = match b[0] {
        b'N' => lat,
        b'S' => -lat,
        _ => return None,
    };
    let lon = match b[3] {
        b'E' => lon,
        b'W' => -lon,
        _ => return None,
    };
    (lat.abs() < 90.0 && lon.abs() <= 180.0).then_some([lon, lat])
}

#[cfg(test)]
mod tests {
    use super::corner_of_name;

    #[test]
    fn names_give_the_south_west_corner() {
        assert_eq!(corner_of_name("N47E008"), Some([8.0, 47.0]));
        assert_eq!(corner_of_name("s12w077"), Some([-77.0, -12.0]));
        assert_eq!(corner_of_name("N47E08"), None);
        assert_eq!(corner_of_name("X47E008"), None);
        assert_eq!(corner_of_name("N90E000"), None);
    }
}
