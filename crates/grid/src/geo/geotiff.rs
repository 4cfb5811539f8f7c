//! Single-band GeoTIFF DEMs: the `tiff` crate decodes the raster; the georeference is read from
//! the GeoTIFF tags here (OGC GeoTIFF 1.1: `ModelPixelScale` 33550, `ModelTiepoint` 33922,
//! `GeoKeyDirectory` 34735, and GDAL's no-data tag 42113).

use std::fs::File;
use std::io::BufReader;
use std::path::Path;

use tiff::decoder::{Decoder, DecodingResult, Limits};
use tiff::tags::Tag;

use super::dem::{Dem, DemCrs, DemOptions, MAX_DEM_PIXELS, check_size};
use super::{GeoError, Result};

/// `GTModelTypeGeoKey`: 1 projected, 2 geographic.
const KEY_MODEL_TYPE: u16 = 1024;
/// `GTRasterTypeGeoKey`: 1 `PixelIsArea`, 2 `PixelIsPoint`.
const KEY_RASTER_TYPE: u16 = 1025;
/// `GeodeticCRSGeoKey` (`GeographicTypeGeoKey` in GeoTIFF 1.0).
const KEY_GEOGRAPHIC_TYPE: u16 = 2048;
/// `ProjectedCRSGeoKey` (`ProjectedCSTypeGeoKey` in GeoTIFF 1.0).
const KEY_PROJECTED_TYPE: u16 = 3072;

/// Reads a single-band GeoTIFF DEM in WGS84 (EPSG:4326) or a WGS84 UTM zone (EPSG:326zz,
/// 327zz), heights in metres. The no-data value of GDAL's tag, and `NaN` in a float raster, are
/// voids (see [`DemOptions::void_fill_m`]).
///
/// # Errors
/// [`GeoError::Io`] when the file cannot be opened or decoded; [`GeoError::DemTooLarge`] past
/// [`MAX_DEM_PIXELS`] (checked before decoding); [`GeoError::UnsupportedDem`] for more than one
/// band, a missing or rotated georeference, or another coordinate system.
pub fn read_geotiff(path: &Path, options: &DemOptions) -> Result<Dem> {
    let name = path.display().to_string();
    let io = |e: &dyn std::fmt::Display| GeoError::Io {
        path: name.clone(),
        message: e.to_string(),
    };
    let unsupported = |reason: String| GeoError::UnsupportedDem {
        path: name.clone(),
        reason,
    };
    let file = File::open(path).map_err(|e| io(&e))?;
    let mut limits = Limits::default();
    limits.decoding_buffer_size = (MAX_DEM_PIXELS * 8) as usize;
    let mut decoder = Decoder::new(BufReader::new(file))
        .map_err(|e| io(&e))?
        .with_limits(limits);
    let (width, height) = decoder.dimensions().map_err(|e| io(&e))?;
    check_size(&name, u64::from(width), u64::from(height))?;
    match decoder.colortype().map_err(|e| io(&e))? {
        tiff::ColorType::Gray(_) => {}
        other => {
            return Err(unsupported(format!(
                "a DEM has one band of heights, this raster is {other:?}"
            )));
        }
    }
    if decoder
        .find_tag(Tag::ModelTransformationTag)
        .map_err(|e| io(&e))?
        .is_some()
    {
        return Err(unsupported(
            "the raster is placed by a ModelTransformation matrix (rotated or sheared); only \
             north-up rasters placed by ModelTiepoint and ModelPixelScale are read"
                .to_owned(),
        ));
    }
    let f64s = |decoder: &mut Decoder<_>, tag: Tag, what: &str| -> Result<Vec<f64>> {
        match decoder.find_tag(tag).map_err(|e| io(&e))? {
            Some(v) => v.into_f64_vec().map_err(|e| io(&e)),
            None => Err(unsupported(format!("no {what} tag: not a GeoTIFF"))),
        }
    };
    let scale = f64s(&mut decoder, Tag::ModelPixelScaleTag, "ModelPixelScale")?;
    let tie = f64s(&mut decoder, Tag::ModelTiepointTag, "ModelTiepoint")?;
    if scale.len() < 2 || tie.len() < 6 {
        return Err(unsupported(format!(
            "ModelPixelScale has {} values and ModelTiepoint {}: need 3 and 6",
            scale.len(),
            tie.len()
        )));
    }
    let keys = match decoder
        .find_tag(Tag::GeoKeyDirectoryTag)
        .map_err(|e| io(&e))?
    {
        Some(v) => v.into_u16_vec().map_err(|e| io(&e))?,
        None => {
            return Err(unsupported(
                "no GeoKeyDirectory tag: not a GeoTIFF".to_owned(),
            ));
        }
    };
    let crs = crs_of_keys(&keys).map_err(unsupported)?;
    let area = geo_key(&keys, KEY_RASTER_TYPE) != Some(2);
    let nodata =
        match decoder.find_tag(Tag::GdalNodata).map_err(|e| io(&e))? {
            Some(v) => {
                let text = v.into_string().map_err(|e| io(&e))?;
                let text = text.trim_matches(|c: char| c == '\0' || c.is_whitespace());
                Some(text.parse::<f64>().map_err(|_| {
                    unsupported(format!("GDAL no-data value {text:?} is not a number"))
                })?)
            }
            None => None,
        };
    let heights = to_heights(decoder.read_image().map_err(|e| io(&e))?, nodata);
    // Raster coordinate (i, j) lies at tiepoint + (i − I, −(j − J)) · scale; a pixel's centre is
    // at raster coordinate (c + ½, r + ½) for areas and (c, r) for points.
    let offset = if area { 0.5 } else { 0.0 };
    let first_centre = [
        tie[3] + (offset - tie[0]) * scale[0],
        tie[4] - (offset - tie[1]) * scale[1],
    ];
    let mut dem = Dem::from_heights(
        width,
        height,
        heights,
        crs,
        first_centre,
        [scale[0], scale[1]],
        area,
    )
    .map_err(|e| match e {
        GeoError::UnsupportedDem { reason, .. } => unsupported(reason),
        other => other,
    })?;
    if let Some(fill) = options.void_fill_m {
        dem.fill_voids(fill);
    }
    Ok(dem)
}

/// The coordinate system of a `GeoKeyDirectory`, or why it is not supported.
fn crs_of_keys(keys: &[u16]) -> std::result::Result<DemCrs, String> {
    let key = |id: u16| geo_key(keys, id);
    Ok(match key(KEY_MODEL_TYPE) {
        Some(2) => match key(KEY_GEOGRAPHIC_TYPE) {
            Some(4326) | None => DemCrs::Wgs84,
            Some(code) => {
                return Err(format!(
                    "geographic coordinate system EPSG:{code}; only WGS84 (EPSG:4326) is read"
                ));
            }
        },
        Some(1) => match key(KEY_PROJECTED_TYPE).and_then(|c| DemCrs::from_epsg(u32::from(c))) {
            Some(crs @ DemCrs::Utm { .. }) => crs,
            _ => {
                return Err(format!(
                    "projected coordinate system {:?}; only WGS84 UTM zones (EPSG:32601–32660, 32701–32760) are read",
                    key(KEY_PROJECTED_TYPE)
                ));
            }
        },
        other => {
            return Err(format!(
                "GTModelTypeGeoKey is {other:?}: need 1 (projected) or 2 (geographic)"
            ));
        }
    })
}

/// The value of the key `id` stored in the directory itself (`TIFFTagLocation` 0).
fn geo_key(keys: &[u16], id: u16) -> Option<u16> {
    let count = usize::from(*keys.get(3)?);
    keys.get(4..)?
        .chunks_exact(4)
        .take(count)
        .find(|entry| entry[0] == id && entry[1] == 0)
        .map(|entry| entry[3])
}

/// The decoded samples as `f32` heights, `NaN` for the no-data value.
fn to_heights(samples: DecodingResult, nodata: Option<f64>) -> Vec<f32> {
    fn convert<T: Copy + Into<f64>>(values: &[T], nodata: Option<f64>) -> Vec<f32> {
        values
            .iter()
            .map(|&v| {
                let v: f64 = v.into();
                // The no-data value is stored as text of the raster's own values: it matches
                // exactly.
                if nodata.is_some_and(|n| n.total_cmp(&v).is_eq()) {
                    f32::NAN
                } else {
                    v as f32
                }
            })
            .collect()
    }
    match samples {
        DecodingResult::U8(v) => convert(&v, nodata),
        DecodingResult::U16(v) => convert(&v, nodata),
        DecodingResult::U32(v) => convert(&v, nodata),
        DecodingResult::I8(v) => convert(&v, nodata),
        DecodingResult::I16(v) => convert(&v, nodata),
        DecodingResult::I32(v) => convert(&v, nodata),
        DecodingResult::F32(v) => convert(&v, nodata),
        DecodingResult::F64(v) => convert(&v, nodata),
        DecodingResult::F16(v) => {
            convert(&v.iter().map(|h| h.to_f32()).collect::<Vec<_>>(), nodata)
        }
        DecodingResult::U64(v) => convert(&v.iter().map(|&x| x as f64).collect::<Vec<_>>(), nodata),
        DecodingResult::I64(v) => convert(&v.iter().map(|&x| x as f64).collect::<Vec<_>>(), nodata),
    }
}
