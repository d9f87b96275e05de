//! `[camera]`: an orthographic or pinhole camera, placed against the scene's bounds.

use glam::{DVec2, DVec3};
use toml::Spanned;

use super::Loader;
use super::objects::pair;
use crate::error::Result;
use crate::scene::camera::Camera;
use crate::scene::config::{CameraConfig, CameraKind};
use crate::trace::Tracer;

impl Loader<'_> {
    pub(super) fn camera(
        &mut self,
        cfg: &Spanned<CameraConfig>,
        tracer: &Tracer,
    ) -> Result<Camera> {
        let span = cfg.span();
        let c = cfg.get_ref();
        let err = |msg: String| self.src.error_at(span.clone(), format!("[camera]: {msg}"));
        let ortho_keys = [
            ("centre", c.centre.is_some()),
            ("gsd", c.gsd.is_some()),
            ("rotation", c.rotation.is_some()),
            ("altitude", c.altitude.is_some()),
            ("zenith", c.zenith.is_some()),
            ("azimuth", c.azimuth.is_some()),
            ("grid_height", c.grid_height.is_some()),
        ];
        let pinhole_keys = [
            ("position", c.position.is_some()),
            ("look_at", c.look_at.is_some()),
            ("up", c.up.is_some()),
            ("fov", c.fov.is_some()),
        ];
        let (foreign, kind) = match c.kind {
            CameraKind::Orthographic => (&pinhole_keys[..], "an orthographic"),
            CameraKind::Pinhole => (&ortho_keys[..], "a pinhole"),
        };
        if let Some((key, _)) = foreign.iter().find(|(_, set)| *set) {
            return Err(err(format!("`{key}` does not apply to {kind} camera")));
        }
        let bounds = tracer.bounds();
        let camera = match c.kind {
            CameraKind::Orthographic => {
                let centre = c.centre.ok_or_else(|| {
                    err("an orthographic camera needs `centre = [x, y]`".to_string())
                })?;
                let gsd = pair(c.gsd.as_ref(), "gsd").map_err(&err)?;
                let top = bounds.max.z;
                let altitude = match c.altitude {
                    Some(a) => {
                        if a < top {
                            self.warnings.push(format!(
                                "{}:{}: [camera] altitude {a} is below the highest surface (z = {top}): surfaces above it are not seen",
                                self.src.path.display(),
                                self.line(span.clone())
                            ));
                        }
                        a
                    }
                    None => top + (0.01 * bounds.extent()).max(1.0),
                };
                let camera = Camera::orthographic(
                    DVec2::from_array(centre),
                    DVec2::from_array(gsd),
                    c.rotation.unwrap_or(0.0),
                    altitude,
                    c.width,
                    c.height,
                );
                match (c.zenith, c.azimuth) {
                    (None, None) if c.grid_height.is_some() => {
                        return Err(err(
                            "`grid_height` applies to a tilted camera: give `zenith` and `azimuth` too"
                                .to_string(),
                        ));
                    }
                    (None, None) => camera,
                    (Some(zenith), Some(azimuth)) => camera.and_then(|camera| {
                        camera.viewed_from(zenith, azimuth, c.grid_height.unwrap_or(0.0))
                    }),
                    (Some(_), None) => {
                        return Err(err(
                            "`zenith` needs `azimuth`: the direction from the ground towards the sensor, degrees clockwise from north"
                                .to_string(),
                        ));
                    }
                    (None, Some(_)) => {
                        return Err(err(
                            "`azimuth` needs `zenith`: the view's angle from nadir, degrees"
                                .to_string(),
                        ));
                    }
                }
            }
            CameraKind::Pinhole => {
                let need = |v: Option<[f64; 3]>, key: &str| {
                    v.map(DVec3::from_array)
                        .ok_or_else(|| err(format!("a pinhole camera needs `{key} = [x, y, z]`")))
                };
                let fov = c.fov.ok_or_else(|| {
                    err("a pinhole camera needs `fov` (horizontal, degrees)".to_string())
                })?;
                Camera::pinhole(
                    need(c.position, "position")?,
                    need(c.look_at, "look_at")?,
                    c.up.map(DVec3::from_array),
                    fov,
                    c.width,
                    c.height,
                )
            }
        };
        camera.map_err(|e| self.at(span.clone(), e.context("[camera]")))
    }
}
