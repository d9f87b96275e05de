//! The camera: which ray each pixel sample sends into the scene.

use glam::{DVec2, DVec3};

use super::sampling::PixelSampler;
use crate::error::{Error, Result};
use crate::trace::Ray;

/// The camera models of the scene file.
#[derive(Debug, Clone, PartialEq)]
pub enum Projection {
    /// Orthographic view: parallel rays from `altitude`, straight down (nadir) or tilted
    /// towards a view direction, through a pixel grid laid out on a horizontal plane.
    Orthographic {
        /// World x, y of the image centre on the grid's plane.
        centre: DVec2,
        /// Ground sample distance along columns and rows, world units per pixel.
        gsd: DVec2,
        /// Unit world directions of increasing column and increasing row.
        col_axis: DVec2,
        row_axis: DVec2,
        /// z of the ray origins.
        altitude: f64,
        /// Unit direction of every ray: −z at nadir, else −v for the unit vector v from the
        /// ground towards the sensor ([`Camera::viewed_from`]).
        direction: DVec3,
        /// Where a ray starts relative to its grid point, horizontally: the ray through grid
        /// point p on the plane z = h starts at (p + offset, altitude), so that it crosses the
        /// plane at p; (0, 0) at nadir.
        offset: DVec2,
    },
    /// Pinhole perspective.
    Pinhole {
        position: DVec3,
        /// Orthonormal frame: viewing direction, image right, image up.
        forward: DVec3,
        right: DVec3,
        up: DVec3,
        /// tan of half the horizontal and vertical fields of view.
        tan_half: DVec2,
    },
}

/// A camera with its image size and pixel sampling.
#[derive(Debug, Clone, PartialEq)]
pub struct Camera {
    projection: Projection,
    width: u32,
    height: u32,
    sampler: PixelSampler,
}

impl Camera {
    /// An orthographic nadir camera centred on `centre` (x, y). `heading_deg` is the direction
    /// the image's top faces, degrees clockwise from north (+y): 0 = north up, 90 = east up.
    /// Rays start at z = `altitude` and point straight down.
    pub fn orthographic(
        centre: DVec2,
        gsd: DVec2,
        heading_deg: f64,
        altitude: f64,
        width: u32,
        height: u32,
    ) -> Result<Camera> {
        check_size(width, height)?;
        if !(gsd.x.is_finite() && gsd.x > 0.0 && gsd.y.is_finite() && gsd.y > 0.0) {
            return Err(Error::invalid(format!(
                "camera gsd {} × {}: expected finite positive lengths",
                gsd.x, gsd.y
            )));
        }
        if !(centre.is_finite() && heading_deg.is_finite() && altitude.is_finite()) {
            return Err(Error::invalid(
                "camera centre, rotation and altitude must be finite numbers",
            ));
        }
        let h = heading_deg.to_radians();
        let (s, c) = h.sin_cos();
        Ok(Camera {
            projection: Projection::Orthographic {
                centre,
                gsd,
                col_axis: DVec2::new(c, -s),
                row_axis: DVec2::new(-s, -c),
                altitude,
                direction: DVec3::NEG_Z,
                offset: DVec2::ZERO,
            },
            width,
            height,
            sampler: PixelSampler::new(1, 0)?,
        })
    }

    /// This orthographic camera seen from `zenith_deg` off nadir towards `azimuth_deg`
    /// (degrees clockwise from north, the direction from the ground to the sensor, as the
    /// sun's azimuth is): every ray travels along −v, v = (sin θ sin φ, sin θ cos φ, cos θ),
    /// and the ray of a pixel sample crosses the horizontal plane z = `grid_height` at the
    /// sample's point of the camera's ground grid (the nadir camera's point). A surface on that
    /// plane is therefore imaged where the nadir camera images it; a point h above it appears
    /// h·tan θ further from the sensor (relief displacement, docs/theory.md eq. 55). Zenith 0
    /// is the nadir camera itself, bit for bit.
    pub fn viewed_from(
        mut self,
        zenith_deg: f64,
        azimuth_deg: f64,
        grid_height: f64,
    ) -> Result<Camera> {
        if !(zenith_deg.is_finite() && (0.0..=85.0).contains(&zenith_deg)) {
            return Err(Error::invalid(format!(
                "camera zenith = {zenith_deg}: expected the view's angle from nadir in degrees, 0 to 85"
            )));
        }
        if !(azimuth_deg.is_finite() && grid_height.is_finite()) {
            return Err(Error::invalid(
                "camera azimuth and grid_height must be finite numbers",
            ));
        }
        let Projection::Orthographic {
            altitude,
            direction,
            offset,
            ..
        } = &mut self.projection
        else {
            return Err(Error::invalid(
                "only an orthographic camera takes a view zenith and azimuth",
            ));
        };
        if zenith_deg == 0.0 {
            return Ok(self);
        }
        if *altitude <= grid_height {
            return Err(Error::invalid(format!(
                "camera altitude {} is not above grid_height {grid_height}: a tilted camera's rays start above its grid's plane",
                *altitude
            )));
        }
        let (st, ct) = zenith_deg.to_radians().sin_cos();
        let (sp, cp) = azimuth_deg.to_radians().sin_cos();
        let towards_sensor = DVec2::new(st * sp, st * cp);
        *direction = -DVec3::new(towards_sensor.x, towards_sensor.y, ct);
        // Eq. 55: from the plane, the origin lies (altitude − h)/cos θ back along v.
        *offset = towards_sensor * ((*altitude - grid_height) / ct);
        Ok(self)
    }

    /// A pinhole camera at `position` looking at `look_at`. `up` (default +z, or +y when the
    /// view is within 0.1° of vertical) fixes the image's up direction; `fov_deg` is the full
    /// horizontal field of view in degrees (the vertical one follows from square pixels).
    pub fn pinhole(
        position: DVec3,
        look_at: DVec3,
        up: Option<DVec3>,
        fov_deg: f64,
        width: u32,
        height: u32,
    ) -> Result<Camera> {
        check_size(width, height)?;
        if !(fov_deg.is_finite() && fov_deg > 0.0 && fov_deg < 180.0) {
            return Err(Error::invalid(format!(
                "camera fov = {fov_deg}: expected a horizontal field of view in degrees, 0 < fov < 180"
            )));
        }
        if !(position.is_finite() && look_at.is_finite()) {
            return Err(Error::invalid("camera position and look_at must be finite"));
        }
        let forward = (look_at - position).normalize_or_zero();
        if forward == DVec3::ZERO {
            return Err(Error::invalid(format!(
                "camera look_at {look_at} equals its position: expected a point to look at"
            )));
        }
        let up = match up {
            Some(u) => u,
            None if forward.z.abs() > (0.1f64).to_radians().cos() => DVec3::Y,
            None => DVec3::Z,
        };
        let right = forward.cross(up);
        if !right.is_finite() || right.length() < 1e-9 * up.length().max(1e-300) {
            return Err(Error::invalid(format!(
                "camera up {up} is parallel to the viewing direction {forward}: choose another up"
            )));
        }
        let right = right.normalize();
        let up = right.cross(forward);
        let tx = (fov_deg.to_radians() / 2.0).tan();
        Ok(Camera {
            projection: Projection::Pinhole {
                position,
                forward,
                right,
                up,
                tan_half: DVec2::new(tx, tx * height as f64 / width as f64),
            },
            width,
            height,
            sampler: PixelSampler::new(1, 0)?,
        })
    }

    /// The camera's pixel grid on the world x-y plane — upper-left corner of pixel (0, 0) and
    /// pixel size — for a north-up orthographic camera (`rotation = 0`; a tilted one's grid
    /// lies on its plane z = `grid_height`, docs/theory.md eq. 55); `None` for a rotated or
    /// pinhole camera, whose pixels form no north-up grid.
    pub fn north_up_grid(&self) -> Option<([f64; 2], [f64; 2])> {
        match &self.projection {
            Projection::Orthographic {
                centre,
                gsd,
                col_axis,
                ..
            } if *col_axis == DVec2::X => {
                let (w, h) = (self.width as f64, self.height as f64);
                Some((
                    [centre.x - w / 2.0 * gsd.x, centre.y + h / 2.0 * gsd.y],
                    [gsd.x, gsd.y],
                ))
            }
            _ => None,
        }
    }

    /// Use `rays_per_pixel` stratified rays per pixel keyed by `seed` (see [`PixelSampler`]).
    pub fn with_sampling(mut self, rays_per_pixel: u32, seed: u64) -> Result<Camera> {
        self.sampler = PixelSampler::new(rays_per_pixel, seed)?;
        Ok(self)
    }

    pub fn width(&self) -> u32 {
        self.width
    }
    pub fn height(&self) -> u32 {
        self.height
    }
    pub fn projection(&self) -> &Projection {
        &self.projection
    }
    pub fn rays_per_pixel(&self) -> u32 {
        self.sampler.rays_per_pixel()
    }

    /// The direction every ray of the camera shares, exactly as its rays carry it, when they
    /// are parallel (an orthographic camera's); `None` for a pinhole.
    pub fn parallel_direction(&self) -> Option<DVec3> {
        match self.projection {
            Projection::Orthographic { .. } => Some(self.ray_through(0.0, 0.0).direction),
            Projection::Pinhole { .. } => None,
        }
    }

    /// The ray through image-plane position (x, y) in pixels: pixel (col, row) covers
    /// `[col, col+1) × [row, row+1)`, row 0 at the top, (W/2, H/2) the image centre.
    pub fn ray_through(&self, x: f64, y: f64) -> Ray {
        let (w, h) = (self.width as f64, self.height as f64);
        match &self.projection {
            Projection::Orthographic {
                centre,
                gsd,
                col_axis,
                row_axis,
                altitude,
                direction,
                offset,
            } => {
                let grid_point = *centre
                    + *col_axis * ((x - w / 2.0) * gsd.x)
                    + *row_axis * ((y - h / 2.0) * gsd.y);
                // (Not added at nadir, where it is zero: −0 + 0 would turn a −0 into +0.)
                let p = if *offset == DVec2::ZERO {
                    grid_point
                } else {
                    grid_point + *offset
                };
                Ray {
                    origin: DVec3::new(p.x, p.y, *altitude),
                    direction: *direction,
                    t_min: 0.0,
                    t_max: f64::INFINITY,
                }
            }
            Projection::Pinhole {
                position,
                forward,
                right,
                up,
                tan_half,
            } => {
                let nx = (2.0 * x / w - 1.0) * tan_half.x;
                let ny = (1.0 - 2.0 * y / h) * tan_half.y;
                Ray::new(*position, *forward + *right * nx + *up * ny)
            }
        }
    }

    /// Ray `sample` (0-based, < rays_per_pixel) of pixel (`col`, `row`): the same ray
    /// [`Camera::pixel_rays`] gives at that position.
    pub fn ray(&self, col: u32, row: u32, sample: u32) -> Ray {
        let mut buf = vec![[0.0; 2]; self.rays_per_pixel() as usize];
        self.sampler.offsets(self.pixel_index(col, row), &mut buf);
        let [dx, dy] = buf[sample as usize];
        self.ray_through(col as f64 + dx, row as f64 + dy)
    }

    /// All rays of pixel (`col`, `row`) into `out` (cleared first).
    pub fn pixel_rays(&self, col: u32, row: u32, out: &mut Vec<Ray>) {
        let n = self.rays_per_pixel() as usize;
        // 16 on the stack: zeroing a larger array cost a few per cent of a 4-ray pixel's trace.
        let mut offsets = [[0.0; 2]; 16];
        let mut heap = Vec::new();
        let buf: &mut [[f64; 2]] = if n <= offsets.len() {
            &mut offsets[..n]
        } else {
            heap.resize(n, [0.0; 2]);
            &mut heap
        };
        self.sampler.offsets(self.pixel_index(col, row), buf);
        out.clear();
        out.extend(
            buf.iter()
                .map(|[dx, dy]| self.ray_through(col as f64 + dx, row as f64 + dy)),
        );
    }

    fn pixel_index(&self, col: u32, row: u32) -> u64 {
        row as u64 * self.width as u64 + col as u64
    }
}

/// The most pixels an image may have. The render streams the cubes to disk but keeps the
/// material label and preview colour of every pixel in memory (15 bytes a pixel, 4 GB at this
/// bound), so a size a file merely claims is refused here, before anything is allocated by it.
pub const MAX_PIXELS: u64 = 1 << 28;

fn check_size(width: u32, height: u32) -> Result<()> {
    const MAX: u32 = 1 << 20;
    if width == 0 || height == 0 || width > MAX || height > MAX {
        return Err(Error::invalid(format!(
            "camera size {width}×{height}: expected 1 to {MAX} pixels on each side"
        )));
    }
    let pixels = width as u64 * height as u64;
    if pixels > MAX_PIXELS {
        return Err(Error::invalid(format!(
            "camera size {width}×{height} = {pixels} pixels: expected at most {MAX_PIXELS} \
             (16384 × 16384; the render keeps 15 bytes a pixel in memory)"
        )));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ortho_pixel_centres_follow_the_drape_convention() {
        // 4×2 image, 1 m pixels, centred on (100, 50), north up.
        let cam =
            Camera::orthographic(DVec2::new(100.0, 50.0), DVec2::ONE, 0.0, 10.0, 4, 2).unwrap();
        let r = cam.ray(0, 0, 0);
        assert_eq!(r.origin, DVec3::new(98.5, 50.5, 10.0));
        assert_eq!(r.direction, DVec3::NEG_Z);
        let r = cam.ray(3, 1, 0);
        assert_eq!(r.origin, DVec3::new(101.5, 49.5, 10.0));
    }

    #[test]
    fn ortho_heading_turns_the_image_top() {
        // Heading 90°: the image top faces east, so row 0 is the eastern edge.
        let cam = Camera::orthographic(DVec2::ZERO, DVec2::ONE, 90.0, 1.0, 2, 2).unwrap();
        let top = cam.ray_through(1.0, 0.0).origin;
        assert!((top - DVec3::new(1.0, 0.0, 1.0)).length() < 1e-12, "{top}");
        let right = cam.ray_through(2.0, 1.0).origin;
        assert!(
            (right - DVec3::new(0.0, -1.0, 1.0)).length() < 1e-12,
            "{right}"
        );
    }

    #[test]
    fn tilted_rays_cross_the_grid_plane_at_the_nadir_grid_points() {
        // 30° off nadir, the sensor to the north-east, the grid on z = 2 under origins at 50.
        let nadir = Camera::orthographic(
            DVec2::new(10.0, -4.0),
            DVec2::new(0.5, 2.0),
            20.0,
            50.0,
            6,
            4,
        )
        .unwrap();
        let tilted = nadir.clone().viewed_from(30.0, 45.0, 2.0).unwrap();
        let h = 0.5f64.sqrt();
        let towards_sensor = DVec3::new(0.5 * h, 0.5 * h, 3f64.sqrt() / 2.0);
        assert_eq!(
            tilted.parallel_direction(),
            Some(tilted.ray_through(0.0, 0.0).direction)
        );
        for (x, y) in [(0.0, 0.0), (2.5, 1.25), (6.0, 4.0)] {
            let (n, t) = (nadir.ray_through(x, y), tilted.ray_through(x, y));
            assert!(
                (t.direction + towards_sensor).length() < 1e-15,
                "{}",
                t.direction
            );
            assert!((t.origin.z - 50.0).abs() < 1e-12);
            // Down 48 m to the plane: 48 / cos 30° along the ray.
            let on_plane = t.at(48.0 / (3f64.sqrt() / 2.0));
            let expect = DVec3::new(n.origin.x, n.origin.y, 2.0);
            assert!(
                (on_plane - expect).length() < 1e-12,
                "{on_plane} vs {expect}"
            );
        }
        // Zenith 0 is the nadir camera, bit for bit.
        assert_eq!(nadir.clone().viewed_from(0.0, 123.0, 2.0).unwrap(), nadir);
        // Out of range, and a pinhole.
        assert!(nadir.clone().viewed_from(86.0, 0.0, 0.0).is_err());
        assert!(nadir.clone().viewed_from(-1.0, 0.0, 0.0).is_err());
        assert!(nadir.clone().viewed_from(10.0, 0.0, 60.0).is_err());
        let pinhole = Camera::pinhole(DVec3::Z, DVec3::ZERO, None, 40.0, 2, 2).unwrap();
        assert!(pinhole.viewed_from(10.0, 0.0, 0.0).is_err());
    }

    #[test]
    fn pinhole_centre_and_edge_rays() {
        let cam =
            Camera::pinhole(DVec3::new(0.0, 0.0, 10.0), DVec3::ZERO, None, 90.0, 100, 50).unwrap();
        let c = cam.ray_through(50.0, 25.0);
        assert!((c.direction - DVec3::NEG_Z).length() < 1e-12);
        // Looking straight down, up defaults to +y: the right edge is +x at 45°.
        let e = cam.ray_through(100.0, 25.0);
        assert!(
            (e.direction - DVec3::new(1.0, 0.0, -1.0).normalize()).length() < 1e-12,
            "{}",
            e.direction
        );
        let t = cam.ray_through(50.0, 0.0);
        assert!(
            (t.direction - DVec3::new(0.0, 0.5, -1.0).normalize()).length() < 1e-12,
            "{}",
            t.direction
        );
    }

    #[test]
    fn pixel_rays_match_ray() {
        let cam = Camera::orthographic(DVec2::ZERO, DVec2::ONE, 30.0, 5.0, 8, 8)
            .unwrap()
            .with_sampling(6, 42)
            .unwrap();
        let mut rays = Vec::new();
        cam.pixel_rays(3, 5, &mut rays);
        assert_eq!(rays.len(), 6);
        for (s, r) in rays.iter().enumerate() {
            assert_eq!(*r, cam.ray(3, 5, s as u32));
        }
    }

    #[test]
    fn bad_cameras_are_refused() {
        assert!(Camera::pinhole(DVec3::ZERO, DVec3::ZERO, None, 60.0, 4, 4).is_err());
        assert!(Camera::pinhole(DVec3::ZERO, DVec3::X, Some(DVec3::X), 60.0, 4, 4).is_err());
        assert!(Camera::pinhole(DVec3::ZERO, DVec3::X, None, 180.0, 4, 4).is_err());
        assert!(Camera::orthographic(DVec2::ZERO, DVec2::new(0.0, 1.0), 0.0, 1.0, 4, 4).is_err());
        assert!(Camera::orthographic(DVec2::ZERO, DVec2::ONE, 0.0, 1.0, 0, 4).is_err());
    }
}
