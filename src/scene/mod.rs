//! The scene: the TOML scene file, sensor bands, camera, geometry and materials.
//!
//! [`Scene::load`] reads a scene file (format: `docs/scene-format.md`) into everything the
//! renderer needs: the [`Sensor`] bands, the [`Camera`] with its pixel sampling, the
//! [`Material`]s with their curves, the `[[map]]` tables typed into map configurations, the
//! families on the sensor bands and the loaded maps ([`SceneShading`]), the world-space
//! [`Geometry`](crate::geometry::Geometry) inside a [`Tracer`](crate::trace::Tracer), and the
//! optional [`Illumination`].

mod bands;
mod camera;
mod config;
mod illumination;
mod load;
mod map_frame;
mod map_tables;
mod material;
mod overrides;
mod radiometry;
mod sampling;
mod sensor;
mod sensor_stage;
mod shading;

pub use bands::{BandTable, read_bands};
pub use camera::{Camera, Projection};
pub use config::{
    CameraConfig, CameraKind, IlluminationConfig, MapKeySpans, MaterialConfig, ObjectConfig,
    ObjectKindConfig, OneOrMany, OutputConfig, RadiometryConfig, RenderConfig, SceneFile,
    SceneSource, SensorConfig, Temperature, TruthConfig, Wavelength,
};
pub use illumination::Illumination;
pub use load::{OutputSettings, REFLECTANCE_SCALE_FACTOR, RenderSettings, SCENE_TEXT_NAME, Scene};
pub use material::{ExpandRequest, MAX_CURVES, MapEntry, Material};
pub use overrides::{Override, apply_overrides};
pub use radiometry::{
    Atmosphere, BandTerms, EmissionTable, RadianceTerms, Radiometry, SolarSource, Tabulated,
    earth_sun_distance,
};
pub use sampling::PixelSampler;
pub use sensor::{GAUSSIAN_HALF_WIDTH_FWHM, Sensor, gaussian_weights};
pub use sensor_stage::{
    FWHM_PER_SIGMA, Noise, PSF_CUTOFF_SIGMA, Psf, Quantisation, SensorStage, noise_at_bands,
};
pub use shading::SceneShading;
