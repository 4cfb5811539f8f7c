//! The mission file formats: QGroundControl `.plan` JSON, "QGC WPL 110", KML and `GeoJSON`.

use std::fmt::Write as _;

use serde_json::{Value, json};

use dastar_grid::geo::Shape;

use super::{AltitudeFrame, Mission};

/// `MAV_AUTOPILOT_PX4`: PX4 reads relative, AMSL and terrain frames; ArduPilot loads the same
/// items from the waypoint file.
const FIRMWARE_PX4: u32 = 12;
/// `MAV_TYPE_QUADROTOR`.
const VEHICLE_QUADROTOR: u32 = 2;

/// A number for JSON: `null` for `NaN`.
fn number(v: f64) -> Value {
    if v.is_finite() { json!(v) } else { Value::Null }
}

impl Mission {
    /// The mission as a QGroundControl plan (`fileType` "Plan", version 1, mission version 2):
    /// simple items, the planned home position, and an empty geofence and rally point list.
    pub fn to_plan_json(&self) -> String {
        // QGroundControl's altitude modes: 1 relative, 2 absolute (AMSL), 4 terrain frame.
        let mode = match self.altitude_frame {
            AltitudeFrame::Relative => 1,
            AltitudeFrame::Amsl => 2,
            AltitudeFrame::Terrain => 4,
        };
        let items: Vec<Value> = self
            .items
            .iter()
            .enumerate()
            .map(|(k, item)| {
                let mut v = json!({
                    "type": "SimpleItem",
                    "autoContinue": true,
                    "command": item.command,
                    "doJumpId": k + 1,
                    "frame": item.frame,
                    "params": item.params.iter().map(|&p| number(p)).collect::<Vec<_>>(),
                });
                if item.frame != super::MAV_FRAME_MISSION {
                    v["AMSLAltAboveTerrain"] = Value::Null;
                    v["Altitude"] = number(item.params[6]);
                    v["AltitudeMode"] = json!(mode);
                }
                v
            })
            .collect();
        let plan = json!({
            "fileType": "Plan",
            "version": 1,
            "groundStation": "dastar",
            "mission": {
                "version": 2,
                "firmwareType": FIRMWARE_PX4,
                "vehicleType": VEHICLE_QUADROTOR,
                "globalPlanAltitudeMode": mode,
                "cruiseSpeed": self.cruise_mps,
                "hoverSpeed": self.cruise_mps,
                "items": items,
                "plannedHomePosition": self.home.iter().map(|&v| number(v)).collect::<Vec<_>>(),
            },
            "geoFence": self.geofence_json(),
            "rallyPoints": { "version": 2, "points": [] },
        });
        let mut text = serde_json::to_string_pretty(&plan).unwrap_or_default();
        text.push('\n');
        text
    }

    /// QGroundControl's `geoFence`: exclusion circles and polygons, `[lat, lon]` vertices, a
    /// polygon's closing vertex dropped.
    fn geofence_json(&self) -> Value {
        let mut circles = Vec::new();
        let mut polygons = Vec::new();
        for shape in &self.fence {
            match shape {
                Shape::Circle { center, radius_m } => circles.push(json!({
                    "circle": { "center": [number(center[1]), number(center[0])], "radius": number(*radius_m) },
                    "inclusion": false,
                    "version": 1,
                })),
                Shape::Polygon(rings) => {
                    let outer = &rings[0];
                    let open = &outer[..outer.len() - 1];
                    polygons.push(json!({
                        "inclusion": false,
                        "polygon": open.iter().map(|p| json!([number(p[1]), number(p[0])])).collect::<Vec<_>>(),
                        "version": 1,
                    }));
                }
            }
        }
        json!({ "version": 2, "circles": circles, "polygons": polygons })
    }

    /// The mission as a "QGC WPL 110" waypoint file: item 0 is the home position (AMSL), then
    /// the mission items, tab-separated, numbers at full precision.
    pub fn to_wpl(&self) -> String {
        let mut out = String::from("QGC WPL 110\n");
        let [lat, lon, alt] = self.home;
        let _ = writeln!(out, "0\t1\t0\t16\t0\t0\t0\t0\t{lat}\t{lon}\t{alt}\t1");
        for (k, item) in self.items.iter().enumerate() {
            let p = item.params.map(|v| {
                if v.is_nan() {
                    "nan".to_owned()
                } else {
                    v.to_string()
                }
            });
            let _ = writeln!(
                out,
                "{}\t0\t{}\t{}\t{}\t{}\t{}\t{}\t{}\t{}\t{}\t1",
                k + 1,
                item.frame,
                item.command,
                p[0],
                p[1],
                p[2],
                p[3],
                p[4],
                p[5],
                p[6]
            );
        }
        out
    }

    /// The legs as a KML `LineString` at absolute (AMSL) altitudes, for Google Earth.
    pub fn to_kml(&self) -> String {
        let coords: Vec<String> = self
            .track
            .iter()
            .map(|[lon, lat, alt]| format!("{lon},{lat},{alt}"))
            .collect();
        format!(
            "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n\
             <kml xmlns=\"http://www.opengis.net/kml/2.2\">\n<Document>\n<Placemark>\n\
             <name>dastar route</name>\n<LineString>\n<altitudeMode>absolute</altitudeMode>\n\
             <coordinates>\n{}\n</coordinates>\n</LineString>\n</Placemark>\n</Document>\n</kml>\n",
            coords.join("\n")
        )
    }

    /// The legs as a `GeoJSON` `LineString` feature, `[lon, lat, alt]` with AMSL altitudes.
    pub fn to_geojson(&self) -> String {
        let feature = json!({
            "type": "FeatureCollection",
            "features": [{
                "type": "Feature",
                "properties": {
                    "name": "dastar route",
                    "altitude": "metres above mean sea level",
                    "max_deviation_m": self.legs.max_deviation_m,
                    "min_clearance_m": self.legs.min_clearance_m,
                },
                "geometry": {
                    "type": "LineString",
                    "coordinates": self.track.iter().map(|p| p.to_vec()).collect::<Vec<_>>(),
                },
            }],
        });
        let mut text = serde_json::to_string_pretty(&feature).unwrap_or_default();
        text.push('\n');
        text
    }
}
