//! The Earth–Sun distance on a date, for the 1/d² of the solar irradiance (docs/theory.md
//! eq. 42).

use crate::error::{Error, Result};

/// The first and last years a date may have: the low-precision solar formula of eq. 42 is
/// stated for 1950–2050 at 0.01° in longitude and stays within 10⁻⁴ AU over 1900–2100.
pub const YEARS: (i64, i64) = (1900, 2100);

/// The Earth–Sun distance (AU) at 12:00 UT of `date` (`YYYY-MM-DD`, years 1900–2100), by the
/// Astronomical Almanac's low-precision formula (docs/theory.md eq. 42):
///
/// n = JD − 2451545.0, g = 357.528° + 0.9856003°·n, R = 1.00014 − 0.01671·cos g − 0.00014·cos 2g.
pub fn earth_sun_distance(date: &str) -> Result<f64> {
    let (y, m, d) = parse_date(date)?;
    if !(YEARS.0..=YEARS.1).contains(&y) {
        return Err(Error::invalid(format!(
            "date = \"{date}\": the year {y} is outside {}–{} (the range of the Earth–Sun \
             distance formula)",
            YEARS.0, YEARS.1
        )));
    }
    // Days since 2000-01-01 12:00 UT (J2000.0) at 12:00 UT of the date.
    let n = (days_from_civil(y, m, d) - days_from_civil(2000, 1, 1)) as f64;
    let g = (357.528 + 0.985_600_3 * n).to_radians();
    Ok(1.000_14 - 0.016_71 * g.cos() - 0.000_14 * (2.0 * g).cos())
}

/// `YYYY-MM-DD` as (year, month, day), checked to be a day of the calendar.
fn parse_date(date: &str) -> Result<(i64, u32, u32)> {
    let bad = || {
        Error::invalid(format!(
            "date = \"{date}\": expected a calendar date YYYY-MM-DD (such as \"2026-06-21\")"
        ))
    };
    let parts: Vec<&str> = date.trim().split('-').collect();
    let [y, m, d] = parts[..] else {
        return Err(bad());
    };
    if y.len() != 4 || m.len() != 2 || d.len() != 2 {
        return Err(bad());
    }
    let (y, m, d): (i64, u32, u32) = (
        y.parse().map_err(|_| bad())?,
        m.parse().map_err(|_| bad())?,
        d.parse().map_err(|_| bad())?,
    );
    let leap = (y % 4 == 0 && y % 100 != 0) || y % 400 == 0;
    let days = [
        31,
        if leap { 29 } else { 28 },
        31,
        30,
        31,
        30,
        31,
        31,
        30,
        31,
        30,
        31,
    ];
    if !(1..=12).contains(&m) || d < 1 || d > days[m as usize - 1] {
        return Err(bad());
    }
    Ok((y, m, d))
}

/// Days from 1970-01-01 to a proleptic Gregorian date (H. Hinnant's `days_from_civil`).
fn days_from_civil(y: i64, m: u32, d: u32) -> i64 {
    let y = if m <= 2 { y - 1 } else { y };
    let era = y.div_euclid(400);
    let yoe = y - era * 400;
    let mp = (m as i64 + 9) % 12;
    let doy = (153 * mp + 2) / 5 + d as i64 - 1;
    let doe = yoe * 365 + yoe / 4 - yoe / 100 + doy;
    era * 146_097 + doe - 719_468
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn distance_follows_the_orbit() {
        // Perihelion (early January) ≈ 0.98329 AU, aphelion (early July) ≈ 1.01671 AU.
        let jan = earth_sun_distance("2026-01-03").unwrap();
        let jul = earth_sun_distance("2026-07-06").unwrap();
        assert!((jan - 0.98329).abs() < 1e-4, "{jan}");
        assert!((jul - 1.01669).abs() < 2e-4, "{jul}");
        assert_eq!(days_from_civil(1970, 1, 1), 0);
        assert_eq!(
            days_from_civil(2000, 3, 1) - days_from_civil(2000, 2, 28),
            2
        );
        for bad in [
            "2026-02-29",
            "2026-13-01",
            "26-01-01",
            "2026/01/01",
            "1899-12-31",
        ] {
            let e = earth_sun_distance(bad).unwrap_err().to_string();
            assert!(e.contains(bad), "{e}");
        }
        assert!(earth_sun_distance("2100-12-31").is_ok());
        assert!(
            earth_sun_distance("2101-01-01")
                .unwrap_err()
                .to_string()
                .contains("1900–2100")
        );
    }
}
