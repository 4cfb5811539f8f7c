#![expect(
    clippy::float_cmp,
    reason = "times and limits are exact in these cases"
)]

use nalgebra::Point3;

use super::*;
use crate::geo::{Dem, DemCrs, GeoFrame};
use crate::{GridIndex, VoxelGrid};

const ED269: &str = r#"{"features": [
  {"identifier": "P1", "restriction": "PROHIBITED",
   "geometry": [{"uomDimensions": "M", "lowerLimit": 0, "lowerVerticalReference": "AMSL",
     "upperLimit": 30, "upperVerticalReference": "AMSL",
     "horizontalProjection": {"type": "Circle", "center": [8.0, 47.0], "radius": 10}}]},
  {"identifier": "A1", "restriction": "REQ_AUTHORISATION",
   "geometry": [{"uomDimensions": "FT", "lowerLimit": 0, "lowerVerticalReference": "AGL",
     "upperLimit": 100, "upperVerticalReference": "AGL",
     "horizontalProjection": {"type": "Polygon", "coordinates": [[[8.0003, 47.0003], [8.0005, 47.0003], [8.0005, 47.0005], [8.0003, 47.0005], [8.0003, 47.0003]]]}}],
   "applicability": {"startDateTime": "2026-01-01T00:00:00Z", "endDateTime": "2026-01-02T00:00:00Z"}},
  {"identifier": "C1", "restriction": "CONDITIONAL",
   "geometry": [{"uomDimensions": "M", "horizontalProjection": {"type": "Circle", "center": [8.0, 47.0], "radius": 50}}]}
]}"#;

fn frame() -> GeoFrame {
    GeoFrame::new(8.0, 47.0, 0.0).unwrap()
}

fn grid() -> VoxelGrid {
    VoxelGrid::new([100, 100, 40], 1.0, Point3::new(-50.0, -50.0, 0.0)).unwrap()
}

#[test]
fn ed269_fields_are_read() {
    let z = Zones::from_json_str(ED269, "t").unwrap();
    assert_eq!(z.identifiers(), ["P1", "A1", "C1"]);
    let a1 = &z.zones[1];
    assert_eq!(a1.restriction, Restriction::ReqAuthorisation);
    let up = a1.volumes[0].upper.unwrap();
    assert!((up.value_m - 30.48).abs() < 1e-12 && up.reference == VerticalReference::Agl);
    assert_eq!(a1.windows, vec![[1_767_225_600.0, 1_767_312_000.0]]);
    assert!(a1.active_during(Some([1_767_300_000.0, 1_767_400_000.0])));
    assert!(!a1.active_during(Some([1_767_400_000.0, 1_767_500_000.0])));
}

#[test]
fn errors_name_the_feature_and_field() {
    let text = ED269.replace("\"radius\": 50", "\"radius\": -5");
    let err = Zones::from_json_str(&text, "t").unwrap_err();
    let GeoError::BadZone { feature, field, .. } = &err else {
        panic!("{err}")
    };
    assert_eq!(
        (*feature, field.as_str()),
        (2, "geometry[0].horizontalProjection.radius")
    );
    let text = ED269.replace("\"upperLimit\": 30,", "\"upperLimit\": -1,");
    assert!(matches!(
        Zones::from_json_str(&text, "t"),
        Err(GeoError::BadZone { feature: 0, ref field, .. }) if field == "geometry[0].lowerLimit"
    ));
    let text = ED269.replace("\"FT\"", "\"YD\"");
    assert!(matches!(
        Zones::from_json_str(&text, "t"),
        Err(GeoError::BadZone { feature: 1, .. })
    ));
}

#[test]
fn agl_zones_need_a_dem_unless_authorised() {
    let zones = Zones::from_json_str(ED269, "t").unwrap();
    let mut g = grid();
    let err = add_zones(&mut g, &frame(), &zones, &ZoneOptions::default(), None).unwrap_err();
    assert!(matches!(err, GeoError::AglZoneNeedsDem { .. }), "{err}");
    let opts = ZoneOptions {
        authorised: vec!["A1".into()],
        window: None,
    };
    let report = add_zones(&mut g, &frame(), &zones, &opts, None).unwrap();
    assert_eq!(report.blocking, ["P1"]);
    assert_eq!(report.not_blocking, 2);
    // The circle of 10 m at the origin, 0–30 m: the centre columns, not 12 m away.
    assert!(g.is_occupied(GridIndex::new(50, 50, 29)));
    assert!(!g.is_occupied(GridIndex::new(50, 50, 30)));
    assert!(
        g.is_occupied(GridIndex::new(59, 50, 0)),
        "9–10 m from the centre"
    );
    assert!(
        !g.is_occupied(GridIndex::new(61, 50, 0)),
        "11–12 m from the centre"
    );
}

#[test]
fn agl_limits_follow_the_dem() {
    // A flat DEM at 100 m around the origin: the zone's 0–100 ft AGL is 100–130.48 m AMSL.
    let [x0, y0] = [7.99, 47.01];
    let dem = Dem::from_heights(
        3,
        3,
        vec![100.0; 9],
        DemCrs::Wgs84,
        [x0, y0],
        [0.01, 0.01],
        true,
    )
    .unwrap();
    let zones = Zones::from_json_str(ED269, "t").unwrap();
    let mut g = VoxelGrid::new([100, 100, 50], 1.0, Point3::new(0.0, 0.0, 90.5)).unwrap();
    let report = add_zones(
        &mut g,
        &frame(),
        &zones,
        &ZoneOptions::default(),
        Some(&dem),
    )
    .unwrap();
    assert!(report.blocking.contains(&"A1".to_string()));
    let [x, y] = frame().to_local_xy(8.0004, 47.0004).unwrap();
    let (i, j) = (x.floor() as u32, y.floor() as u32);
    assert!(!g.is_occupied(GridIndex::new(i, j, 8)), "below the ground");
    assert!(g.is_occupied(GridIndex::new(i, j, 9)));
    assert!(g.is_occupied(GridIndex::new(i, j, 39)), "up to 130.48 m");
    assert!(!g.is_occupied(GridIndex::new(i, j, 40)), "above 130.48 m");
}

#[test]
fn windows_and_authorisations_select_zones() {
    let zones = Zones::from_json_str(ED269, "t").unwrap();
    let a = vec!["A1".to_string()];
    assert_eq!(zones.blocking(&a, None).count(), 1);
    assert_eq!(zones.blocking(&[], Some([0.0, 1.0])).count(), 1);
    assert_eq!(
        zones
            .blocking(&[], Some([1_767_225_600.0, 1_767_225_700.0]))
            .count(),
        2
    );
}

#[test]
fn geojson_polygons_with_heights() {
    let text = r#"{"type": "FeatureCollection", "features": [{"type": "Feature",
      "properties": {"name": "park", "lower_m": 5, "upper_m": 10},
      "geometry": {"type": "Polygon", "coordinates": [[[8.0, 47.0], [8.0002, 47.0], [8.0002, 47.0002], [8.0, 47.0002]]]}}]}"#;
    let zones = Zones::from_json_str(text, "t").unwrap();
    assert_eq!(zones.identifiers(), ["park"]);
    let mut g = grid();
    let report = add_zones(&mut g, &frame(), &zones, &ZoneOptions::default(), None).unwrap();
    assert_eq!(report.blocking, ["park"]);
    // The polygon spans about 15.2 × 22.2 m from the origin, cells 50.. in x and y.
    assert!(g.is_occupied(GridIndex::new(55, 55, 5)));
    assert!(g.is_occupied(GridIndex::new(55, 55, 9)));
    assert!(!g.is_occupied(GridIndex::new(55, 55, 10)));
    assert!(!g.is_occupied(GridIndex::new(55, 55, 4)));
    assert!(
        !g.is_occupied(GridIndex::new(49, 55, 7)),
        "west of the polygon"
    );
    assert!(
        !g.is_occupied(GridIndex::new(70, 55, 7)),
        "east of the polygon"
    );
    assert!(
        g.is_occupied(GridIndex::new(65, 71, 7)),
        "inside the north-east corner"
    );
}

#[test]
fn huge_files_and_bad_times_are_refused() {
    let ring: Vec<String> = (0..=MAX_ZONE_VERTICES)
        .map(|_| "[0,0]".to_owned())
        .collect();
    let text = format!(
        r#"{{"features": [{{"type": "Feature", "properties": {{}}, "geometry": {{"type": "Polygon", "coordinates": [[{}]]}}}}]}}"#,
        ring.join(",")
    );
    assert!(matches!(
        Zones::from_json_str(&text, "t"),
        Err(GeoError::ZonesTooLarge {
            what: "vertices",
            ..
        })
    ));
    assert!(matches!(
        parse_datetime("2026-02-30T00:00:00Z"),
        Err(GeoError::BadTime { .. })
    ));
    assert!(matches!(
        parse_datetime("tomorrow"),
        Err(GeoError::BadTime { .. })
    ));
    assert_eq!(parse_datetime("2026-01-01").unwrap(), 1_767_225_600.0);
}
