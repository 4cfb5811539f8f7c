//! ED-269 and GeoJSON zone files into [`Zones`], with errors naming the feature and the field.

use serde_json::Value;

use super::super::{GeoError, Result};
use super::{
    Limit, MAX_ZONE_VERTICES, Restriction, Shape, VerticalReference, Volume, Zone, Zones,
    parse_datetime,
};

const FEET_M: f64 = 0.3048;

/// Where in the file, for errors, and the vertex budget left.
struct Ctx<'a> {
    path: &'a str,
    feature: usize,
    vertices: u64,
}

impl Ctx<'_> {
    fn bad(&self, field: &str, reason: impl Into<String>) -> GeoError {
        GeoError::BadZone {
            path: self.path.to_owned(),
            feature: self.feature,
            field: field.to_owned(),
            reason: reason.into(),
        }
    }
}

/// Short text of a JSON value, for messages.
fn show(v: &Value) -> String {
    let s = v.to_string();
    if s.chars().count() > 60 {
        format!("{}…", s.chars().take(60).collect::<String>())
    } else {
        s
    }
}

pub(super) fn parse(text: &str, path: &str) -> Result<Zones> {
    let root: Value = serde_json::from_str(text).map_err(|e| GeoError::Io {
        path: path.to_owned(),
        message: format!("not JSON: {e}"),
    })?;
    let mut ctx = Ctx {
        path,
        feature: 0,
        vertices: 0,
    };
    let features = root
        .get("features")
        .and_then(Value::as_array)
        .ok_or_else(|| GeoError::BadZone {
            path: path.to_owned(),
            feature: 0,
            field: "features".to_owned(),
            reason: "the top-level object needs a `features` list".to_owned(),
        })?;
    let mut zones = Vec::with_capacity(features.len());
    for (n, f) in features.iter().enumerate() {
        ctx.feature = n;
        if !f.is_object() {
            return Err(ctx.bad(
                "",
                format!("a feature must be an object, found {}", show(f)),
            ));
        }
        let zone = if f.get("type").and_then(Value::as_str) == Some("Feature") {
            geojson_feature(f, &mut ctx)?
        } else {
            ed269_feature(f, &mut ctx)?
        };
        zones.push(zone);
    }
    Ok(Zones { zones })
}

fn ed269_feature(f: &Value, ctx: &mut Ctx) -> Result<Zone> {
    let identifier = match f.get("identifier") {
        Some(Value::String(s)) if !s.is_empty() => s.clone(),
        other => {
            return Err(ctx.bad(
                "identifier",
                format!(
                    "needs a non-empty string, found {}",
                    other.map_or("nothing".into(), show)
                ),
            ));
        }
    };
    let restriction = match f.get("restriction").and_then(Value::as_str) {
        Some("PROHIBITED") => Restriction::Prohibited,
        Some("REQ_AUTHORISATION") => Restriction::ReqAuthorisation,
        Some("CONDITIONAL") => Restriction::Conditional,
        Some("NO_RESTRICTION") => Restriction::NoRestriction,
        _ => {
            return Err(ctx.bad(
                "restriction",
                format!(
                    "needs PROHIBITED, REQ_AUTHORISATION, CONDITIONAL or NO_RESTRICTION, found {}",
                    f.get("restriction").map_or("nothing".into(), show)
                ),
            ));
        }
    };
    let geometry = f
        .get("geometry")
        .and_then(Value::as_array)
        .filter(|g| !g.is_empty())
        .ok_or_else(|| ctx.bad("geometry", "needs a non-empty list of volumes"))?;
    let mut volumes = Vec::with_capacity(geometry.len());
    for (g, vol) in geometry.iter().enumerate() {
        volumes.push(ed269_volume(vol, &format!("geometry[{g}]"), ctx)?);
    }
    let windows = match f.get("applicability") {
        None | Some(Value::Null) => Vec::new(),
        Some(Value::Array(list)) => list
            .iter()
            .enumerate()
            .map(|(a, w)| window(w, &format!("applicability[{a}]"), ctx))
            .collect::<Result<_>>()?,
        Some(w) => vec![window(w, "applicability", ctx)?],
    };
    Ok(Zone {
        identifier,
        restriction,
        volumes,
        windows,
    })
}

fn ed269_volume(vol: &Value, at: &str, ctx: &mut Ctx) -> Result<Volume> {
    let unit = match vol.get("uomDimensions").and_then(Value::as_str) {
        Some("M") => 1.0,
        Some("FT") => FEET_M,
        _ => {
            return Err(ctx.bad(
                &format!("{at}.uomDimensions"),
                format!(
                    "needs \"M\" or \"FT\", found {}",
                    vol.get("uomDimensions").map_or("nothing".into(), show)
                ),
            ));
        }
    };
    let limit = |name: &str, reference: &str| -> Result<Option<Limit>> {
        let value = match vol.get(name) {
            None | Some(Value::Null) => return Ok(None),
            Some(v) => v.as_f64().filter(|v| v.is_finite()).ok_or_else(|| {
                ctx.bad(
                    &format!("{at}.{name}"),
                    format!("needs a number, found {}", show(v)),
                )
            })?,
        };
        let reference = match vol.get(reference).and_then(Value::as_str) {
            Some("AGL") => VerticalReference::Agl,
            Some("AMSL") => VerticalReference::Amsl,
            Some("WGS84") => VerticalReference::Wgs84,
            _ => {
                return Err(ctx.bad(
                    &format!("{at}.{reference}"),
                    format!(
                        "needs \"AGL\", \"AMSL\" or \"WGS84\", found {}",
                        vol.get(reference).map_or("nothing".into(), show)
                    ),
                ));
            }
        };
        Ok(Some(Limit {
            value_m: value * unit,
            reference,
        }))
    };
    let lower = limit("lowerLimit", "lowerVerticalReference")?;
    let upper = limit("upperLimit", "upperVerticalReference")?;
    if let (Some(l), Some(u)) = (lower, upper)
        && l.reference == u.reference
        && l.value_m > u.value_m
    {
        return Err(ctx.bad(
            &format!("{at}.lowerLimit"),
            format!("{} m is above the upperLimit {} m", l.value_m, u.value_m),
        ));
    }
    let hp = format!("{at}.horizontalProjection");
    let proj = vol
        .get("horizontalProjection")
        .filter(|p| p.is_object())
        .ok_or_else(|| ctx.bad(&hp, "needs an object"))?;
    let shape = match proj.get("type").and_then(Value::as_str) {
        Some("Polygon") => Shape::Polygon(polygon(
            proj.get("coordinates"),
            &format!("{hp}.coordinates"),
            ctx,
        )?),
        Some("Circle") => {
            let center = proj
                .get("center")
                .and_then(lonlat)
                .ok_or_else(|| ctx.bad(&format!("{hp}.center"), "needs [lon, lat] in degrees"))?;
            let radius_m = proj
                .get("radius")
                .and_then(Value::as_f64)
                .filter(|r| r.is_finite() && *r > 0.0)
                .ok_or_else(|| {
                    ctx.bad(&format!("{hp}.radius"), "needs a positive number of metres")
                })?;
            Shape::Circle { center, radius_m }
        }
        _ => return Err(ctx.bad(&format!("{hp}.type"), "needs \"Polygon\" or \"Circle\"")),
    };
    Ok(Volume {
        shape,
        lower,
        upper,
    })
}

fn window(w: &Value, at: &str, ctx: &Ctx) -> Result<[f64; 2]> {
    let end = |name: &str, open: f64| -> Result<f64> {
        match w.get(name) {
            None | Some(Value::Null) => Ok(open),
            Some(Value::String(s)) => {
                parse_datetime(s).map_err(|e| ctx.bad(&format!("{at}.{name}"), e.to_string()))
            }
            Some(v) => Err(ctx.bad(
                &format!("{at}.{name}"),
                format!("needs an ISO 8601 string, found {}", show(v)),
            )),
        }
    };
    let (start, stop) = (
        end("startDateTime", f64::NEG_INFINITY)?,
        end("endDateTime", f64::INFINITY)?,
    );
    if start > stop {
        return Err(ctx.bad(at, "startDateTime is after endDateTime"));
    }
    Ok([start, stop])
}

/// `[lon, lat]` (a third coordinate ignored) within WGS84's range.
fn lonlat(v: &Value) -> Option<[f64; 2]> {
    let a = v.as_array()?;
    if !(2..=3).contains(&a.len()) {
        return None;
    }
    let (lon, lat) = (a[0].as_f64()?, a[1].as_f64()?);
    (lon.abs() <= 180.0 && lat.abs() <= 90.0).then_some([lon, lat])
}

/// GeoJSON polygon rings, closed, counted against the file's vertex budget.
fn polygon(coords: Option<&Value>, at: &str, ctx: &mut Ctx) -> Result<Vec<Vec<[f64; 2]>>> {
    let rings = coords
        .and_then(Value::as_array)
        .filter(|r| !r.is_empty())
        .ok_or_else(|| ctx.bad(at, "needs a list of rings"))?;
    let count: u64 = rings
        .iter()
        .map(|r| r.as_array().map_or(0, Vec::len) as u64)
        .sum();
    ctx.vertices += count;
    if ctx.vertices > MAX_ZONE_VERTICES {
        return Err(GeoError::ZonesTooLarge {
            path: ctx.path.to_owned(),
            what: "vertices",
            count: ctx.vertices,
            max: MAX_ZONE_VERTICES,
        });
    }
    let mut out = Vec::with_capacity(rings.len());
    for (r, ring) in rings.iter().enumerate() {
        let points = ring
            .as_array()
            .ok_or_else(|| ctx.bad(&format!("{at}[{r}]"), "needs a list of [lon, lat]"))?;
        let mut pts = Vec::with_capacity(points.len() + 1);
        for (p, v) in points.iter().enumerate() {
            pts.push(lonlat(v).ok_or_else(|| {
                ctx.bad(
                    &format!("{at}[{r}][{p}]"),
                    format!("needs [lon, lat] in degrees, found {}", show(v)),
                )
            })?);
        }
        if pts.first() != pts.last() {
            pts.push(pts[0]);
        }
        if pts.len() < 4 {
            return Err(ctx.bad(
                &format!("{at}[{r}]"),
                format!(
                    "a ring needs at least 3 distinct points, found {}",
                    pts.len() - 1
                ),
            ));
        }
        out.push(pts);
    }
    Ok(out)
}

fn geojson_feature(f: &Value, ctx: &mut Ctx) -> Result<Zone> {
    let props = f.get("properties").filter(|p| p.is_object());
    let prop = |name: &str| props.and_then(|p| p.get(name)).filter(|v| !v.is_null());
    let identifier = ["identifier", "id", "name"]
        .iter()
        .find_map(|k| prop(k).map(|v| v.as_str().map_or_else(|| v.to_string(), str::to_owned)))
        .unwrap_or_else(|| format!("feature-{}", ctx.feature));
    let height = |name: &str| -> Result<Option<Limit>> {
        prop(name)
            .map(|v| {
                v.as_f64()
                    .filter(|v| v.is_finite())
                    .map(|value_m| Limit {
                        value_m,
                        reference: VerticalReference::Amsl,
                    })
                    .ok_or_else(|| {
                        ctx.bad(
                            &format!("properties.{name}"),
                            format!("needs a number of metres, found {}", show(v)),
                        )
                    })
            })
            .transpose()
    };
    let (lower, upper) = (height("lower_m")?, height("upper_m")?);
    if let (Some(l), Some(u)) = (lower, upper)
        && l.value_m > u.value_m
    {
        return Err(ctx.bad(
            "properties.lower_m",
            format!("{} is above upper_m {}", l.value_m, u.value_m),
        ));
    }
    let geom = f
        .get("geometry")
        .filter(|g| g.is_object())
        .ok_or_else(|| ctx.bad("geometry", "needs a Polygon or MultiPolygon"))?;
    let polygons = match geom.get("type").and_then(Value::as_str) {
        Some("Polygon") => vec![polygon(
            geom.get("coordinates"),
            "geometry.coordinates",
            ctx,
        )?],
        Some("MultiPolygon") => {
            let list = geom
                .get("coordinates")
                .and_then(Value::as_array)
                .ok_or_else(|| ctx.bad("geometry.coordinates", "needs a list of polygons"))?;
            list.iter()
                .enumerate()
                .map(|(n, p)| polygon(Some(p), &format!("geometry.coordinates[{n}]"), ctx))
                .collect::<Result<_>>()?
        }
        other => {
            return Err(ctx.bad(
                "geometry.type",
                format!("needs Polygon or MultiPolygon, found {other:?}"),
            ));
        }
    };
    Ok(Zone {
        identifier,
        restriction: Restriction::Prohibited,
        volumes: polygons
            .into_iter()
            .map(|p| Volume {
                shape: Shape::Polygon(p),
                lower,
                upper,
            })
            .collect(),
        windows: Vec::new(),
    })
}
