//! Dates and times as seconds since the Unix epoch, from the ISO 8601 form zone files use.

use super::super::{GeoError, Result};

/// Seconds since 1970-01-01T00:00:00Z of an ISO 8601 date and time: `YYYY-MM-DDTHH:MM[:SS[.f]]`
/// followed by `Z` or an offset `±HH:MM` (a space may stand for `T`; no offset means UTC), or a
/// bare date `YYYY-MM-DD` (its midnight, UTC). Leap seconds are not counted.
///
/// ```
/// use dastar_grid::geo::parse_datetime;
/// assert_eq!(parse_datetime("1970-01-02T00:00:00Z")?, 86_400.0);
/// assert_eq!(parse_datetime("2000-03-01T01:30:00+01:00")?, 951_870_600.0);
/// # Ok::<(), dastar_grid::geo::GeoError>(())
/// ```
///
/// # Errors
/// [`GeoError::BadTime`] for anything else, or fields out of range.
pub fn parse_datetime(text: &str) -> Result<f64> {
    let bad = |reason| GeoError::BadTime {
        value: text.to_owned(),
        reason,
    };
    let s = text.trim();
    let num = |part: &str| -> Result<i64> {
        if part.is_empty() || !part.bytes().all(|b| b.is_ascii_digit()) {
            return Err(bad(
                "expected YYYY-MM-DDTHH:MM:SS with Z or an offset ±HH:MM",
            ));
        }
        part.parse().map_err(|_| bad("a field is too long"))
    };
    let (date, rest) = match s.find(['T', 't', ' ']) {
        Some(at) => (&s[..at], &s[at + 1..]),
        None => (s, ""),
    };
    let mut d = date.split('-');
    let (Some(y), Some(m), Some(day), None) = (d.next(), d.next(), d.next(), d.next()) else {
        return Err(bad("expected a date YYYY-MM-DD"));
    };
    let (y, m, day) = (num(y)?, num(m)?, num(day)?);
    if !(1..=12).contains(&m) || day < 1 || day > days_in_month(y, m) {
        return Err(bad("month or day out of range"));
    }
    let (clock, offset_s) = split_offset(rest).ok_or_else(|| bad("bad UTC offset"))?;
    let mut seconds = 0.0;
    if !clock.is_empty() {
        let mut c = clock.split(':');
        let (h, min) = (c.next().unwrap_or(""), c.next().unwrap_or(""));
        let sec = c.next().unwrap_or("0");
        if c.next().is_some() {
            return Err(bad("expected HH:MM:SS"));
        }
        let (h, min) = (num(h)?, num(min)?);
        let (whole, frac) = sec.split_once('.').unwrap_or((sec, ""));
        let whole = num(whole)?;
        let frac = if frac.is_empty() {
            0.0
        } else {
            num(frac)?;
            format!("0.{frac}")
                .parse::<f64>()
                .map_err(|_| bad("bad fraction"))?
        };
        if h > 23 || min > 59 || whole > 60 {
            return Err(bad("hour, minute or second out of range"));
        }
        seconds = (h * 3600 + min * 60 + whole) as f64 + frac;
    }
    Ok((days_from_civil(y, m, day) * 86_400) as f64 + seconds - offset_s as f64)
}

/// The clock part and the offset in seconds east of UTC, from `HH:MM:SS[.f](Z|±HH:MM)?`.
fn split_offset(rest: &str) -> Option<(&str, i64)> {
    if let Some(clock) = rest.strip_suffix(['Z', 'z']) {
        return Some((clock, 0));
    }
    let Some(at) = rest.rfind(['+', '-']) else {
        return Some((rest, 0));
    };
    let (clock, off) = (&rest[..at], &rest[at..]);
    let sign = if off.starts_with('-') { -1 } else { 1 };
    let digits: String = off[1..].chars().filter(|c| *c != ':').collect();
    if digits.len() != 4 || !digits.bytes().all(|b| b.is_ascii_digit()) {
        return None;
    }
    let (h, m): (i64, i64) = (digits[..2].parse().ok()?, digits[2..].parse().ok()?);
    (h <= 23 && m <= 59).then_some((clock, sign * (h * 3600 + m * 60)))
}

fn is_leap(y: i64) -> bool {
    (y % 4 == 0 && y % 100 != 0) || y % 400 == 0
}

fn days_in_month(y: i64, m: i64) -> i64 {
    match m {
        2 if is_leap(y) => 29,
        2 => 28,
        4 | 6 | 9 | 11 => 30,
        _ => 31,
    }
}

/// Days from 1970-01-01 to the proleptic Gregorian date `y-m-d` (H. Hinnant's algorithm).
fn days_from_civil(y: i64, m: i64, d: i64) -> i64 {
    let y = if m <= 2 { y - 1 } else { y };
    let era = y.div_euclid(400);
    let yoe = y - era * 400;
    let mp = (m + 9) % 12;
    let doy = (153 * mp + 2) / 5 + d - 1;
    let doe = yoe * 365 + yoe / 4 - yoe / 100 + doy;
    era * 146_097 + doe - 719_468
}
