//! What a GeoTIFF says beside its pixels: the geokeys of its map registration (OGC GeoTIFF 1.1)
//! and the `GDAL_METADATA` XML that GDAL and rasterio read band descriptions, wavelengths and
//! scale factors from.

use super::ifd::Ifd;
use crate::io::georef::Georef;

pub const MODEL_PIXEL_SCALE: u16 = 33550;
pub const MODEL_TIEPOINT: u16 = 33922;
pub const GEO_KEY_DIRECTORY: u16 = 34735;
pub const GDAL_METADATA: u16 = 42112;
pub const GDAL_NODATA: u16 = 42113;

/// The geokey tags of `georef`: `ModelPixelScale` (Δx, Δy, 0), one `ModelTiepoint` tying raster
/// point (0, 0) — the upper-left corner of the first pixel, *PixelIsArea* — to the map
/// coordinates of that corner (docs/theory.md eq. 30), and a `GeoKeyDirectory` naming the CRS by
/// its EPSG code (every [`Crs`](crate::io::georef::Crs) mottle knows has one, so no WKT in
/// `GeoAsciiParams` is needed): projected systems by `ProjectedCSTypeGeoKey` in metres,
/// geographic ones by `GeographicTypeGeoKey` in degrees.
pub fn add_geokeys(ifd: &mut Ifd, georef: &Georef) {
    let t = &georef.transform;
    ifd.doubles(MODEL_PIXEL_SCALE, &[t.pixel_size[0], t.pixel_size[1], 0.0]);
    ifd.doubles(
        MODEL_TIEPOINT,
        &[0.0, 0.0, 0.0, t.origin[0], t.origin[1], 0.0],
    );
    let code = georef.crs.epsg() as u16;
    // (key id, tag holding the value (0: the value itself), count, value), sorted by key id.
    let keys: Vec<[u16; 4]> = if georef.crs.is_geographic() {
        vec![
            [1024, 0, 1, 2],    // GTModelTypeGeoKey: geographic
            [1025, 0, 1, 1],    // GTRasterTypeGeoKey: PixelIsArea
            [2048, 0, 1, code], // GeographicTypeGeoKey
            [2054, 0, 1, 9102], // GeogAngularUnitsGeoKey: degrees
        ]
    } else {
        vec![
            [1024, 0, 1, 1],    // GTModelTypeGeoKey: projected
            [1025, 0, 1, 1],    // GTRasterTypeGeoKey: PixelIsArea
            [3072, 0, 1, code], // ProjectedCSTypeGeoKey
            [3076, 0, 1, 9001], // ProjLinearUnitsGeoKey: metres
        ]
    };
    // Header: directory version 1, revision 1.0, number of keys.
    let mut dir = vec![1, 1, 0, keys.len() as u16];
    dir.extend(keys.iter().flatten());
    ifd.shorts(GEO_KEY_DIRECTORY, &dir);
}

/// What the `GDAL_METADATA` tag says of the image and of each band (0-based).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct BandMetadata {
    /// The image's description (dataset item `DESCRIPTION`... kept as `mottle_description`, GDAL
    /// reserves `DESCRIPTION` for bands).
    pub description: Option<String>,
    /// One name a band: rasterio's `descriptions`.
    pub band_names: Vec<String>,
    /// Centre wavelengths and full widths at half maximum, in µm.
    pub wavelengths_um: Option<Vec<f64>>,
    pub fwhm_um: Option<Vec<f64>>,
    /// Physical value = stored value × scale (uint16 reflectance: 1/10000); GDAL's band
    /// `SCALE`/`OFFSET`, rasterio's `scales`/`offsets`.
    pub scale: Option<f64>,
}

impl BandMetadata {
    /// The XML document, or `None` when there is nothing to say.
    ///
    /// Per band: `DESCRIPTION` (role description), `SCALE`/`OFFSET` (roles scale, offset), the
    /// items `wavelength`, `fwhm` and `wavelength_units` that GDAL's ENVI driver uses (so a
    /// cube's band metadata read the same from either format), and `CENTRAL_WAVELENGTH_UM` /
    /// `FWHM_UM` in the `IMAGERY` domain of GDAL 3.10 and later.
    pub fn to_xml(&self) -> Option<String> {
        let mut items: Vec<String> = Vec::new();
        let mut item = |name: &str, sample: Option<usize>, extra: &str, value: &str| {
            let sample = sample.map_or(String::new(), |s| format!(" sample=\"{s}\""));
            items.push(format!(
                "  <Item name=\"{name}\"{sample}{extra}>{}</Item>",
                escape(value)
            ));
        };
        if let Some(d) = &self.description {
            item("mottle_description", None, "", d);
        }
        if self.wavelengths_um.is_some() {
            item("wavelength_units", None, "", "Micrometers");
        }
        for (k, name) in self.band_names.iter().enumerate() {
            item("DESCRIPTION", Some(k), " role=\"description\"", name);
            if let Some(w) = self.wavelengths_um.as_ref().and_then(|w| w.get(k)) {
                item("wavelength", Some(k), "", &w.to_string());
                item("wavelength_units", Some(k), "", "Micrometers");
                item(
                    "CENTRAL_WAVELENGTH_UM",
                    Some(k),
                    " domain=\"IMAGERY\"",
                    &w.to_string(),
                );
            }
            if let Some(f) = self.fwhm_um.as_ref().and_then(|f| f.get(k)) {
                item("fwhm", Some(k), "", &f.to_string());
                item("FWHM_UM", Some(k), " domain=\"IMAGERY\"", &f.to_string());
            }
            if let Some(s) = self.scale {
                item("SCALE", Some(k), " role=\"scale\"", &s.to_string());
                item("OFFSET", Some(k), " role=\"offset\"", "0");
            }
        }
        (!items.is_empty())
            .then(|| format!("<GDALMetadata>\n{}\n</GDALMetadata>", items.join("\n")))
    }
}

/// XML text with `&`, `<`, `>` and `"` escaped.
fn escape(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            c => out.push(c),
        }
    }
    out
}

/// The `GDAL_NODATA` text of `value` (`nan` for NaN, as GDAL writes it).
pub fn nodata_text(value: f64) -> String {
    if value.is_nan() {
        "nan".to_string()
    } else {
        value.to_string()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn band_items_are_numbered_from_zero_and_escaped() {
        let m = BandMetadata {
            description: Some("a <b> & c".into()),
            band_names: vec!["0.4 um".into(), "0.5 um".into()],
            wavelengths_um: Some(vec![0.4, 0.5]),
            fwhm_um: None,
            scale: Some(0.0001),
        };
        let x = m.to_xml().unwrap();
        assert!(
            x.contains("<Item name=\"mottle_description\">a &lt;b&gt; &amp; c</Item>"),
            "{x}"
        );
        assert!(x.contains(
            "<Item name=\"DESCRIPTION\" sample=\"1\" role=\"description\">0.5 um</Item>"
        ));
        assert!(x.contains("<Item name=\"wavelength\" sample=\"0\">0.4</Item>"));
        assert!(x.contains("<Item name=\"SCALE\" sample=\"1\" role=\"scale\">0.0001</Item>"));
        assert_eq!(BandMetadata::default().to_xml(), None);
        assert_eq!(nodata_text(-9999.0), "-9999");
        assert_eq!(nodata_text(f64::NAN), "nan");
    }
}
