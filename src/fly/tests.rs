use super::*;
use crate::Error;
use approx::assert_relative_eq;

#[test]
fn resampling_keeps_the_ends_and_spacing() {
    let line = [Point3::origin(), Point3::new(10.2, 0.0, 0.0)];
    let r = resample_polyline(&line, 1.0);
    assert_eq!(r.first(), Some(&line[0]));
    assert_eq!(r.last(), Some(&line[1]));
    assert_eq!(r.len(), 11); // 0..=9, then 10.2 (10 dropped: 0.2 m short of the end)
    assert_relative_eq!(r[3].x, 3.0);
}

#[test]
fn zero_spacing_is_rejected() {
    let config = FlyConfig {
        waypoint_spacing_m: 0.0,
        ..FlyConfig::default()
    };
    assert!(matches!(
        config.validate(),
        Err(Error::InvalidConfig {
            field: "waypoint_spacing_m",
            ..
        })
    ));
}

#[test]
fn zero_maps_is_rejected() {
    let config = Table4Config {
        maps: 0,
        ..Table4Config::default()
    };
    assert!(matches!(
        config.validate(),
        Err(Error::InvalidConfig { field: "maps", .. })
    ));
}
