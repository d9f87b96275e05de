//! The heightfield intersector: rays walk a heightfield's DEM grid through a min–max pyramid
//! (the "maximum mipmap" traversal of Tevs, Ihrke & Seidel, "Maximum mipmaps for fast, accurate,
//! and scalable dynamic height field rendering", I3D 2008, with minima too so that rays from any
//! side are culled) instead of a BVH over its triangles.
//!
//! The grid frame: sample (col, row) of a W × H DEM sits at grid point `(col, H−1−row, z)`,
//! where `z` is the object-space height; a world point maps to it by the inverse of the object's
//! transform followed by a division by the cell size. Cell (i, j) spans `[i, i+1] × [j, j+1]`
//! there. Level 0 of the pyramid holds the z range of each block of 4 × 4 cells, level `l+1`
//! that of 2 × 2 blocks of level `l`, up to a single block. Memory: two `f32` per 16 cells, plus a
//! third for the upper levels, plus 3 bits a cell for which triangles exist — about 1 byte a
//! cell, a quarter of an `f32` DEM; no triangles are stored.
//!
//! Every cell the ray may cross is tested with the *same* triangles the BVH would hold — the
//! geometry's vertices moved into the tracer's `f32` frame, in the geometry's vertex order — and
//! the same watertight test (`intersect`), so a hit (distance, triangle, and therefore its
//! `f64` refinement) equals the BVH's bit for bit. The pyramid only decides which cells to test;
//! its boxes are padded by more than the `f32` round-off of the slab tests, as the BVH's are,
//! so round-off never skips a cell the ray meets.

use glam::{DMat3, DVec3, Vec3A};

use super::intersect::{LocalTriangle, ShearedRay};
use super::wide_bvh::Box3;
use crate::geometry::{Geometry, HeightfieldGrid, ObjectInfo};

/// Cells per side of a level-0 block.
const BLOCK: u32 = 4;
/// Traversal stack capacity: at most 3 entries a level wait on the stack (the 4th is popped).
const STACK: usize = 3 * 32 + 1;

/// One level of the pyramid: the z range of each of its `nx × ny` blocks (row-major from grid
/// y = 0), each covering `span × span` cells; `[+∞, −∞]` for a block without triangles.
struct Level {
    nx: u32,
    ny: u32,
    span: u32,
    z: Vec<[f32; 2]>,
}

/// A heightfield's grid, its pyramid and its triangle occupancy.
pub struct HeightfieldIntersector {
    /// Samples per DEM row.
    width: u32,
    /// Cells along grid x and y.
    nx: u32,
    ny: u32,
    first_vertex: u32,
    first_triangle: u32,
    /// `grid = to_grid · (local + offset)` for a point in the tracer's local frame.
    to_grid: DMat3,
    offset: DVec3,
    /// Build-time part of the box padding along each grid axis (see [`GridRay::new`]).
    pad: [f32; 3],
    /// Largest grid coordinate magnitude along each axis.
    extent: [f32; 3],
    /// Bounds of the heightfield's triangles in the tracer's local frame (unpadded).
    pub bounds: Box3,
    levels: Vec<Level>,
    /// Two bits a cell, in DEM row-major cell order: bit `2c` for the cell's first triangle
    /// (top-left, bottom-left, bottom-right), `2c + 1` for its second (top-left, bottom-right,
    /// top-right), set when the triangle exists.
    occupancy: Vec<u64>,
    /// Triangles before each occupancy word.
    before: Vec<u32>,
}

/// A ray in the grid frame, with the per-ray padding of the slab tests.
pub struct GridRay {
    origin: [f32; 3],
    inv_dir: [f32; 3],
    dir: [f32; 3],
    pad: [f32; 3],
}

impl GridRay {
    /// The tracer's `f32` ray (local origin and direction, exactly those of its triangle test)
    /// in `grid`'s frame.
    pub fn new(grid: &HeightfieldIntersector, origin: Vec3A, direction: Vec3A) -> GridRay {
        let o = grid.to_grid * (origin.as_dvec3() + grid.offset);
        let d = grid.to_grid * direction.as_dvec3();
        // A zero component would make 0·∞ in a slab test; 1e-30 moves the ray by 1e-27 over a
        // kilometre, and keeps every product finite in f32.
        let dir = d.to_array().map(|c| {
            let c = c as f32;
            if c.abs() < 1e-30 {
                1e-30f32.copysign(c)
            } else {
                c
            }
        });
        let origin = o.to_array().map(|c| c as f32);
        // Slab-test round-off along an axis is a few ulp of the larger of the bound and the
        // origin coordinate; 1e-6 relative is eight times that.
        let mut pad = [0f32; 3];
        for a in 0..3 {
            pad[a] = grid.pad[a] + 1e-6 * (origin[a].abs() + grid.extent[a]);
        }
        GridRay {
            origin,
            inv_dir: dir.map(|d| 1.0 / d),
            dir,
            pad,
        }
    }

    /// Entry and exit distances of the padded box `lo..hi`.
    #[inline(always)]
    fn slab(&self, lo: [f32; 3], hi: [f32; 3]) -> (f32, f32) {
        let mut near = f32::NEG_INFINITY;
        let mut far = f32::INFINITY;
        for a in 0..3 {
            let t0 = (lo[a] - self.pad[a] - self.origin[a]) * self.inv_dir[a];
            let t1 = (hi[a] + self.pad[a] - self.origin[a]) * self.inv_dir[a];
            let (n, f) = if self.inv_dir[a] >= 0.0 {
                (t0, t1)
            } else {
                (t1, t0)
            };
            near = if n > near { n } else { near };
            far = if f < far { f } else { far };
        }
        (near, far)
    }
}

impl HeightfieldIntersector {
    /// Build the grid of heightfield `object` of `geometry`, or `None` when its triangles are
    /// not exactly the grid's (then the BVH takes them): `frame` is the tracer's local origin,
    /// `world_pad` the BVH's box padding (world units).
    pub fn build(
        geometry: &Geometry,
        info: &ObjectInfo,
        frame: DVec3,
        world_pad: f64,
    ) -> Option<HeightfieldIntersector> {
        let grid: HeightfieldGrid = info.grid?;
        let (w, h) = (grid.width, grid.height);
        let (nx, ny) = (w - 1, h - 1);
        let linear = grid.transform.linear();
        let inverse = linear.inverse();
        if !inverse.is_finite() {
            return None;
        }
        let to_grid =
            DMat3::from_diagonal(DVec3::new(1.0 / grid.cell[0], 1.0 / grid.cell[1], 1.0)) * inverse;
        let offset = frame - grid.transform.translation();
        let n_cells = nx as usize * ny as usize;
        let mut occupancy = vec![0u64; (2 * n_cells).div_ceil(64)];
        let (bx, by) = (nx.div_ceil(BLOCK), ny.div_ceil(BLOCK));
        let mut z0 = vec![[f64::INFINITY, f64::NEG_INFINITY]; bx as usize * by as usize];
        let mut bounds = Box3::EMPTY;
        let mut extent = [nx as f64, ny as f64, 0.0];
        let positions = geometry.positions();
        let local = |k: u32| Vec3A::from((positions[k as usize] - frame).as_vec3());
        let first = info.first_triangle;
        let mut last_bit: Option<usize> = None;
        for t in first..first + info.n_triangles {
            let v = geometry.triangles()[t as usize].v;
            let tl = v[0].checked_sub(info.first_vertex)?;
            let (row, col) = (tl / w, tl % w);
            if row >= ny || col >= nx {
                return None;
            }
            let second = if v[1..] == [v[0] + w, v[0] + w + 1] {
                0
            } else if v[1..] == [v[0] + w + 1, v[0] + 1] {
                1
            } else {
                return None;
            };
            let bit = 2 * (row as usize * nx as usize + col as usize) + second;
            // Ids follow the bit order (the id of a bit is the count of set bits before it).
            if last_bit.is_some_and(|b| b >= bit) {
                return None;
            }
            last_bit = Some(bit);
            let lv = v.map(local);
            if (lv[1] - lv[0]).cross(lv[2] - lv[0]).length_squared() <= 0.0 {
                return None; // the BVH leaves zero-area triangles out; let it handle this one
            }
            occupancy[bit / 64] |= 1 << (bit % 64);
            bounds = bounds.union(&Box3::of_points(&lv));
            // Grid cell (col, ny − 1 − row), in its level-0 block.
            let (i, j) = (col, ny - 1 - row);
            let block = &mut z0[(j / BLOCK * bx + i / BLOCK) as usize];
            for k in v {
                let z = (to_grid * (positions[k as usize] - grid.transform.translation())).z;
                block[0] = block[0].min(z);
                block[1] = block[1].max(z);
                extent[2] = f64::max(extent[2], z.abs());
            }
        }
        let mut before = Vec::with_capacity(occupancy.len());
        let mut count = 0u32;
        for word in &occupancy {
            before.push(count);
            count += word.count_ones();
        }
        // Grid-frame size of the BVH's world padding along each axis (a row norm of to_grid
        // bounds how far a world displacement of that length moves the grid coordinate), plus
        // the grid coordinates' own f32 rounding.
        let mut pad = [0f32; 3];
        for (a, p) in pad.iter_mut().enumerate() {
            let row = to_grid.row(a);
            *p = (world_pad * row.length() + 1e-6 * extent[a]) as f32;
        }
        let outward = |r: [f64; 2]| {
            if r[0] > r[1] {
                [f32::INFINITY, f32::NEG_INFINITY]
            } else {
                [(r[0] as f32).next_down(), (r[1] as f32).next_up()]
            }
        };
        let mut levels = vec![Level {
            nx: bx,
            ny: by,
            span: BLOCK,
            z: z0.into_iter().map(outward).collect(),
        }];
        while let Some(below) = levels.last().filter(|l| l.nx > 1 || l.ny > 1) {
            let (lx, ly) = (below.nx.div_ceil(2), below.ny.div_ceil(2));
            let mut z = vec![[f32::INFINITY, f32::NEG_INFINITY]; lx as usize * ly as usize];
            for j in 0..below.ny {
                for i in 0..below.nx {
                    let c = below.z[(j * below.nx + i) as usize];
                    let p = &mut z[(j / 2 * lx + i / 2) as usize];
                    p[0] = p[0].min(c[0]);
                    p[1] = p[1].max(c[1]);
                }
            }
            let span = below.span * 2;
            levels.push(Level {
                nx: lx,
                ny: ly,
                span,
                z,
            });
        }
        Some(HeightfieldIntersector {
            width: w,
            nx,
            ny,
            first_vertex: info.first_vertex,
            first_triangle: first,
            to_grid,
            offset,
            pad,
            extent: extent.map(|e| e as f32),
            bounds,
            levels,
            occupancy,
            before,
        })
    }

    /// Bytes held by the pyramid and the occupancy bits.
    pub fn memory_bytes(&self) -> usize {
        let pyramid: usize = self.levels.iter().map(|l| l.z.len() * 8).sum();
        pyramid + self.occupancy.len() * 8 + self.before.len() * 4
    }

    /// Visit the triangles the ray may hit, nearest blocks first: `test(id, triangle, t_max)`
    /// returns the distance of an accepted hit (≤ `t_max`), which shrinks `t_max`, or infinity;
    /// `f32::NEG_INFINITY` stops the walk (an any-hit query found its occluder). Returns the
    /// final `t_max`.
    ///
    /// `sheared` is the tracer's triangle-test ray, `ray` the same ray in this grid's frame;
    /// `positions`/`frame` the geometry's vertices and the tracer's local origin.
    #[allow(clippy::too_many_arguments)]
    pub fn walk(
        &self,
        positions: &[DVec3],
        frame: DVec3,
        ray: &GridRay,
        sheared: &ShearedRay,
        t_max: f32,
        mut test: impl FnMut(u32, &LocalTriangle, f32) -> f32,
    ) -> f32 {
        let mut t_max = t_max;
        let t_min = sheared.t_min;
        let top = self.levels.len() - 1;
        let (near, far) = self.block_slab(ray, top, 0, 0);
        let (near, far) = (near.max(t_min), far.min(t_max));
        if near > far {
            return t_max;
        }
        // A steep ray (a nadir view) crosses the relief's whole height range within a few
        // cells: test those directly rather than descend the pyramid to them.
        let reach = |a: usize| (ray.dir[a] * (far - near)).abs() + 2.0 * ray.pad[a];
        if reach(0) < 2.0 && reach(1) < 2.0 {
            let z = self.levels[top].z[0];
            let cells = ([0, 0], [self.nx, self.ny]);
            return self.walk_cells(
                positions,
                frame,
                ray,
                sheared,
                (near, far),
                cells,
                z,
                t_max,
                &mut test,
            );
        }
        // (level, block x, block y, entry distance)
        let mut stack = [(0u32, 0u32, 0u32, 0f32); STACK];
        stack[0] = (top as u32, 0, 0, near);
        let mut n = 1;
        while n > 0 {
            n -= 1;
            let (level, bx, by, t_enter) = stack[n];
            if t_enter > t_max {
                continue;
            }
            if level == 0 {
                t_max = self.walk_block(positions, frame, ray, sheared, bx, by, t_max, &mut test);
                if t_max == f32::NEG_INFINITY {
                    return t_max;
                }
                continue;
            }
            let child = level as usize - 1;
            let below = &self.levels[child];
            // The (up to four) children the ray enters, sorted farthest first for the stack.
            let mut order = [(0f32, 0u32, 0u32); 4];
            let mut k = 0;
            for cy in 2 * by..(2 * by + 2).min(below.ny) {
                for cx in 2 * bx..(2 * bx + 2).min(below.nx) {
                    let (near, far) = self.block_slab(ray, child, cx, cy);
                    let (near, far) = (near.max(t_min), far.min(t_max));
                    if near > far {
                        continue;
                    }
                    let mut j = k;
                    while j > 0 && order[j - 1].0 < near {
                        order[j] = order[j - 1];
                        j -= 1;
                    }
                    order[j] = (near, cx, cy);
                    k += 1;
                }
            }
            for &(t, cx, cy) in &order[..k] {
                stack[n] = (child as u32, cx, cy, t);
                n += 1;
            }
        }
        t_max
    }

    /// Entry and exit distances of block (bx, by) of `level` (infinite-empty when it holds no
    /// triangles).
    #[inline(always)]
    fn block_slab(&self, ray: &GridRay, level: usize, bx: u32, by: u32) -> (f32, f32) {
        let l = &self.levels[level];
        let z = l.z[(by * l.nx + bx) as usize];
        if z[0] > z[1] {
            return (f32::INFINITY, f32::NEG_INFINITY);
        }
        let (x0, y0) = (bx * l.span, by * l.span);
        let (x1, y1) = ((x0 + l.span).min(self.nx), (y0 + l.span).min(self.ny));
        ray.slab([x0 as f32, y0 as f32, z[0]], [x1 as f32, y1 as f32, z[1]])
    }

    /// Test the cells of level-0 block (bx, by) that the ray crosses.
    #[allow(clippy::too_many_arguments)]
    #[inline]
    fn walk_block(
        &self,
        positions: &[DVec3],
        frame: DVec3,
        ray: &GridRay,
        sheared: &ShearedRay,
        bx: u32,
        by: u32,
        t_max: f32,
        test: &mut impl FnMut(u32, &LocalTriangle, f32) -> f32,
    ) -> f32 {
        let (near, far) = self.block_slab(ray, 0, bx, by);
        let (i0, j0) = (bx * BLOCK, by * BLOCK);
        let cells = (
            [i0, j0],
            [(i0 + BLOCK).min(self.nx), (j0 + BLOCK).min(self.ny)],
        );
        let z = self.levels[0].z[(by * self.levels[0].nx + bx) as usize];
        self.walk_cells(
            positions,
            frame,
            ray,
            sheared,
            (near, far),
            cells,
            z,
            t_max,
            test,
        )
    }

    /// Test the cells `cells.0 .. cells.1` (grid x, y) under the ray's stretch `ta..tb`, whose
    /// heights lie in `z`.
    #[allow(clippy::too_many_arguments)]
    #[inline]
    fn walk_cells(
        &self,
        positions: &[DVec3],
        frame: DVec3,
        ray: &GridRay,
        sheared: &ShearedRay,
        (ta, tb): (f32, f32),
        cells: ([u32; 2], [u32; 2]),
        z: [f32; 2],
        t_max: f32,
        test: &mut impl FnMut(u32, &LocalTriangle, f32) -> f32,
    ) -> f32 {
        let mut t_max = t_max;
        let (ta, tb) = (ta.max(sheared.t_min), tb.min(t_max));
        if ta > tb {
            return t_max;
        }
        // The cells under the ray's stretch [ta, tb] inside the range.
        let range = |a: usize, lo: u32, hi: u32| {
            let (pa, pb) = (
                ray.origin[a] + ta * ray.dir[a],
                ray.origin[a] + tb * ray.dir[a],
            );
            let (p0, p1) = (pa.min(pb) - ray.pad[a], pa.max(pb) + ray.pad[a]);
            let first = (p0.floor().max(lo as f32) as u32).min(hi - 1);
            let last = (p1.floor().max(lo as f32) as u32).min(hi - 1);
            first..last + 1
        };
        let (cols, rows) = (
            range(0, cells.0[0], cells.1[0]),
            range(1, cells.0[1], cells.1[1]),
        );
        let w = self.width;
        let z_row = self.to_grid.row(2);
        let z_offset = z_row.dot(self.offset);
        for j in rows {
            for i in cols.clone() {
                let (near, far) = ray.slab(
                    [i as f32, j as f32, z[0]],
                    [(i + 1) as f32, (j + 1) as f32, z[1]],
                );
                if near.max(sheared.t_min) > far.min(t_max) {
                    continue;
                }
                let row = self.ny - 1 - j;
                let bit = 2 * (row as usize * self.nx as usize + i as usize);
                let word = self.occupancy[bit / 64];
                let bits = (word >> (bit % 64)) & 3;
                if bits == 0 {
                    continue;
                }
                let id0 = self.first_triangle
                    + self.before[bit / 64]
                    + (word & ((1u64 << (bit % 64)) - 1)).count_ones();
                let tl = self.first_vertex + row * w + i;
                let p = |k: u32| {
                    let v = (positions[k as usize] - frame).as_vec3();
                    [v.x, v.y, v.z, 0.0]
                };
                let corners = [p(tl), p(tl + w + 1), p(tl + w), p(tl + 1)];
                // The cell's own height range (grid z of its four corners), a tighter box.
                let mut cz = [f32::INFINITY, f32::NEG_INFINITY];
                for v in &corners {
                    let gz =
                        z_row.dot(DVec3::new(v[0] as f64, v[1] as f64, v[2] as f64)) + z_offset;
                    cz = [cz[0].min(gz as f32), cz[1].max(gz as f32)];
                }
                let (near, far) = ray.slab(
                    [i as f32, j as f32, cz[0]],
                    [(i + 1) as f32, (j + 1) as f32, cz[1]],
                );
                if near.max(sheared.t_min) > far.min(t_max) {
                    continue;
                }
                let [vtl, vbr, vbl, vtr] = corners;
                if bits & 1 != 0 {
                    let tri = [vtl, vbl, vbr];
                    let t = test(id0, &tri, t_max);
                    if t < t_max {
                        t_max = t;
                        if t == f32::NEG_INFINITY {
                            return t;
                        }
                    }
                }
                if bits & 2 != 0 {
                    let tri = [vtl, vbr, vtr];
                    let t = test(id0 + (bits & 1) as u32, &tri, t_max);
                    if t < t_max {
                        t_max = t;
                        if t == f32::NEG_INFINITY {
                            return t;
                        }
                    }
                }
            }
        }
        t_max
    }
}
