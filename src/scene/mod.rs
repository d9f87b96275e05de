//! The scene: the TOML scene file, sensor bands, camera, geometry and materials.
