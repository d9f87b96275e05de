//! `[output]`: which products a render writes (`products`), their file format (`format`), the
//! data type of the cubes on the sensor's bands (`data_type`) and the interleave of the ENVI
//! cubes (`interleave`). Product names are checked against the render's table by the renderer,
//! which knows them (`render::products`); here every other value is checked and given its line.

use super::Loader;
use crate::error::Result;
use crate::io::cube_format::CubeFormat;
use crate::io::envi::{DataType, Interleave};
use crate::scene::SceneFile;

/// Stored value = physical value × this factor in a `uint16` cube (reflectance 0.5 → 5000), as
/// written in its ENVI header (`reflectance scale factor`) and as the GeoTIFF band scale
/// (1/10000). 10000 is the factor of AVIRIS-NG, EnMAP and Landsat surface-reflectance products.
pub const REFLECTANCE_SCALE_FACTOR: f64 = 10000.0;

/// `[output]` after loading.
#[derive(Debug, Clone, PartialEq)]
pub struct OutputSettings {
    /// The products asked for, as written (`None`: every product the scene has).
    pub products: Option<Vec<String>>,
    /// Where the list came from, for messages (`"[output] products (line 12)"`).
    pub products_origin: String,
    pub format: CubeFormat,
    /// `F32` or `U16` (scaled by [`REFLECTANCE_SCALE_FACTOR`]).
    pub data_type: DataType,
    pub interleave: Interleave,
}

impl Default for OutputSettings {
    fn default() -> Self {
        OutputSettings {
            products: None,
            products_origin: "[output] products".into(),
            format: CubeFormat::Envi,
            data_type: DataType::F32,
            interleave: Interleave::Bil,
        }
    }
}

impl Loader<'_> {
    pub(super) fn output(&self, file: &SceneFile) -> Result<OutputSettings> {
        let mut s = OutputSettings::default();
        let Some(cfg) = &file.output else {
            return Ok(s);
        };
        let c = cfg.get_ref();
        if let Some(p) = &c.products {
            s.products = Some(p.get_ref().clone());
            s.products_origin = format!(
                "{}: [output] products (line {})",
                self.src.path.display(),
                self.src.line_of(p.span().start)
            );
        }
        if let Some(f) = &c.format {
            s.format = CubeFormat::parse(f.get_ref()).ok_or_else(|| {
                self.src.error_at(
                    f.span(),
                    format!(
                        "[output] format = \"{}\": expected \"envi\", \"geotiff\" or \"cog\"",
                        f.get_ref()
                    ),
                )
            })?;
        }
        if let Some(d) = &c.data_type {
            s.data_type = match d.get_ref().to_ascii_lowercase().as_str() {
                "float32" => DataType::F32,
                "uint16" => DataType::U16,
                other => {
                    return Err(self.src.error_at(
                        d.span(),
                        format!(
                            "[output] data_type = \"{other}\": expected \"float32\" or \"uint16\" \
                             (reflectance × {REFLECTANCE_SCALE_FACTOR})"
                        ),
                    ));
                }
            };
        }
        if let Some(i) = &c.interleave {
            s.interleave =
                Interleave::parse(&i.get_ref().to_ascii_lowercase()).ok_or_else(|| {
                    self.src.error_at(
                        i.span(),
                        format!(
                            "[output] interleave = \"{}\": expected \"bil\", \"bsq\" or \"bip\"",
                            i.get_ref()
                        ),
                    )
                })?;
        }
        Ok(s)
    }
}
