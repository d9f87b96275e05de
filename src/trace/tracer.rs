//! The BVH over the scene's triangles and the two ray queries the renderer needs: the closest
//! hit (holes skipped) and occlusion (shadow rays).

use std::time::Duration;

use super::heightfield::{GridRay, HeightfieldIntersector};
use super::intersect::{LocalTriangle, ShearedRay, intersect, local_triangle};
use super::packet::PACKET;
use super::parallel::{Bundle, ParallelGrid, PlanePoint};
use super::wide_bvh::{Box3, TraversalRay, WideBvh};
use super::{Hit, Ray, TriangleFrame};
use crate::error::{Error, Result};
use crate::geometry::{Bounds, Geometry};
use arrayvec::ArrayVec;
use glam::{DVec3, Vec3A};

/// The largest distance of a vertex from the scene's centre (world units): squares of local
/// coordinates must stay far inside f32 range in the triangle test.
const MAX_HALF_EXTENT: f64 = 1e15;

/// Marks a BVH slot that stands for a whole heightfield (the rest is its index in `grids`).
const GRID: u32 = 1 << 31;

/// Rays of a parallel-ray family prepared together (and the most in one bundle,
/// [`ParallelGrid::gather`]: a pixel's rays share a few triangles), and the fewest whose
/// candidates are gathered once for all: gathering costs about what a dozen rays save by it
/// (measured: bundles of a terrain's 4-ray pixels took 11 % more instructions, the detection
/// scene's 33-ray batches ran 14 % faster).
const BUNDLE_RAYS: usize = 64;
const MIN_BUNDLE_RAYS: usize = 16;

/// How the tracer intersects `heightfield` objects. Both give the same hits, bit for bit (the
/// same triangles under the same test); the grid is faster and stores no triangles.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum HeightfieldTracing {
    /// Walk the DEM grid through a min–max pyramid ([`HeightfieldIntersector`]); the BVH holds
    /// the heightfield's bounding box as one leaf.
    #[default]
    Grid,
    /// Put the heightfield's triangles in the BVH like a mesh's.
    Triangles,
}

/// Ray queries over a scene's geometry.
///
/// The tree is a 4-wide BVH built with the binned surface-area heuristic ([`WideBvh`], see
/// there why it is not `obvhs`'s). Triangles are stored in `f32` relative to the
/// centre of the scene's bounds (so UTM-sized coordinates keep their precision) in the BVH's own
/// order and tested watertight ([`intersect`]); hits are refined in `f64` ([`Hit::refine`]).
///
/// Heightfields with a DEM grid ([`Geometry::attach_grid`]) are not in the BVH as triangles:
/// a leaf holds the heightfield's box, and rays that reach it walk the grid
/// ([`HeightfieldTracing`]).
///
/// Results do not depend on the BVH's shape (and so not on the number of threads that built
/// it): among candidates at the same `f32` distance the lowest triangle index wins.
pub struct Tracer {
    geometry: Geometry,
    bounds: Bounds,
    /// World position of the local frame's origin.
    frame: DVec3,
    bvh: WideBvh,
    /// Triangles in BVH order, local frame.
    triangles: Vec<LocalTriangle>,
    /// Geometry triangle index of each BVH slot.
    ids: Vec<u32>,
    /// Heightfields walked on their grid; BVH slots `GRID | k` stand for `grids[k]`.
    grids: Vec<HeightfieldIntersector>,
    /// Zero-area triangles (left out of the BVH).
    degenerate: Vec<u32>,
    /// Grids for the ray directions shared by whole families of rays
    /// ([`Tracer::add_parallel_rays`]).
    parallel: Vec<ParallelGrid>,
    epsilon: f64,
    build_time: Duration,
}

impl Tracer {
    /// Build the BVH (in parallel on the current rayon pool) over every triangle, heightfields
    /// included. Triangles of zero area are left out (they cannot be hit);
    /// [`Tracer::degenerate_triangles`] lists them.
    ///
    /// The grid walk ([`HeightfieldTracing::Grid`]) gives the same hits bit for bit and is
    /// faster for nadir views, but slower than the BVH for oblique rays (docs/render.md,
    /// "Heightfields traced on their grid"); until it is faster at every angle the BVH stays
    /// the default.
    pub fn new(geometry: Geometry) -> Result<Tracer> {
        Tracer::with_heightfields(geometry, HeightfieldTracing::Triangles)
    }

    /// [`Tracer::new`] with a choice of heightfield intersector.
    pub fn with_heightfields(
        geometry: Geometry,
        heightfields: HeightfieldTracing,
    ) -> Result<Tracer> {
        let start = std::time::Instant::now();
        let bounds = geometry
            .bounds()
            .ok_or_else(|| Error::invalid("the scene has no triangles: add an [[object]]"))?;
        let frame = bounds.centre();
        let local = |p: DVec3| Vec3A::from((p - frame).as_vec3());
        let half_extent = (bounds.max - frame).abs().max_element().max(1.0);
        // Beyond this the f32 frame overflows (a vertex at 1e209 became infinite, its boxes NaN,
        // and a traversal indexed past the triangles: found by the obj_mesh fuzz target).
        if !half_extent.is_finite() || half_extent > MAX_HALF_EXTENT {
            let n = |v: f64| {
                if v.abs() < 1e9 {
                    format!("{v}")
                } else {
                    format!("{v:e}")
                }
            };
            let (lo, hi) = (bounds.min.to_array().map(n), bounds.max.to_array().map(n));
            return Err(Error::invalid(format!(
                "the scene spans x {}…{}, y {}…{}, z {}…{}: the tracer works in f32 around the \
                 scene's centre, so every vertex must lie within {MAX_HALF_EXTENT:e} of it; check \
                 the objects' `scale` and their files' vertices",
                lo[0], hi[0], lo[1], hi[1], lo[2], hi[2]
            )));
        }
        // Boxes are padded by well over the f32 round-off of the slab tests, so that round-off
        // never culls a box a ray truly enters (the slab test carries no error bounds).
        let pad = Vec3A::splat((half_extent * 1e-6) as f32);
        // Heightfields on their grids (their triangles are then not collected below).
        let mut grids = Vec::new();
        let mut on_grid = vec![false; geometry.objects().len()];
        if heightfields == HeightfieldTracing::Grid && geometry.n_triangles() < GRID as usize {
            for (k, info) in geometry.objects().iter().enumerate() {
                if let Some(g) =
                    HeightfieldIntersector::build(&geometry, info, frame, half_extent * 1e-6)
                {
                    grids.push(g);
                    on_grid[k] = true;
                }
            }
        }
        let mut tris = Vec::with_capacity(geometry.n_triangles());
        let mut kept = Vec::with_capacity(geometry.n_triangles());
        let mut degenerate = Vec::new();
        for i in 0..geometry.n_triangles() as u32 {
            if on_grid[geometry.triangles()[i as usize].object as usize] {
                continue;
            }
            let v = geometry.vertices(i).map(local);
            if (v[1] - v[0]).cross(v[2] - v[0]).length_squared() > 0.0 {
                tris.push(v);
                kept.push(i);
            } else {
                degenerate.push(i);
            }
        }
        if tris.is_empty() && grids.is_empty() {
            return Err(Error::invalid(
                "every triangle of the scene has zero area: nothing can be hit",
            ));
        }
        // BVH primitives: a triangle, or a pair of consecutive triangles of one object sharing
        // an edge (a heightfield cell, an OBJ quad). The pair's box is tight around both, where
        // two triangle boxes would each cover the whole cell and overlap completely — which
        // costs nadir rays over a terrain a third of their node visits.
        let mut boxes = Vec::with_capacity(tris.len());
        let mut sizes = Vec::with_capacity(tris.len());
        let mut firsts = Vec::with_capacity(tris.len());
        let mut k = 0;
        while k < tris.len() {
            let pair = k + 1 < tris.len()
                && kept[k + 1] == kept[k] + 1
                && share_an_edge(&geometry, kept[k], kept[k + 1]);
            let n = if pair { 2 } else { 1 };
            let b = tris[k..k + n]
                .iter()
                .map(|v| Box3::of_points(v))
                .reduce(|a, b| a.union(&b))
                .expect("one triangle");
            boxes.push(Box3 {
                min: b.min - pad,
                max: b.max + pad,
            });
            sizes.push(n as u32);
            firsts.push(k);
            k += n;
        }
        // One primitive per grid, after the triangles': its box.
        for g in &grids {
            boxes.push(Box3 {
                min: g.bounds.min - pad,
                max: g.bounds.max + pad,
            });
            sizes.push(1);
        }
        let bvh = WideBvh::build(&boxes, &sizes)?;
        drop(boxes);
        // Lay the triangles out in the BVH's order so traversal reads them directly.
        let mut triangles = Vec::with_capacity(tris.len() + grids.len());
        let mut ids = Vec::with_capacity(tris.len() + grids.len());
        for &p in &bvh.order {
            let Some(&f) = firsts.get(p as usize) else {
                // A grid's slot: no triangle, its index in the id.
                triangles.push([[0.0; 4]; 3]);
                ids.push(GRID | (p - firsts.len() as u32));
                continue;
            };
            for t in f..f + sizes[p as usize] as usize {
                triangles.push(local_triangle(tris[t]));
                ids.push(kept[t]);
            }
        }
        let epsilon = 1e-5 * half_extent;
        Ok(Tracer {
            geometry,
            bounds,
            frame,
            bvh,
            triangles,
            ids,
            grids,
            degenerate,
            parallel: Vec::new(),
            epsilon,
            build_time: start.elapsed(),
        })
    }

    pub fn geometry(&self) -> &Geometry {
        &self.geometry
    }
    /// World bounds of all triangles.
    pub fn bounds(&self) -> Bounds {
        self.bounds
    }
    /// World position of the origin of the tracer's `f32` frame (the centre of the bounds): a
    /// BVH vertex is `(world − frame)` rounded to `f32`.
    pub fn frame(&self) -> DVec3 {
        self.frame
    }
    /// Zero-area triangles left out of the BVH (they cannot be hit), by geometry index.
    pub fn degenerate_triangles(&self) -> &[u32] {
        &self.degenerate
    }
    /// Wall time the build took (BVH and layout).
    pub fn build_time(&self) -> Duration {
        self.build_time
    }
    /// A distance below the scene's `f32` round-off, used to start secondary rays off a surface.
    pub fn epsilon(&self) -> f64 {
        self.epsilon
    }

    /// The ray in the BVH's frame, plus its sheared form for the triangle test; `None` for a
    /// ray whose origin is too far for f32 (its slab tests would be NaN, which no box test
    /// refuses): such a ray sees nothing.
    fn prepare(&self, ray: &Ray) -> Option<Prepared> {
        let origin = self.local_origin(ray)?;
        let direction = prepared_direction(ray.direction);
        let t_min = ray.t_min as f32;
        let t_max = ray.t_max as f32;
        Some(Prepared {
            bvh: TraversalRay::new(origin.to_array(), direction.to_array(), t_min),
            sheared: ShearedRay::new(origin, direction, t_min),
            origin,
            direction,
            t_max,
        })
    }

    /// Trace rays of exactly `direction` (as the rays carry it: an orthographic camera's view,
    /// or `Ray::new`'s unit vector towards the sun for shadow rays) on a [`ParallelGrid`]
    /// instead of the BVH: the same hits bit for bit, in a fraction of the time for the rays a
    /// render has most of. Builds the grid once per direction (its time is added to
    /// [`Tracer::build_time`]); a direction that is zero or not finite is ignored, and so is
    /// every direction for scenes of more than 2²⁵ triangles (the grid takes about 20 bytes a
    /// triangle and as much again while it is built).
    pub fn add_parallel_rays(&mut self, direction: DVec3) {
        // About 40 bytes a triangle: beyond this, the BVH alone rather than gigabytes more.
        const MAX_TRIANGLES: usize = 1 << 25;
        if !direction.is_finite()
            || direction == DVec3::ZERO
            || self.geometry.n_triangles() > MAX_TRIANGLES
        {
            return;
        }
        let d = prepared_direction(direction);
        if self.parallel_for(d).is_some() {
            return;
        }
        let start = std::time::Instant::now();
        let sheared = ShearedRay::new(Vec3A::ZERO, d, 0.0);
        // Every triangle the BVH or a grid walk can hit: those of non-zero area in the f32
        // frame (grid heightfields have none of zero area, see HeightfieldIntersector::build).
        let triangles = (0..self.geometry.n_triangles() as u32)
            .map(|id| (id, self.local_vertices(id)))
            .filter(|(_, v)| (v[1] - v[0]).cross(v[2] - v[0]).length_squared() > 0.0)
            .map(|(id, v)| (id, local_triangle(v)));
        let pairs = |id: u32| share_an_edge(&self.geometry, id, id + 1);
        if let Some(grid) = ParallelGrid::build(d, sheared, triangles, pairs) {
            self.parallel.push(grid);
        }
        self.build_time += start.elapsed();
    }

    /// The parallel-ray grid serving prepared direction `d`, if any.
    #[inline]
    fn parallel_for(&self, d: Vec3A) -> Option<&ParallelGrid> {
        let bits = |v: Vec3A| v.to_array().map(f32::to_bits);
        self.parallel.iter().find(|g| bits(g.direction) == bits(d))
    }

    /// Triangle `id`'s vertices in the local `f32` frame, as the BVH and the grid walks hold
    /// them.
    #[inline]
    fn local_vertices(&self, id: u32) -> [Vec3A; 3] {
        let v = self.geometry.triangles()[id as usize].v;
        let p = self.geometry.positions();
        let local = |k: u32| Vec3A::from((p[k as usize] - self.frame).as_vec3());
        [local(v[0]), local(v[1]), local(v[2])]
    }

    /// The candidates on the parallel-ray grid `grid` of the ray from the local `origin` whose
    /// triangle-test ray is `sheared` (see [`ParallelGrid::walk`]).
    #[inline]
    fn parallel_candidates(
        &self,
        grid: &ParallelGrid,
        origin: Vec3A,
        sheared: &ShearedRay,
        t_max: f32,
        test: impl FnMut(u32, &LocalTriangle, f32) -> f32,
    ) -> f32 {
        let triangle = |id| local_triangle(self.local_vertices(id));
        grid.walk(origin, sheared.t_min, t_max, triangle, test)
    }

    /// The parallel-ray grid that serves every ray of `rays`, when they all share one direction
    /// that has one.
    #[inline]
    fn parallel_family(&self, rays: &[Ray]) -> Option<&ParallelGrid> {
        let first = rays.first()?;
        if self.parallel.is_empty()
            || rays
                .iter()
                .any(|r| !same_bits(r.direction, first.direction))
        {
            return None;
        }
        self.parallel_for(prepared_direction(first.direction))
    }

    /// `ray` (of `grid`'s direction) prepared for the grid's walk: the origin in the local
    /// frame and the triangle test's ray, as [`Tracer::prepare`] makes them (the shear depends
    /// on the direction only); `None` for a ray that sees nothing.
    #[inline]
    fn on_grid(&self, grid: &ParallelGrid, ray: &Ray) -> Option<(Vec3A, ShearedRay)> {
        let origin = self.local_origin(ray)?;
        Some((origin, grid.sheared.moved(origin, ray.t_min as f32)))
    }

    /// Visit the rays of `rays` (all of `grid`'s direction) in order, each as `each(index,
    /// ray, on_grid)` with its triangle-test ray, its plane point and the bundle whose
    /// candidates it walks (`None` for a ray that sees nothing): consecutive nearby rays are
    /// bundled ([`ParallelGrid::bundle_of`]) and their candidates gathered once
    /// ([`ParallelGrid::gather`]; a bundle of one ray walks its cells).
    #[inline]
    fn walk_family(
        &self,
        grid: &ParallelGrid,
        rays: &[Ray],
        mut each: impl FnMut(usize, &Ray, Option<(&ShearedRay, &PlanePoint, Option<&Bundle>)>),
    ) {
        let mut points = ArrayVec::<Option<(ShearedRay, PlanePoint)>, BUNDLE_RAYS>::new();
        let mut bundle = Bundle::default();
        let triangle = |id| local_triangle(self.local_vertices(id));
        for (c, chunk) in rays.chunks(BUNDLE_RAYS).enumerate() {
            points.clear();
            points.extend(chunk.iter().map(|ray| {
                let (origin, sheared) = self.on_grid(grid, ray)?;
                Some((sheared, grid.locate(origin, sheared.t_min)))
            }));
            let mut start = 0;
            while start < chunk.len() {
                // The next bundle of nearby rays, or rays too few or too spread out to make up
                // for the gathering, which walk their cells one by one.
                let rest = &points[start..];
                let (n, union) =
                    grid.bundle_of(rest, MIN_BUNDLE_RAYS, |p| p.as_ref().map(|(_, p)| p));
                let gathered = union.is_some_and(|u| grid.gather(&u, triangle, &mut bundle));
                for i in start..start + n {
                    let on_grid = points[i]
                        .as_ref()
                        .map(|(sheared, point)| (sheared, point, gathered.then_some(&bundle)));
                    each(c * BUNDLE_RAYS + i, &chunk[i], on_grid);
                }
                start += n;
            }
        }
    }

    /// The walk of the ray at `point` on `grid`: through `bundle`'s candidates when its rays
    /// were gathered, else through the ray's cells.
    #[inline(always)]
    fn walk_point(
        &self,
        grid: &ParallelGrid,
        bundle: Option<&Bundle>,
        point: &PlanePoint,
        t_max: f32,
        test: impl FnMut(u32, &LocalTriangle, f32) -> f32,
    ) -> f32 {
        match bundle {
            Some(bundle) => grid.walk_bundle(bundle, point, t_max, test),
            None => {
                let triangle = |id| local_triangle(self.local_vertices(id));
                grid.walk_cells(point, t_max, triangle, test)
            }
        }
    }

    /// The ray's origin in the local `f32` frame; `None` when it is too far for `f32` (its slab
    /// tests would be NaN, which no box test refuses): such a ray sees nothing.
    #[inline]
    fn local_origin(&self, ray: &Ray) -> Option<Vec3A> {
        let origin = Vec3A::from((ray.origin - self.frame).as_vec3());
        origin.is_finite().then_some(origin)
    }

    /// Visit candidate triangles along the ray, nearest first: `test(id, triangle, t_max)`
    /// returns the distance of an accepted hit (≤ `t_max`, shrinking it) or infinity, as in
    /// [`WideBvh::closest`]. Triangles of grid heightfields come from their grid walk; rays of
    /// a parallel-ray grid's direction take their candidates from it.
    #[inline]
    fn closest_candidates(
        &self,
        ray: &Prepared,
        mut test: impl FnMut(u32, &LocalTriangle, f32) -> f32,
    ) {
        if let Some(grid) = self.parallel_for(ray.direction) {
            self.parallel_candidates(grid, ray.origin, &ray.sheared, ray.t_max, test);
            return;
        }
        self.bvh.closest(&ray.bvh, ray.t_max, |slot, t_max| {
            self.closest_in_slot(slot, ray, t_max, &mut test)
        });
    }

    /// The candidates of BVH `slot` for the closest-hit query of `ray`: its triangle, or the
    /// triangles of a grid heightfield's walk. Returns the distance of the accepted hit (≤
    /// `t_max`) or infinity.
    #[inline(always)]
    fn closest_in_slot(
        &self,
        slot: u32,
        ray: &Prepared,
        t_max: f32,
        test: &mut impl FnMut(u32, &LocalTriangle, f32) -> f32,
    ) -> f32 {
        let id = self.ids[slot as usize];
        if id & GRID == 0 {
            return test(id, &self.triangles[slot as usize], t_max);
        }
        let grid = &self.grids[(id & !GRID) as usize];
        let grid_ray = GridRay::new(grid, ray.origin, ray.direction);
        let positions = self.geometry.positions();
        let t = grid.walk(positions, self.frame, &grid_ray, &ray.sheared, t_max, test);
        if t < t_max { t } else { f32::INFINITY }
    }

    /// True as soon as `test(id, triangle)` accepts a candidate triangle along the ray.
    #[inline]
    fn any_candidate(
        &self,
        ray: &Prepared,
        mut test: impl FnMut(u32, &LocalTriangle) -> bool,
    ) -> bool {
        if let Some(grid) = self.parallel_for(ray.direction) {
            let stop = |id, tri: &LocalTriangle, _| stop_if(test(id, tri));
            let t = self.parallel_candidates(grid, ray.origin, &ray.sheared, ray.t_max, stop);
            return t == f32::NEG_INFINITY;
        }
        self.bvh.any(&ray.bvh, ray.t_max, |slot| {
            self.any_in_slot(slot, ray, &mut test)
        })
    }

    /// Whether `test` accepts a candidate of BVH `slot` along `ray` (its triangle, or a grid
    /// heightfield's).
    #[inline(always)]
    fn any_in_slot(
        &self,
        slot: u32,
        ray: &Prepared,
        test: &mut impl FnMut(u32, &LocalTriangle) -> bool,
    ) -> bool {
        let id = self.ids[slot as usize];
        if id & GRID == 0 {
            return test(id, &self.triangles[slot as usize]);
        }
        let grid = &self.grids[(id & !GRID) as usize];
        let grid_ray = GridRay::new(grid, ray.origin, ray.direction);
        let positions = self.geometry.positions();
        let stop = |id, tri: &LocalTriangle, _| stop_if(test(id, tri));
        grid.walk(
            positions,
            self.frame,
            &grid_ray,
            &ray.sheared,
            ray.t_max,
            stop,
        ) == f32::NEG_INFINITY
    }

    /// Bytes of the acceleration structures: BVH nodes, triangles and grid pyramids.
    pub fn memory_bytes(&self) -> (usize, usize) {
        let grids = self
            .grids
            .iter()
            .map(HeightfieldIntersector::memory_bytes)
            .sum();
        let bvh = self.bvh.memory_bytes()
            + self.triangles.len() * std::mem::size_of::<LocalTriangle>()
            + self.ids.len() * 4;
        (bvh, grids)
    }

    /// Bytes of the parallel-ray grids ([`Tracer::add_parallel_rays`]).
    pub fn parallel_memory_bytes(&self) -> usize {
        self.parallel.iter().map(ParallelGrid::memory_bytes).sum()
    }

    /// The closest surface along `ray`, or `None`.
    pub fn closest_hit(&self, ray: &Ray) -> Option<Hit> {
        // As closest_hit_where with every hit accepted, but refined once, at the end.
        let prepared = self.prepare(ray)?;
        let mut best = Closest::within(prepared.t_max);
        self.closest_candidates(&prepared, |id, tri, _| {
            best.offer(&prepared.sheared, id, tri)
        });
        best.hit(&self.geometry, ray)
    }

    /// The closest surface along `ray` that `accept` keeps: a rejected hit (a hole cut by a
    /// `null` material, docs/theory.md §5) is treated as if the surface were not there and the ray
    /// goes on.
    ///
    /// `accept` may be called for candidates that a closer one later supersedes, and in an order
    /// that depends on the BVH, so it must be a pure function of the hit.
    pub fn closest_hit_where(
        &self,
        ray: &Ray,
        mut accept: impl FnMut(&Hit) -> bool,
    ) -> Option<Hit> {
        let prepared = self.prepare(ray)?;
        let mut best_t = prepared.t_max;
        let mut best_id = u32::MAX;
        let mut best: Option<Hit> = None;
        self.closest_candidates(&prepared, |id, tri, _| {
            let t = intersect(&prepared.sheared, tri, best_t);
            if t == f32::INFINITY {
                return t;
            }
            // Ties at the same f32 distance go to the lowest triangle index, whatever the
            // traversal order.
            if t < best_t || (t == best_t && id < best_id) {
                let hit = Hit::refine(&self.geometry, ray, id, t);
                if accept(&hit) {
                    best_t = t;
                    best_id = id;
                    best = Some(hit);
                    return t;
                }
            }
            f32::INFINITY
        });
        best
    }

    /// True when any surface lies along `ray` within its range.
    pub fn occluded(&self, ray: &Ray) -> bool {
        // No filter: a candidate's distance is enough, no hit record is built.
        let Some(prepared) = self.prepare(ray) else {
            return false;
        };
        self.any_candidate(&prepared, |_, tri| {
            intersect(&prepared.sheared, tri, prepared.t_max) != f32::INFINITY
        })
    }

    /// True when any surface that `accept` keeps lies along `ray` within its range (the shadow
    /// test: light passes through holes).
    pub fn occluded_where(&self, ray: &Ray, mut accept: impl FnMut(&Hit) -> bool) -> bool {
        let Some(prepared) = self.prepare(ray) else {
            return false;
        };
        self.any_candidate(&prepared, |id, tri| {
            let t = intersect(&prepared.sheared, tri, prepared.t_max);
            t != f32::INFINITY && accept(&Hit::refine(&self.geometry, ray, id, t))
        })
    }

    /// [`Tracer::prepare`] of a ray with the same direction as the one `like` was prepared
    /// from: the direction's part (inverse, shear, whose divisions dominate) is `like`'s.
    #[inline]
    fn prepare_like(&self, ray: &Ray, like: &Prepared) -> Option<Prepared> {
        let origin = self.local_origin(ray)?;
        let t_min = ray.t_min as f32;
        Some(Prepared {
            bvh: like.bvh.moved(origin.to_array(), t_min),
            sheared: like.sheared.moved(origin, t_min),
            origin,
            direction: like.direction,
            t_max: ray.t_max as f32,
        })
    }

    /// The closest hit of every ray of `rays`, as [`Tracer::closest_hit`] gives it, into
    /// `hits` (cleared first). The rays are traced in packets of eight (`packet.rs`): faster
    /// when neighbours share an origin/direction pattern, as a pixel's camera rays do, and the
    /// same hits bit for bit whatever the rays.
    pub fn closest_hits(&self, rays: &[Ray], hits: &mut Vec<Option<Hit>>) {
        hits.clear();
        let mut frames = RecentFrames::default();
        // A family of parallel rays with a grid: on it, in bundles, no packets needed.
        if let Some(grid) = self.parallel_family(rays) {
            self.walk_family(grid, rays, |_, ray, on_grid| {
                let hit = on_grid.and_then(|(sheared, point, bundle)| {
                    let t_max = ray.t_max as f32;
                    let mut best = Closest::within(t_max);
                    let test = |id, tri: &LocalTriangle, _| best.offer(sheared, id, tri);
                    self.walk_point(grid, bundle, point, t_max, test);
                    best.hit_on(&mut frames, &self.geometry, ray)
                });
                hits.push(hit);
            });
            return;
        }
        let mut packet = Packet::new();
        for chunk in rays.chunks(PACKET) {
            packet.fill(self, chunk);
            let n = packet.len;
            // As closest_hit, lane by lane: the traversal's bounds, and the best hits.
            let mut bound = packet.t_max;
            let mut best = packet.t_max.map(Closest::within);
            self.bvh
                .closest_packet(&packet.prepared[..n], &mut bound[..n], |i, slot, t_max| {
                    let ray = &packet.prepared[i];
                    self.closest_in_slot(slot, ray, t_max, &mut |id, tri, _| {
                        best[i].offer(&ray.sheared, id, tri)
                    })
                });
            hits.extend(
                chunk
                    .iter()
                    .zip(packet.lane)
                    .map(|(ray, lane)| best[lane?].hit_on(&mut frames, &self.geometry, ray)),
            );
        }
    }

    /// Whether each ray of `rays` is blocked by a surface, as [`Tracer::occluded`] says, into
    /// `blocked` (cleared first); traced in packets of eight like [`Tracer::closest_hits`]
    /// (shadow rays towards the sun from neighbouring points share their direction).
    pub fn occluded_each(&self, rays: &[Ray], blocked: &mut Vec<bool>) {
        self.occluded_packets(rays, |_, _, _| true, blocked);
    }

    /// [`Tracer::occluded_each`] counting only the surfaces that `accept(ray index, hit)`
    /// keeps, as [`Tracer::occluded_where`] does.
    pub fn occluded_each_where(
        &self,
        rays: &[Ray],
        mut accept: impl FnMut(usize, &Hit) -> bool,
        blocked: &mut Vec<bool>,
    ) {
        self.occluded_packets(
            rays,
            |k, id, t| accept(k, &Hit::refine(&self.geometry, &rays[k], id, t)),
            blocked,
        );
    }

    /// The packet loop of the occlusion queries: `accept(ray index, triangle, t)` decides
    /// whether a candidate hit blocks the ray.
    #[inline]
    fn occluded_packets(
        &self,
        rays: &[Ray],
        mut accept: impl FnMut(usize, u32, f32) -> bool,
        blocked: &mut Vec<bool>,
    ) {
        blocked.clear();
        if let Some(grid) = self.parallel_family(rays) {
            self.walk_family(grid, rays, |k, ray, on_grid| {
                let occluded = on_grid.is_some_and(|(sheared, point, bundle)| {
                    let t_max = ray.t_max as f32;
                    let stop = |id, tri: &LocalTriangle, _| {
                        let t = intersect(sheared, tri, t_max);
                        stop_if(t != f32::INFINITY && accept(k, id, t))
                    };
                    self.walk_point(grid, bundle, point, t_max, stop) == f32::NEG_INFINITY
                });
                blocked.push(occluded);
            });
            return;
        }
        let mut packet = Packet::new();
        for (c, chunk) in rays.chunks(PACKET).enumerate() {
            packet.fill(self, chunk);
            let n = packet.len;
            let mask = self
                .bvh
                .any_packet(&packet.prepared[..n], &packet.t_max[..n], |i, slot| {
                    let ray = &packet.prepared[i];
                    let k = c * PACKET + packet.index[i];
                    self.any_in_slot(slot, ray, &mut |id, tri| {
                        let t = intersect(&ray.sheared, tri, ray.t_max);
                        t != f32::INFINITY && accept(k, id, t)
                    })
                });
            blocked.extend(
                packet
                    .lane
                    .iter()
                    .take(chunk.len())
                    .map(|lane| lane.is_some_and(|i| mask & (1 << i) != 0)),
            );
        }
    }

    /// Trace the shadow rays towards `to_sun` ([`Tracer::shadow_ray`]) on a parallel-ray grid
    /// ([`Tracer::add_parallel_rays`] of the unit direction those rays carry).
    pub fn add_shadow_rays(&mut self, to_sun: DVec3) {
        if to_sun.is_finite() && to_sun != DVec3::ZERO {
            self.add_parallel_rays(Ray::new(DVec3::ZERO, to_sun).direction);
        }
    }

    /// A ray from `hit` towards `direction` (e.g. the sun), started [`Tracer::epsilon`] off the
    /// surface on the side `direction` points to, so it does not find its own triangle.
    pub fn shadow_ray(&self, hit: &Hit, direction: DVec3) -> Ray {
        let side = if hit.normal.dot(direction) >= 0.0 {
            hit.normal
        } else {
            -hit.normal
        };
        Ray::new(hit.point + side * self.epsilon, direction).with_range(self.epsilon, f64::INFINITY)
    }
}

/// A ray prepared for the queries: the BVH's form, the triangle test's, and the `f32` local
/// origin and direction both derive from.
#[derive(Clone, Copy, Default)]
struct Prepared {
    bvh: TraversalRay,
    sheared: ShearedRay,
    origin: Vec3A,
    direction: Vec3A,
    t_max: f32,
}

/// The closest candidate of one ray's closest-hit query so far. Ties at the same `f32`
/// distance go to the lowest triangle index, whatever order the candidates come in (so the
/// result does not depend on the BVH's shape, nor on rays being traced alone or in packets).
#[derive(Clone, Copy)]
struct Closest {
    t: f32,
    id: u32,
}

impl Closest {
    /// Nothing found yet within `t_max`.
    fn within(t_max: f32) -> Closest {
        Closest {
            t: t_max,
            id: u32::MAX,
        }
    }

    /// Test `tri` (triangle `id`) against `ray` and keep it if it is the closest so far;
    /// returns its distance (≤ the best so far) or infinity, as the traversals' tests do.
    #[inline(always)]
    fn offer(&mut self, ray: &ShearedRay, id: u32, tri: &LocalTriangle) -> f32 {
        let t = intersect(ray, tri, self.t);
        if t != f32::INFINITY && (t < self.t || id < self.id) {
            self.t = t;
            self.id = id;
        }
        t
    }

    /// The hit record of the closest candidate, refined in `f64`, if there is one.
    fn hit(&self, geometry: &Geometry, ray: &Ray) -> Option<Hit> {
        (self.id != u32::MAX).then(|| Hit::refine(geometry, ray, self.id, self.t))
    }

    /// [`Closest::hit`] with the triangle's frame taken from (or added to) `frames`.
    #[inline]
    fn hit_on(&self, frames: &mut RecentFrames, geometry: &Geometry, ray: &Ray) -> Option<Hit> {
        (self.id != u32::MAX).then(|| Hit::refine_on(frames.of(geometry, self.id), ray, self.t))
    }
}

/// The frames of the last two triangles hit: a pixel's rays mostly hit the same triangle or the
/// two of one terrain cell, whose frames are then computed once ([`Hit::refine_on`]).
#[derive(Default)]
struct RecentFrames {
    frames: [Option<TriangleFrame>; 2],
    /// The slot the next new frame replaces.
    next: usize,
}

impl RecentFrames {
    #[inline]
    fn of(&mut self, geometry: &Geometry, triangle: u32) -> &TriangleFrame {
        let k = match self
            .frames
            .iter()
            .position(|f| f.is_some_and(|f| f.triangle == triangle))
        {
            Some(k) => k,
            None => {
                let k = self.next;
                self.frames[k] = Some(TriangleFrame::of(geometry, triangle));
                self.next = 1 - k;
                k
            }
        };
        self.frames[k].as_ref().expect("a frame in the slot")
    }
}

/// Up to [`PACKET`] rays prepared for a packet query. Rays that see nothing (an origin beyond
/// `f32`, see [`Tracer::prepare`]) get no lane; the others fill lanes `0..len` in order.
struct Packet {
    len: usize,
    /// Lanes past `len` hold a default ray that nothing reads.
    prepared: [Prepared; PACKET],
    t_max: [f32; PACKET],
    /// The ray (index in the chunk) of each lane.
    index: [usize; PACKET],
    /// The lane of each ray of the chunk, `None` for one that sees nothing.
    lane: [Option<usize>; PACKET],
}

impl Packet {
    fn new() -> Packet {
        Packet {
            len: 0,
            prepared: [Prepared::default(); PACKET],
            t_max: [0.0; PACKET],
            index: [0; PACKET],
            lane: [None; PACKET],
        }
    }

    /// Prepare `rays` (at most [`PACKET`]) in place (a packet is reused: it is too large to
    /// move around for each group of eight rays).
    fn fill(&mut self, tracer: &Tracer, rays: &[Ray]) {
        debug_assert!(rays.len() <= PACKET);
        self.len = 0;
        self.lane = [None; PACKET];
        // Parallel rays (an orthographic camera's, shadow rays to the sun) share the direction's
        // part of the preparation: `like` is the last lane prepared in full, and its direction.
        let mut like: Option<(DVec3, usize)> = None;
        for (k, ray) in rays.iter().enumerate() {
            let shared = like.filter(|&(d, _)| same_bits(d, ray.direction));
            let prepared = match shared {
                Some((_, i)) => tracer.prepare_like(ray, &self.prepared[i]),
                None => tracer.prepare(ray),
            };
            let Some(p) = prepared else { continue };
            let i = self.len;
            if shared.is_none() {
                like = Some((ray.direction, i));
            }
            self.t_max[i] = p.t_max;
            self.prepared[i] = p;
            self.index[i] = k;
            self.lane[k] = Some(i);
            self.len += 1;
        }
    }
}

/// The return of an any-hit walk's test: `f32::NEG_INFINITY` (stop, an occluder) when `found`,
/// infinity (go on) otherwise.
#[inline(always)]
fn stop_if(found: bool) -> f32 {
    if found {
        f32::NEG_INFINITY
    } else {
        f32::INFINITY
    }
}

/// Whether triangles `a` and `b` of `geometry` belong to one object and share an edge (a
/// heightfield cell's two, an OBJ quad's): the pairs the BVH and the parallel-ray grids bin as
/// one primitive.
fn share_an_edge(geometry: &Geometry, a: u32, b: u32) -> bool {
    let (ta, tb) = (
        &geometry.triangles()[a as usize],
        &geometry.triangles()[b as usize],
    );
    ta.object == tb.object && ta.v.iter().filter(|v| tb.v.contains(v)).count() >= 2
}

/// Whether two directions are the same bit for bit: `==` would take −0 for +0, whose prepared
/// directions differ (see [`prepared_direction`]).
#[inline]
fn same_bits(a: DVec3, b: DVec3) -> bool {
    a.to_array().map(f64::to_bits) == b.to_array().map(f64::to_bits)
}

/// A ray direction as the queries use it, in `f32`: a component below `f32::EPSILON` is set to
/// ±EPSILON, for both the box and the triangle test, so the box test's inverse is finite and
/// both tests agree on where the ray is. (A nadir ray then drifts 1.2e-7 per unit distance:
/// 0.1 mm over 1 km.)
fn prepared_direction(direction: DVec3) -> Vec3A {
    Vec3A::from(direction.as_vec3().to_array().map(|c| {
        if c.abs() <= f32::EPSILON {
            f32::EPSILON.copysign(c)
        } else {
            c
        }
    }))
}

impl AsRef<TraversalRay> for Prepared {
    fn as_ref(&self) -> &TraversalRay {
        &self.bvh
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::{ObjectKind, Transform, plane_mesh};

    fn plane(scale: f64) -> Result<Tracer> {
        let mut g = Geometry::new();
        let t = Transform::new([0.0; 3], [0.0; 3], [scale, 1.0, 1.0])?;
        g.add_object(
            "p",
            ObjectKind::Plane,
            &plane_mesh(10.0, 10.0)?,
            &t,
            &[],
            Some(0),
        )?;
        Tracer::new(g)
    }

    #[test]
    fn geometry_beyond_f32_is_refused_and_far_rays_see_nothing() {
        let e = plane(1e300).err().expect("refused").to_string();
        assert!(e.contains("within 1e15 of it"), "{e}");
        let t = plane(1.0).unwrap();
        let down = |z: f64| Ray::new(DVec3::new(1.0, 1.0, z), DVec3::new(0.0, 0.0, -1.0));
        assert_eq!(t.closest_hit(&down(10.0)).map(|h| h.t), Some(10.0));
        // 1e300 is finite in f64 but not in the f32 frame: a miss, not NaN slab tests.
        assert!(t.closest_hit(&down(1e300)).is_none());
        assert!(t.closest_hit_where(&down(1e300), |_| true).is_none());
        assert!(!t.occluded(&down(1e300)));
    }
}
