//! `radiance.hdr/.bil`, when the scene has `[radiometry]`: at-sensor radiance in
//! W m⁻² sr⁻¹ µm⁻¹ (docs/theory.md eq. 40 and 43), averaged over the pixel's hits like the
//! reflectance. Always float32 (`[output] data_type = "uint16"` scales reflectance cubes only).
//! Through the sensor stage when `[sensor]` has a PSF, noise or quantisation, with the ideal
//! cube as `radiance-ideal.hdr/.bil`.

use super::envi_product::sensor_cube_header;
use super::sensed::sensor_cube;
use crate::io::envi::DataType;
use crate::render::product::{OutputFile, OutputSpec, ProductKind};

pub const RADIANCE: &str = "radiance.bil";
pub const RADIANCE_IDEAL: &str = "radiance-ideal.bil";

/// The `data units` of the radiance header.
pub const RADIANCE_UNITS: &str = "W m-2 sr-1 um-1";

pub(super) const KIND: ProductKind = ProductKind {
    name: "radiance",
    files: &[
        OutputFile::data(RADIANCE),
        OutputFile::header("radiance.hdr"),
        OutputFile::data(RADIANCE_IDEAL),
        OutputFile::header("radiance-ideal.hdr"),
    ],
    help: "ENVI float32, when the scene has [radiometry]: at-sensor radiance, W m-2 sr-1 um-1 \
           (sun, atmosphere table, thermal emission); with a [sensor] PSF, noise or quantisation \
           as the sensor records it, the ideal cube beside it (radiance-ideal)",
    open: |spec| {
        if !spec.layout.radiance {
            return Ok(None);
        }
        let settings = crate::scene::OutputSettings {
            data_type: DataType::F32,
            ..spec.output.clone()
        };
        let float = OutputSpec {
            output: &settings,
            ..*spec
        };
        let mut header = sensor_cube_header(
            &float,
            "at-sensor radiance L = tau_v*[rho/pi*(E_sun*tau_s*cos(i)*visible + E_sky) + \
             rho*L_down + (1-rho)*B(T)] + L_path",
        );
        header
            .extra
            .push(("data units".to_string(), RADIANCE_UNITS.to_string()));
        sensor_cube(spec, RADIANCE, RADIANCE_IDEAL, header, |p| {
            p.radiance.expect("a layout with radiance bands")
        })
        .map(Some)
    },
};
