//! ENVI's `map info`: `{projection, ref x, ref y, x, y, Δx, Δy, [zone, North|South,] datum,
//! units=…[, rotation=…]}`. The reference pixel is 1-based and (1, 1) is the upper-left *corner*
//! of the upper-left pixel, so the map coordinates of texel corner (col, row) are
//! x + (col + 1 − ref x)·Δx, y − (row + 1 − ref y)·Δy (docs/theory.md eq. 30).

use super::{Crs, Datum, GeoTransform, Georef};
use crate::error::{Error, Result};

fn datum_name(d: Datum) -> &'static str {
    match d {
        Datum::Wgs84 => "WGS-84",
        Datum::Nad83 => "North America 1983",
    }
}

fn parse_datum(s: &str) -> Option<Datum> {
    let k: String = s
        .chars()
        .filter(|c| c.is_ascii_alphanumeric())
        .collect::<String>()
        .to_ascii_lowercase();
    match k.as_str() {
        "wgs84" => Some(Datum::Wgs84),
        "northamerica1983" | "nad83" => Some(Datum::Nad83),
        _ => None,
    }
}

/// The `map info` value (without braces) and the `coordinate system string` (WKT) of `georef`.
pub fn format_map_info(georef: &Georef) -> (String, String) {
    let t = &georef.transform;
    let coords = format!(
        "1, 1, {}, {}, {}, {}",
        t.origin[0], t.origin[1], t.pixel_size[0], t.pixel_size[1]
    );
    let info = match georef.crs {
        Crs::Geographic(d) => format!(
            "Geographic Lat/Lon, {coords}, {}, units=Degrees",
            datum_name(d)
        ),
        Crs::Utm { datum, zone, north } => format!(
            "UTM, {coords}, {zone}, {}, {}, units=Meters",
            if north { "North" } else { "South" },
            datum_name(datum)
        ),
    };
    (info, georef.crs.wkt())
}

/// Parse a `map info` value (braces removed) of the ENVI header `hdr` (named in messages).
pub fn parse_map_info(value: &str, hdr: &str) -> Result<Georef> {
    let fields: Vec<&str> = value.split(',').map(str::trim).collect();
    let bad = |msg: String| Error::invalid(format!("{hdr}: map info {{{value}}}: {msg}"));
    let mut positional = Vec::new();
    for f in &fields {
        if let Some((key, v)) = f.split_once('=') {
            let key = key.trim().to_ascii_lowercase();
            let v = v.trim();
            match key.as_str() {
                "rotation" => {
                    let r: f64 = v
                        .parse()
                        .map_err(|_| bad(format!("rotation={v} is not a number")))?;
                    if r != 0.0 {
                        return Err(bad(format!(
                            "rotation={r}: a rotated grid cannot be placed; expected a north-up \
                             image (rotation 0)"
                        )));
                    }
                }
                "units" => {}
                _ => {}
            }
        } else {
            positional.push(*f);
        }
    }
    let number = |i: usize, what: &str| -> Result<f64> {
        let s = positional
            .get(i)
            .ok_or_else(|| bad(format!("missing {what} (field {})", i + 1)))?;
        s.parse::<f64>()
            .ok()
            .filter(|v| v.is_finite())
            .ok_or_else(|| bad(format!("{what} `{s}` is not a finite number")))
    };
    let name = positional.first().copied().unwrap_or("");
    let (rx, ry) = (number(1, "reference column")?, number(2, "reference row")?);
    let (x, y) = (number(3, "x")?, number(4, "y")?);
    let (dx, dy) = (number(5, "x pixel size")?, number(6, "y pixel size")?);
    let datum_at = |i: usize| -> Result<Datum> {
        let s = positional.get(i).copied().unwrap_or("");
        parse_datum(s).ok_or_else(|| {
            bad(format!(
                "datum `{s}`: expected WGS-84 or North America 1983"
            ))
        })
    };
    let crs = match name.to_ascii_lowercase().as_str() {
        "utm" => {
            let zone = number(7, "UTM zone")?;
            if !((1.0..=60.0).contains(&zone) && zone.fract() == 0.0) {
                return Err(bad(format!("UTM zone {zone}: expected 1 to 60")));
            }
            let north = match positional.get(8).map(|s| s.to_ascii_lowercase()) {
                Some(h) if h == "north" => true,
                Some(h) if h == "south" => false,
                _ => return Err(bad("expected North or South after the UTM zone".into())),
            };
            let datum = datum_at(9)?;
            let crs = Crs::Utm {
                datum,
                zone: zone as u8,
                north,
            };
            // Validate against the described set (NAD83 has zones 1–23 only).
            Crs::from_epsg(crs.epsg(), hdr)?
        }
        "geographic lat/lon" => Crs::Geographic(datum_at(7)?),
        _ => {
            return Err(bad(format!(
                "projection `{name}` is not one mottle can place: expected UTM or Geographic \
                 Lat/Lon (reproject the image first)"
            )));
        }
    };
    let origin = [x - (rx - 1.0) * dx, y + (ry - 1.0) * dy];
    let transform = GeoTransform::new(origin, [dx, dy], &format!("{hdr}: map info"))?;
    Ok(Georef { transform, crs })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn utm_map_info_round_trips() {
        let g = parse_map_info(
            "UTM, 1.000, 1.000, 500000.0, 4200000.0, 30.0, 30.0, 33, North, WGS-84, units=Meters",
            "a.hdr",
        )
        .unwrap();
        assert_eq!(g.crs.epsg(), 32633);
        assert_eq!(g.transform.origin, [500000.0, 4200000.0]);
        let (text, wkt) = format_map_info(&g);
        assert_eq!(
            text,
            "UTM, 1, 1, 500000, 4200000, 30, 30, 33, North, WGS-84, units=Meters"
        );
        assert!(wkt.contains("32633"));
        assert_eq!(parse_map_info(&text, "b.hdr").unwrap(), g);
    }

    #[test]
    fn reference_pixel_other_than_corner_is_moved_to_the_corner() {
        // Reference at the centre of the upper-left pixel (1.5, 1.5).
        let g = parse_map_info(
            "UTM, 1.5, 1.5, 500015, 4199985, 30, 30, 10, South, WGS-84",
            "a.hdr",
        )
        .unwrap();
        assert_eq!(g.transform.origin, [500000.0, 4200000.0]);
        assert_eq!(g.crs.epsg(), 32710);
        let geo = parse_map_info(
            "Geographic Lat/Lon, 1, 1, -120.5, 38.25, 0.25, 0.125, North America 1983, units=Degrees",
            "g.hdr",
        )
        .unwrap();
        assert_eq!(geo.crs.epsg(), 4269);
    }

    #[test]
    fn rotation_unknown_projection_and_bad_fields_are_refused() {
        for (v, needle) in [
            (
                "UTM, 1, 1, 0, 0, 1, 1, 33, North, WGS-84, rotation=30",
                "rotation=30",
            ),
            ("Arbitrary, 1, 1, 0, 0, 1, 1", "projection `Arbitrary`"),
            ("UTM, 1, 1, 0, 0, 1, 1, 61, North, WGS-84", "zone 61"),
            ("UTM, 1, 1, 0, 0, 1, 1, 33, East, WGS-84", "North or South"),
            ("UTM, 1, 1, 0, 0, 1, 1, 33, North, Clarke", "datum `Clarke`"),
            ("UTM, 1, 1, 0, x, 1, 1, 33, North, WGS-84", "y `x`"),
            ("UTM, 1, 1, 0, 0, 1, -1, 33, North, WGS-84", "north-up"),
            ("UTM, 1, 1, 0, 0, 1, 1, 30, North, NAD83", "EPSG:26930"),
        ] {
            let e = parse_map_info(v, "m.hdr").unwrap_err().to_string();
            assert!(e.contains("m.hdr") && e.contains(needle), "{v}: {e}");
        }
    }
}
