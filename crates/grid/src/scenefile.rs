//! A small text format for [`Scene`]s of boxes (the `--scene` files of `dastar compare`):
//! [`parse_scene`], [`read_scene`] and [`format_scene`], which round-trip.
use std::fmt::Write as _;
use std::path::Path;

use nalgebra::Point3;

use crate::{Aabb, GridError, Mover, Result, Scene};

/// The newest scene-file version: 2 adds `mover` lines.
const LATEST_VERSION: u32 = 2;

/// Axis names in scene-file messages.
const AXES: [&str; 3] = ["x", "y", "z"];

/// Parses a scene file (the `--scene` format of `dastar compare`): a text file of axis-aligned boxes,
/// world frame (ENU, z up), metres.
///
/// - `#` starts a comment that runs to the end of the line; blank lines are skipped.
/// - Numbers are separated by whitespace, commas, or both.
/// - Exactly one line `bounds min_x min_y min_z max_x max_y max_z` gives the map's bounds
///   (`min < max` on every axis).
/// - Every other line is one obstacle, `min_x min_y min_z max_x max_y max_z` (`min ≤ max`;
///   flat boxes are allowed, and boxes may reach outside the bounds, as in [`Scene::new`]).
/// - Version 2 adds moving boxes ([`Mover`]). A file that has them says `version 2` on a line
///   before them; a file without a `version` line is version 1, the format above, and reads as
///   it always did. A mover is one line `mover once|loop size_x size_y size_z` followed by its
///   knots, four numbers `t x y z` each (seconds, and the box centre in metres): `once` holds
///   the end positions, `loop` repeats the path (see [`Mover`]).
///
/// `source` names the input in error messages (a file name, or `<memory>`).
///
/// ```
/// use dastar_grid::parse_scene;
///
/// let text = "\
/// bounds 0 0 0 60 50 20   # the paper's 60 × 50 × 20 m map
/// 10 10 0  14 16 12   # a 12 m tower
/// 30, 20, 0, 38, 26, 8
/// ";
/// let scene = parse_scene(text, "<memory>")?;
/// assert_eq!(scene.bounds().to_array(), [0.0, 0.0, 0.0, 60.0, 50.0, 20.0]);
/// assert_eq!(scene.obstacles().len(), 2);
/// assert_eq!(scene.obstacles()[1].to_array(), [30.0, 20.0, 0.0, 38.0, 26.0, 8.0]);
///
/// let moving = parse_scene("version 2\nbounds 0 0 0 60 50 20\nmover loop 2 2 1  0 5 5 3  10 25 5 3  20 5 5 3\n", "<memory>")?;
/// assert_eq!(moving.movers()[0].period_s(), Some(20.0));
/// assert_eq!(moving.movers_at(5.0)?[0].to_array(), [14.0, 4.0, 2.5, 16.0, 6.0, 3.5]);
///
/// let bad = parse_scene("bounds 0 0 0 10 10 10\n1 2 3 4 5\n", "city.txt").unwrap_err();
/// assert_eq!(bad.to_string(), "city.txt:2: expected 6 numbers (min_x min_y min_z max_x max_y max_z), got 5");
/// # Ok::<(), dastar_grid::GridError>(())
/// ```
///
/// # Errors
/// [`GridError::MapFormat`] naming `source`, the 1-based line and the
/// offending value: a field that is not a finite number, a line without six numbers, a box with
/// `min > max` or bounds without `min < max` on some axis, a second `bounds` line, or none; a
/// `version` other than 1 or 2, or after the first box; a `mover` line in a version-1 file, or
/// one whose kind, size or knots are malformed (the message gives the [`Mover`] error).
pub fn parse_scene(text: &str, source: &str) -> Result<Scene> {
    let error = |line: usize, message: String| GridError::MapFormat {
        path: source.to_owned(),
        line,
        message,
    };
    let mut bounds: Option<(usize, Aabb)> = None;
    let mut obstacles = Vec::new();
    let mut movers = Vec::new();
    let mut version: Option<u32> = None;
    let mut lines = 0;
    for (n, text_line) in text.lines().enumerate() {
        let line = n + 1;
        lines = line;
        let content = text_line
            .split_once('#')
            .map_or(text_line, |(before, _)| before);
        let mut fields = content
            .split(|c: char| c == ',' || c.is_whitespace())
            .filter(|f| !f.is_empty())
            .peekable();
        let Some(&first) = fields.peek() else {
            continue;
        };
        if first == "version" || first == "mover" {
            fields.next();
            let rest: Vec<&str> = fields.collect();
            let started = bounds.is_some() || !obstacles.is_empty();
            version_or_mover(first, &rest, &mut version, started, &mut movers)
                .map_err(|m| error(line, m))?;
            continue;
        }
        let is_bounds = first == "bounds";
        if is_bounds {
            fields.next();
        }
        let fields: Vec<&str> = fields.collect();
        if fields.len() != 6 {
            return Err(error(
                line,
                format!(
                    "expected 6 numbers (min_x min_y min_z max_x max_y max_z), got {}",
                    fields.len()
                ),
            ));
        }
        let mut v = [0.0; 6];
        for (slot, field) in v.iter_mut().zip(&fields) {
            *slot = box_number(field).map_err(|m| error(line, m))?;
        }
        let (min, max) = (Point3::new(v[0], v[1], v[2]), Point3::new(v[3], v[4], v[5]));
        if is_bounds {
            if let Some((first_line, _)) = bounds {
                return Err(error(
                    line,
                    format!("a second `bounds` line (the first is line {first_line})"),
                ));
            }
            if let Some(a) = (0..3).find(|&a| min[a] >= max[a]) {
                return Err(error(
                    line,
                    format!(
                        "bounds need min < max on every axis, got min_{0} = {1} and max_{0} = {2}",
                        AXES[a], min[a], max[a]
                    ),
                ));
            }
            bounds = Some((line, Aabb { min, max }));
        } else {
            if let Some(a) = (0..3).find(|&a| min[a] > max[a]) {
                return Err(error(
                    line,
                    format!(
                        "box has min_{0} = {1} > max_{0} = {2}",
                        AXES[a], min[a], max[a]
                    ),
                ));
            }
            obstacles.push(Aabb { min, max });
        }
    }
    let Some((_, bounds)) = bounds else {
        return Err(error(
            lines.max(1),
            "no `bounds min_x min_y min_z max_x max_y max_z` line".to_owned(),
        ));
    };
    let mut scene = Scene::new(bounds, obstacles)?;
    for mover in movers {
        scene.add_mover(mover);
    }
    Ok(scene)
}

/// One number of a box or `bounds` line.
fn box_number(field: &str) -> std::result::Result<f64, String> {
    match field.parse::<f64>() {
        Ok(x) if x.is_finite() => Ok(x),
        Ok(_) => Err(format!("{field:?} is not a finite number")),
        Err(_) if field.chars().next().is_some_and(char::is_alphabetic) => Err(format!(
            "{field:?} is not a number (a line is `bounds` and six numbers, or the six numbers of a box)"
        )),
        Err(_) => Err(format!("{field:?} is not a number")),
    }
}

/// A `version` line (sets `version`, which must come once and before `bounds` and the boxes:
/// not yet `started`) or a `mover` line (pushed to `movers`; needs version 2); `rest` follows
/// the keyword.
fn version_or_mover(
    keyword: &str,
    rest: &[&str],
    version: &mut Option<u32>,
    started: bool,
    movers: &mut Vec<Mover>,
) -> std::result::Result<(), String> {
    if keyword == "mover" {
        if version.unwrap_or(1) < 2 {
            return Err("a `mover` line needs `version 2` at the top of the file".to_owned());
        }
        movers.push(parse_mover(rest)?);
        return Ok(());
    }
    let v = match rest {
        [v] => v
            .parse::<u32>()
            .ok()
            .filter(|v| (1..=LATEST_VERSION).contains(v)),
        _ => None,
    };
    let Some(v) = v else {
        return Err(format!(
            "`version` takes one number, 1 to {LATEST_VERSION}, got {:?}",
            rest.join(" ")
        ));
    };
    if version.is_some() || started {
        return Err("`version` must come once, before `bounds` and the boxes".to_owned());
    }
    *version = Some(v);
    Ok(())
}

/// One `mover` line after its keyword: `once|loop size_x size_y size_z` and `t x y z` knots.
fn parse_mover(fields: &[&str]) -> std::result::Result<Mover, String> {
    let looped = match fields.first() {
        Some(&"once") => false,
        Some(&"loop") => true,
        other => {
            return Err(format!(
                "a mover starts with `once` or `loop`, got {:?}",
                other.copied().unwrap_or("")
            ));
        }
    };
    let numbers = fields[1..]
        .iter()
        .map(|f| match f.parse::<f64>() {
            Ok(x) if x.is_finite() => Ok(x),
            _ => Err(format!("{f:?} is not a finite number")),
        })
        .collect::<std::result::Result<Vec<f64>, String>>()?;
    if numbers.len() < 7 || (numbers.len() - 3) % 4 != 0 {
        return Err(format!(
            "a mover needs its size (3 numbers) and knots of 4 numbers (t x y z), got {} numbers",
            numbers.len()
        ));
    }
    let size = nalgebra::Vector3::new(numbers[0], numbers[1], numbers[2]);
    let knots = numbers[3..]
        .chunks_exact(4)
        .map(|k| [k[0], k[1], k[2], k[3]])
        .collect();
    Mover::build(size, knots, looped).map_err(|e| e.to_string())
}

/// Reads a scene file; see [`parse_scene`] for the format.
///
/// # Errors
/// [`GridError::Io`] when the file cannot be read (or is not UTF-8 text),
/// then as [`parse_scene`].
pub fn read_scene(path: impl AsRef<Path>) -> Result<Scene> {
    let path = path.as_ref();
    let text = std::fs::read_to_string(path).map_err(|source| GridError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    parse_scene(&text, &path.display().to_string())
}

/// A scene in the [`parse_scene`] format: the `bounds` line, then one obstacle per line, then one
/// line per mover. A scene without movers is written in version 1 (no `version` line, as
/// readers of the first format expect); one with movers in version 2. Numbers are written in
/// Rust's shortest round-trip form, so parsing the text gives the same scene.
pub fn format_scene(scene: &Scene) -> String {
    let mut s = String::from("# dastar scene: min_x min_y min_z max_x max_y max_z, metres, z up\n");
    if !scene.movers().is_empty() {
        let _ = writeln!(
            s,
            "# mover once|loop size_x size_y size_z, then t x y z per knot (s, centre in m)"
        );
        let _ = writeln!(s, "version {LATEST_VERSION}");
    }
    let row = |b: &Aabb| b.to_array().map(|v| v.to_string()).join(" ");
    let _ = writeln!(s, "bounds {}", row(scene.bounds()));
    for b in scene.obstacles() {
        let _ = writeln!(s, "{}", row(b));
    }
    for m in scene.movers() {
        let kind = if m.is_looped() { "loop" } else { "once" };
        let size = m.size_m();
        let _ = write!(s, "mover {kind} {} {} {}", size.x, size.y, size.z);
        for k in m.knots() {
            let _ = write!(s, "  {} {} {} {}", k[0], k[1], k[2], k[3]);
        }
        s.push('\n');
    }
    s
}

#[cfg(test)]
#[allow(
    clippy::float_cmp,
    reason = "scene-file numbers are short decimals that parse to the same bits as the literals"
)]
mod tests {
    use super::*;

    /// The message of the error `parse_scene` gives for `text`.
    fn scene_error(text: &str) -> String {
        match parse_scene(text, "s.txt") {
            Err(e @ GridError::MapFormat { .. }) => e.to_string(),
            other => panic!("expected a format error, got {other:?}"),
        }
    }

    #[test]
    fn scene_files_take_comments_commas_and_crlf() {
        let scene = parse_scene(
            "# header\r\n\r\n  bounds 0,0,0, 10,10,5 # map\r\n1 2 0 3 4 5\r\n-1,-1,0,0.5,0.5,0\r\n",
            "s.txt",
        )
        .unwrap();
        assert_eq!(scene.bounds().to_array(), [0.0, 0.0, 0.0, 10.0, 10.0, 5.0]);
        assert_eq!(
            scene
                .obstacles()
                .iter()
                .map(Aabb::to_array)
                .collect::<Vec<_>>(),
            [
                [1.0, 2.0, 0.0, 3.0, 4.0, 5.0],
                [-1.0, -1.0, 0.0, 0.5, 0.5, 0.0]
            ]
        );
    }

    #[test]
    fn a_scene_file_without_bounds_is_rejected() {
        assert_eq!(
            scene_error("1 2 0 3 4 5\n# end\n"),
            "s.txt:2: no `bounds min_x min_y min_z max_x max_y max_z` line"
        );
        assert_eq!(
            scene_error(""),
            "s.txt:1: no `bounds min_x min_y min_z max_x max_y max_z` line"
        );
    }

    #[test]
    fn a_second_bounds_line_is_rejected() {
        assert_eq!(
            scene_error("bounds 0 0 0 1 1 1\n\nbounds 0 0 0 2 2 2\n"),
            "s.txt:3: a second `bounds` line (the first is line 1)"
        );
    }

    #[test]
    fn a_scene_line_needs_six_numbers() {
        assert_eq!(
            scene_error("bounds 0 0 0 1 1 1\n1 2 3 4 5 6 7\n"),
            "s.txt:2: expected 6 numbers (min_x min_y min_z max_x max_y max_z), got 7"
        );
        assert_eq!(
            scene_error("bounds\n"),
            "s.txt:1: expected 6 numbers (min_x min_y min_z max_x max_y max_z), got 0"
        );
    }

    #[test]
    fn a_scene_field_must_be_a_finite_number() {
        assert_eq!(
            scene_error("bounds 0 0 0 1 1 1\n0 0 0 1 1 x1\n"),
            "s.txt:2: \"x1\" is not a number (a line is `bounds` and six numbers, or the six numbers of a box)"
        );
        assert_eq!(
            scene_error("bounds 0 0 0 1 1 1\n0 0 0 1 1 1.2.3\n"),
            "s.txt:2: \"1.2.3\" is not a number"
        );
        assert_eq!(
            scene_error("bounds 0 0 0 inf 1 1\n"),
            "s.txt:1: \"inf\" is not a finite number"
        );
    }

    #[test]
    fn a_scene_box_needs_min_at_most_max() {
        assert_eq!(
            scene_error("bounds 0 0 0 9 9 9\n0 5 0 1 4 1\n"),
            "s.txt:2: box has min_y = 5 > max_y = 4"
        );
    }

    #[test]
    fn scene_bounds_need_volume() {
        assert_eq!(
            scene_error("bounds 0 0 3 9 9 3\n"),
            "s.txt:1: bounds need min < max on every axis, got min_z = 3 and max_z = 3"
        );
    }

    #[test]
    fn a_scene_with_movers_round_trips_and_one_without_stays_version_1() {
        let mut scene = parse_scene("bounds 0 0 0 10 10 5\n1 2 0 3 4 5\n", "s.txt").unwrap();
        let static_text = format_scene(&scene);
        assert!(!static_text.contains("version"), "{static_text}");
        assert_eq!(parse_scene(&static_text, "s.txt").unwrap(), scene);
        scene.add_mover(
            Mover::looped(
                nalgebra::Vector3::new(0.5, 1.0, 0.25),
                vec![
                    [0.0, 1.0, 1.0, 1.0],
                    [0.1, 2.0, 3.0, 1.0],
                    [0.7, 1.0, 1.0, 1.0],
                ],
            )
            .unwrap(),
        );
        scene.add_mover(
            Mover::new(nalgebra::Vector3::repeat(1.0), vec![[-2.5, 1e-7, 4.0, 3.0]]).unwrap(),
        );
        let text = format_scene(&scene);
        assert!(text.contains("\nversion 2\n"), "{text}");
        assert_eq!(parse_scene(&text, "s.txt").unwrap(), scene);
    }

    #[test]
    fn a_mover_line_needs_version_2() {
        assert_eq!(
            scene_error("bounds 0 0 0 9 9 9\nmover once 1 1 1 0 1 1 1\n"),
            "s.txt:2: a `mover` line needs `version 2` at the top of the file"
        );
        assert_eq!(
            scene_error("version 3\nbounds 0 0 0 9 9 9\n"),
            "s.txt:1: `version` takes one number, 1 to 2, got \"3\""
        );
        assert_eq!(
            scene_error("bounds 0 0 0 9 9 9\nversion 2\n"),
            "s.txt:2: `version` must come once, before `bounds` and the boxes"
        );
    }

    #[test]
    fn a_malformed_mover_line_names_the_problem() {
        let v2 = |line: &str| scene_error(&format!("version 2\nbounds 0 0 0 9 9 9\n{line}\n"));
        assert_eq!(
            v2("mover twice 1 1 1 0 1 1 1"),
            "s.txt:3: a mover starts with `once` or `loop`, got \"twice\""
        );
        assert_eq!(
            v2("mover once 1 1 1 0 1 1"),
            "s.txt:3: a mover needs its size (3 numbers) and knots of 4 numbers (t x y z), got 6 numbers"
        );
        assert_eq!(
            v2("mover once 1 1 1 0 1 1 nan"),
            "s.txt:3: \"nan\" is not a finite number"
        );
        assert_eq!(
            v2("mover once 1 0 1 0 1 1 1"),
            "s.txt:3: a mover's size must be finite and > 0 m on every axis, got [1.0, 0.0, 1.0]"
        );
        assert_eq!(
            v2("mover once 1 1 1  2 1 1 1  2 2 2 2"),
            "s.txt:3: mover knot 1 is at t = 2 s, not after the previous knot's 2 s"
        );
        assert!(v2("mover loop 1 1 1  0 1 1 1  2 2 2 2").contains("must end at its first knot"));
    }

    #[test]
    fn a_missing_scene_file_names_the_path() {
        let err = read_scene("/nonexistent/city.txt").unwrap_err();
        assert!(matches!(err, GridError::Io { .. }), "{err:?}");
        assert!(err.to_string().contains("/nonexistent/city.txt"), "{err}");
    }
}
