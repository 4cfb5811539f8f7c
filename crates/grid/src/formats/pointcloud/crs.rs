//! The length units of a LAS file, from its coordinate reference system: the WKT VLR (LAS 1.4,
//! record 2112) or the `GeoTIFF` keys (record 34735). Surveys in the United States are often in
//! international or US survey feet; read as metres, a 0.5 m UAV radius would become 0.5 ft.

use las::crs::GeoTiffData;

use super::PointCloudError;
use crate::formats::Units;

/// Metres per unit of a LAS file's coordinates, and where that came from.
#[derive(Clone, Debug, PartialEq)]
pub struct LasUnits {
    /// Metres per unit of x and y.
    pub horizontal_m: f64,
    /// Metres per unit of z.
    pub vertical_m: f64,
    /// For messages: the unit names and their source, e.g. "US survey feet (`GeoTIFF` keys)".
    pub description: String,
}

impl LasUnits {
    /// Metres, as a file without a CRS is taken.
    pub fn metres() -> Self {
        Self {
            horizontal_m: 1.0,
            vertical_m: 1.0,
            description: "metres".to_owned(),
        }
    }

    /// Whether the coordinates are already metres.
    pub fn is_metres(&self) -> bool {
        (self.horizontal_m - 1.0).abs() < 1e-12 && (self.vertical_m - 1.0).abs() < 1e-12
    }
}

/// The units of `header` under the caller's choice `units`.
///
/// # Errors
/// [`PointCloudError::Units`] under [`Units::Auto`] when the CRS is geographic (degrees), or
/// names a unit or a code this reader does not know.
pub fn las_units(header: &las::Header, units: Units) -> Result<LasUnits, PointCloudError> {
    if let Some(m) = units.metres() {
        return Ok(LasUnits {
            horizontal_m: m,
            vertical_m: m,
            description: format!("{} (as given)", units.name()),
        });
    }
    if let Some(wkt) = header.get_wkt_crs_bytes() {
        let text = String::from_utf8_lossy(wkt);
        return from_wkt(text.trim_end_matches('\0'));
    }
    match header.get_geotiff_crs() {
        Ok(Some(crs)) => from_geokeys(&crs.entries),
        Ok(None) => Ok(LasUnits::metres()),
        Err(e) => Err(PointCloudError::Units(format!(
            "the GeoTIFF keys cannot be read ({e})"
        ))),
    }
}

/// A linear unit's name and size from an EPSG unit code (`GeoTIFF` `ProjLinearUnitsGeoKey`,
/// `VerticalUnitsGeoKey`).
fn epsg_unit(code: u16) -> Option<(&'static str, f64)> {
    Some(match code {
        9001 => ("metres", 1.0),
        9002 => ("international feet", 0.3048),
        9003 => ("US survey feet", 1200.0 / 3937.0),
        9036 => ("kilometres", 1000.0),
        _ => return None,
    })
}

/// Metre-based projected CRS codes that come without a units key: UTM on WGS 84, NAD83 and
/// ETRS89, and Web Mercator.
fn projected_in_metres(code: u16) -> bool {
    matches!(code, 32601..=32660 | 32701..=32760 | 26901..=26923 | 25828..=25838 | 3857)
}

fn from_geokeys(entries: &[las::crs::GeoTiffKeyEntry]) -> Result<LasUnits, PointCloudError> {
    let key = |id: u16| {
        entries.iter().find_map(|e| match e.data {
            GeoTiffData::U16(v) if e.id == id => Some(v),
            _ => None,
        })
    };
    let unknown = |what: String| {
        Err(PointCloudError::Units(format!(
            "the GeoTIFF keys give {what}"
        )))
    };
    // GTModelTypeGeoKey: 1 projected, 2 geographic, 3 geocentric.
    match key(1024) {
        Some(2) => return unknown("a geographic CRS (degrees, not a length)".to_owned()),
        Some(3) => return unknown("a geocentric CRS (model type 3)".to_owned()),
        _ => {}
    }
    let horizontal = match (key(3076), key(3072)) {
        (Some(code), _) => match epsg_unit(code) {
            Some(unit) => unit,
            None => {
                return unknown(format!(
                    "linear unit code {code}, which this reader does not know"
                ));
            }
        },
        (None, Some(code)) if projected_in_metres(code) => ("metres", 1.0),
        (None, Some(code)) => {
            return unknown(format!(
                "projected CRS EPSG:{code} without a linear unit key, so its unit is unknown here"
            ));
        }
        // A geographic CRS key without a model type still means degrees.
        (None, None) if key(2048).is_some() => {
            return unknown("a geographic CRS (GeographicTypeGeoKey, degrees)".to_owned());
        }
        (None, None) => return Ok(LasUnits::metres()),
    };
    let vertical = match key(4099) {
        Some(code) => match epsg_unit(code) {
            Some(unit) => unit,
            None => {
                return unknown(format!(
                    "vertical unit code {code}, which this reader does not know"
                ));
            }
        },
        None => horizontal,
    };
    Ok(units(horizontal, vertical, "GeoTIFF keys"))
}

fn units(horizontal: (&str, f64), vertical: (&str, f64), source: &str) -> LasUnits {
    let description = if horizontal.0 == vertical.0 {
        format!("{} ({source})", horizontal.0)
    } else {
        format!(
            "{} horizontally, {} vertically ({source})",
            horizontal.0, vertical.0
        )
    };
    LasUnits {
        horizontal_m: horizontal.1,
        vertical_m: vertical.1,
        description,
    }
}

/// One WKT node: `NAME[arg, arg, ...]`; an argument is a quoted string, a bare word or number,
/// or a node.
#[derive(Debug)]
enum Wkt {
    Text(String),
    Node(String, Vec<Wkt>),
}

/// Parses WKT (1 or 2) into nodes; `None` when it is not well formed.
fn parse_wkt(text: &str) -> Option<Wkt> {
    fn node(s: &[u8], at: &mut usize, depth: usize) -> Option<Wkt> {
        if depth > 64 {
            return None;
        }
        skip_space(s, at);
        if s.get(*at) == Some(&b'"') {
            *at += 1;
            let start = *at;
            // A doubled quote is a quote inside the string.
            loop {
                match s.get(*at)? {
                    b'"' if s.get(*at + 1) == Some(&b'"') => *at += 2,
                    b'"' => break,
                    _ => *at += 1,
                }
            }
            let text = String::from_utf8_lossy(&s[start..*at]).replace("\"\"", "\"");
            *at += 1;
            return Some(Wkt::Text(text));
        }
        let start = *at;
        while *at < s.len() && !matches!(s[*at], b'[' | b'(' | b']' | b')' | b',') {
            *at += 1;
        }
        let word = String::from_utf8_lossy(&s[start..*at]).trim().to_owned();
        skip_space(s, at);
        if !matches!(s.get(*at), Some(b'[' | b'(')) {
            return Some(Wkt::Text(word));
        }
        *at += 1;
        let mut args = Vec::new();
        loop {
            args.push(node(s, at, depth + 1)?);
            skip_space(s, at);
            match s.get(*at)? {
                b',' => *at += 1,
                b']' | b')' => {
                    *at += 1;
                    return Some(Wkt::Node(word.to_ascii_uppercase(), args));
                }
                _ => return None,
            }
        }
    }
    fn skip_space(s: &[u8], at: &mut usize) {
        while s.get(*at).is_some_and(u8::is_ascii_whitespace) {
            *at += 1;
        }
    }
    let mut at = 0;
    node(text.as_bytes(), &mut at, 0)
}

/// Nodes that hold units of their own that are not the CRS's axes: datums, the base
/// geographic CRS of a projection, its parameters.
const NOT_AXES: [&str; 9] = [
    "GEOGCS",
    "BASEGEOGCRS",
    "BASEGEODCRS",
    "CONVERSION",
    "PROJECTION",
    "PARAMETER",
    "DATUM",
    "VERT_DATUM",
    "VDATUM",
];

/// The first linear unit under `node`, outside [`NOT_AXES`]: `(name, metres)`.
fn linear_unit(node: &Wkt) -> Option<(String, f64)> {
    let Wkt::Node(name, args) = node else {
        return None;
    };
    if matches!(name.as_str(), "UNIT" | "LENGTHUNIT")
        && let [Wkt::Text(unit), Wkt::Text(factor), ..] = args.as_slice()
        && let Ok(metres) = factor.parse::<f64>()
    {
        return Some((unit.clone(), metres));
    }
    args.iter()
        .filter(|a| !matches!(a, Wkt::Node(n, _) if NOT_AXES.contains(&n.as_str())))
        .find_map(linear_unit)
}

/// The first node under `node` (itself included) with one of `names`.
fn find<'w>(node: &'w Wkt, names: &[&str]) -> Option<&'w Wkt> {
    let Wkt::Node(name, args) = node else {
        return None;
    };
    if names.contains(&name.as_str()) {
        return Some(node);
    }
    args.iter().find_map(|a| find(a, names))
}

/// A readable name for a unit of `metres`, or the file's own name for it.
fn unit_name(name: &str, metres: f64) -> String {
    let close = |m: f64| (metres - m).abs() <= 1e-9 * m;
    if close(1.0) {
        "metres".to_owned()
    } else if close(0.3048) {
        "international feet".to_owned()
    } else if close(1200.0 / 3937.0) {
        "US survey feet".to_owned()
    } else {
        format!("{name:?} ({metres} m)")
    }
}

fn from_wkt(text: &str) -> Result<LasUnits, PointCloudError> {
    let refuse = |what: String| Err(PointCloudError::Units(format!("the WKT CRS {what}")));
    let Some(root) = parse_wkt(text) else {
        return refuse("cannot be parsed".to_owned());
    };
    let horizontal = match find(&root, &["PROJCS", "PROJCRS", "PROJECTEDCRS"]) {
        Some(projected) => linear_unit(projected),
        None if find(&root, &["GEOGCS", "GEOGCRS", "GEODCRS", "GEOGRAPHICCRS"]).is_some() => {
            return refuse("is geographic (degrees, not a length)".to_owned());
        }
        None => None,
    };
    let Some(horizontal) = horizontal else {
        return refuse("names no linear unit".to_owned());
    };
    let vertical = find(&root, &["VERT_CS", "VERTCRS", "VERTICALCRS"])
        .and_then(linear_unit)
        .unwrap_or_else(|| horizontal.clone());
    let (h, v) = (
        unit_name(&horizontal.0, horizontal.1),
        unit_name(&vertical.0, vertical.1),
    );
    if !(horizontal.1.is_finite()
        && horizontal.1 > 0.0
        && vertical.1.is_finite()
        && vertical.1 > 0.0)
    {
        return refuse(format!(
            "gives a unit of {} m",
            horizontal.1.min(vertical.1)
        ));
    }
    Ok(units((&h, horizontal.1), (&v, vertical.1), "WKT"))
}

#[cfg(test)]
mod tests {
    use super::*;

    const FEET: &str = r#"PROJCS["NAD_1983_HARN_Lambert_Conformal_Conic",GEOGCS["GCS_North_American_1983_HARN",DATUM["NAD83_High_Accuracy_Regional_Network",SPHEROID["GRS_1980",6378137,298.257222101]],PRIMEM["Greenwich",0],UNIT["Degree",0.017453292519943295]],PROJECTION["Lambert_Conformal_Conic_2SP"],PARAMETER["false_easting",1312335.958005249],UNIT["foot",0.3048,AUTHORITY["EPSG","9002"]]]"#;

    #[test]
    fn wkt_units_skip_the_geographic_base() {
        let u = from_wkt(FEET).unwrap();
        assert_eq!((u.horizontal_m, u.vertical_m), (0.3048, 0.3048));
        assert_eq!(u.description, "international feet (WKT)");
        let compound = format!(
            r#"COMPD_CS["x",{FEET},VERT_CS["NAVD88",VERT_DATUM["North American Vertical Datum 1988",2005],UNIT["metre",1.0]]]"#
        );
        let u = from_wkt(&compound).unwrap();
        assert_eq!((u.horizontal_m, u.vertical_m), (0.3048, 1.0));
        // WKT 2: the parameters' units are metres, the axes' US survey feet.
        let wkt2 = r#"PROJCRS["NAD83 / Oregon GIC Lambert (ft)",BASEGEOGCRS["NAD83",ANGLEUNIT["degree",0.0174532925199433]],CONVERSION["x",PARAMETER["False easting",400000,LENGTHUNIT["metre",1]]],CS[Cartesian,2],AXIS["easting (X)",east,ORDER[1],LENGTHUNIT["US survey foot",0.304800609601219]]]"#;
        let u = from_wkt(wkt2).unwrap();
        assert!((u.horizontal_m - 1200.0 / 3937.0).abs() < 1e-12);
        assert!(
            u.description.starts_with("US survey feet"),
            "{}",
            u.description
        );
        let err = from_wkt(r#"GEOGCS["WGS 84",UNIT["degree",0.0174532925199433]]"#).unwrap_err();
        assert!(err.to_string().contains("geographic"), "{err}");
        assert!(from_wkt("PROJCS[\"broken\"").is_err());
    }

    fn geokey(id: u16, value: u16) -> las::crs::GeoTiffKeyEntry {
        las::crs::GeoTiffKeyEntry {
            id,
            data: GeoTiffData::U16(value),
        }
    }

    #[test]
    fn geotiff_keys_in_degrees_are_refused_with_or_without_a_model_type() {
        for keys in [
            vec![geokey(1024, 2), geokey(2048, 4326)],
            vec![geokey(2048, 4326)],
        ] {
            let err = from_geokeys(&keys).unwrap_err();
            assert!(err.to_string().contains("geographic"), "{err}");
        }
        let feet =
            from_geokeys(&[geokey(1024, 1), geokey(3072, 2994), geokey(3076, 9002)]).unwrap();
        assert!((feet.horizontal_m - 0.3048).abs() < 1e-15);
        assert!(from_geokeys(&[]).is_ok());
    }
}
