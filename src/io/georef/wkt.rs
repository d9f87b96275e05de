//! OGC WKT 1 (the form GDAL writes into ENVI headers) of the coordinate systems of [`Crs`], with
//! EPSG authority codes so that GDAL and rasterio identify them (`crs.to_epsg()`).
//!
//! Written by hand: the systems are few and their definitions fixed (EPSG registry: ellipsoids
//! 7030 WGS 84 and 7019 GRS 1980, datums 6326 and 6269, Transverse Mercator with scale 0.9996 and
//! false easting 500 000 m, false northing 10 000 000 m in the south); a projection library
//! would bring a database of thousands for these few strings.

use super::{Crs, Datum};

fn geogcs(datum: Datum) -> String {
    let (name, datum_name, spheroid, flattening, ellipsoid, datum_code, code) = match datum {
        Datum::Wgs84 => (
            "WGS 84",
            "WGS_1984",
            "WGS 84",
            "298.257223563",
            7030,
            6326,
            4326,
        ),
        Datum::Nad83 => (
            "NAD83",
            "North_American_Datum_1983",
            "GRS 1980",
            "298.257222101",
            7019,
            6269,
            4269,
        ),
    };
    format!(
        "GEOGCS[\"{name}\",DATUM[\"{datum_name}\",SPHEROID[\"{spheroid}\",6378137,{flattening},\
         AUTHORITY[\"EPSG\",\"{ellipsoid}\"]],AUTHORITY[\"EPSG\",\"{datum_code}\"]],\
         PRIMEM[\"Greenwich\",0,AUTHORITY[\"EPSG\",\"8901\"]],\
         UNIT[\"degree\",0.0174532925199433,AUTHORITY[\"EPSG\",\"9122\"]],\
         AUTHORITY[\"EPSG\",\"{code}\"]]"
    )
}

/// The WKT 1 string of `crs`.
pub(super) fn wkt(crs: Crs) -> String {
    match crs {
        Crs::Geographic(d) => geogcs(d),
        Crs::Utm { datum, zone, north } => {
            let name = match datum {
                Datum::Wgs84 => "WGS 84",
                Datum::Nad83 => "NAD83",
            };
            let hemisphere = if north { 'N' } else { 'S' };
            let central_meridian = 6 * zone as i32 - 183;
            let false_northing = if north { 0 } else { 10_000_000 };
            format!(
                "PROJCS[\"{name} / UTM zone {zone}{hemisphere}\",{},\
                 PROJECTION[\"Transverse_Mercator\"],PARAMETER[\"latitude_of_origin\",0],\
                 PARAMETER[\"central_meridian\",{central_meridian}],\
                 PARAMETER[\"scale_factor\",0.9996],PARAMETER[\"false_easting\",500000],\
                 PARAMETER[\"false_northing\",{false_northing}],\
                 UNIT[\"metre\",1,AUTHORITY[\"EPSG\",\"9001\"]],\
                 AXIS[\"Easting\",EAST],AXIS[\"Northing\",NORTH],\
                 AUTHORITY[\"EPSG\",\"{}\"]]",
                geogcs(datum),
                crs.epsg()
            )
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn utm_wkt_names_zone_meridian_and_code() {
        let w = wkt(Crs::Utm {
            datum: Datum::Wgs84,
            zone: 33,
            north: true,
        });
        assert!(
            w.starts_with("PROJCS[\"WGS 84 / UTM zone 33N\",GEOGCS[\"WGS 84\""),
            "{w}"
        );
        assert!(w.contains("PARAMETER[\"central_meridian\",15]"));
        assert!(w.contains("PARAMETER[\"false_northing\",0]"));
        assert!(w.ends_with("AUTHORITY[\"EPSG\",\"32633\"]]"));
        let s = wkt(Crs::Utm {
            datum: Datum::Wgs84,
            zone: 1,
            north: false,
        });
        assert!(s.contains("central_meridian\",-177]") && s.contains("10000000"));
        // Brackets balance.
        for t in [w, s, wkt(Crs::Geographic(Datum::Nad83))] {
            assert_eq!(t.matches('[').count(), t.matches(']').count());
        }
    }
}
