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
//! third for the upper levels, plus 2 bits a cell for which of its triangles exist and a
//! running count of them every 32 cells — about 1 byte a cell, a quarter of an `f32` DEM; no
//! triangles are stored.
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
    /// The horizontal grid axis along which the ray moves most (0 for x, 1 for y).
    major: usize,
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
            major: if dir[0].abs() >= dir[1].abs() { 0 } else { 1 },
        }
    }

    /// Grid coordinate `a` of the point at distance `t`.
    #[inline(always)]
    fn at(&self, a: usize, t: f32) -> f32 {
        self.origin[a] + t * self.dir[a]
    }

    /// Entry and exit distances of the padded slab `lo..hi` along axis `a`.
    #[inline(always)]
    fn slab_axis(&self, a: usize, lo: f32, hi: f32) -> (f32, f32) {
        let t0 = (lo - self.pad[a] - self.origin[a]) * self.inv_dir[a];
        let t1 = (hi + self.pad[a] - self.origin[a]) * self.inv_dir[a];
        if self.inv_dir[a] >= 0.0 {
            (t0, t1)
        } else {
            (t1, t0)
        }
    }

    /// The part of the stretch `t0..t1` where the ray's height lies in the range `z` (padded):
    /// the stretch through the box of a block or cell whose sides it is known to cross there.
    /// `None` when there is none, always for the empty range `[+∞, −∞]`.
    #[inline(always)]
    fn within_heights(&self, t0: f32, t1: f32, z: [f32; 2]) -> Option<(f32, f32)> {
        let (near, far) = self.slab_axis(2, z[0], z[1]);
        let (t0, t1) = (max(t0, near), min(t1, far));
        (t0 <= t1 && z[0] <= z[1]).then_some((t0, t1))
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

    /// Visit the triangles the ray may hit, in order along the ray: `test(id, triangle, t_max)`
    /// returns the distance of an accepted hit (≤ `t_max`), which shrinks `t_max`, or infinity;
    /// `f32::NEG_INFINITY` stops the walk (an any-hit query found its occluder). Returns the
    /// final `t_max`.
    ///
    /// The walk is incremental: the ray's stretch through the grid's box is swept block by
    /// block ([`sweep`], a 2-D DDA) at level 0, 3, 6, … — the first where it crosses at most
    /// eight blocks, or the coarsest multiple of 3 the pyramid has. A block whose height range the ray passes only above (or below) is
    /// skipped; in one it may meet, the part of the stretch inside the block's height range is
    /// swept at the level three finer (8 × 8 blocks), down to level 0 and then to cells, whose
    /// two triangles are tested. A steep ray (under one cell of horizontal travel through the
    /// relief's height range, as a nadir view's) sweeps the one to four cells under it
    /// directly. The walk ends at the first block entered beyond the closest hit so far.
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
        let top = self.levels.len() - 1;
        let z = self.levels[top].z[0];
        if z[0] > z[1] {
            return t_max;
        }
        let (near, far) = ray.slab([0.0, 0.0, z[0]], [self.nx as f32, self.ny as f32, z[1]]);
        let (near, far) = (max(near, sheared.t_min), min(far, t_max));
        if near > far {
            return t_max;
        }
        // The stretch's length in cells along its major horizontal axis.
        let reach = max(ray.dir[0].abs(), ray.dir[1].abs()) * (far - near);
        let walk = Walk {
            grid: self,
            positions,
            frame,
            ray,
        };
        // A steep ray (a nadir view) spans at most two cells along each axis: sweep those.
        if reach < 1.0 {
            return walk.cells([0, 0], [self.nx, self.ny], (near, far), t_max, &mut test);
        }
        // Levels 0, 3, 6, …, so each descent lands on level 0: start at the first whose
        // blocks the stretch crosses at most eight of.
        let mut level = 0;
        while level + 3 <= top && 8.0 * self.levels[level].span as f32 <= reach {
            level += 3;
        }
        let l = &self.levels[level];
        walk.blocks(level, [0, 0], [l.nx, l.ny], (near, far), t_max, &mut test)
    }
}

/// One ray's walk over one grid.
struct Walk<'a> {
    grid: &'a HeightfieldIntersector,
    positions: &'a [DVec3],
    frame: DVec3,
    ray: &'a GridRay,
}

impl Walk<'_> {
    /// Sweep the blocks `lo..hi` of `level` under the ray's stretch `t`, descending into those
    /// whose height range the ray may meet (over the part of the stretch inside that range);
    /// `bound` is the closest hit so far.
    fn blocks<F: FnMut(u32, &LocalTriangle, f32) -> f32>(
        &self,
        level: usize,
        lo: [u32; 2],
        hi: [u32; 2],
        t: (f32, f32),
        bound: f32,
        test: &mut F,
    ) -> f32 {
        let grid = self.grid;
        let l = &grid.levels[level];
        sweep(
            self.ray,
            l.span,
            lo,
            hi,
            t,
            bound,
            |bx, by, t0, t1, bound| {
                let z = l.z[(by * l.nx + bx) as usize];
                let Some((t0, t1)) = self.ray.within_heights(t0, t1, z) else {
                    return bound;
                };
                if level == 0 {
                    let (i, j) = (bx * BLOCK, by * BLOCK);
                    let hi = [(i + BLOCK).min(grid.nx), (j + BLOCK).min(grid.ny)];
                    return self.cells([i, j], hi, (t0, t1), bound, test);
                }
                // Levels are 0, 3, 6, …: a block holds 8 × 8 blocks of the level below.
                let child = level - 3;
                let r = 1 << 3;
                let c = &grid.levels[child];
                let hi = [((bx + 1) * r).min(c.nx), ((by + 1) * r).min(c.ny)];
                self.blocks(child, [bx * r, by * r], hi, (t0, t1), bound, test)
            },
        )
    }

    /// Sweep the cells `lo..hi` under the ray's stretch `t`, testing their triangles. (Testing
    /// each cell's own height range first, from its four corners, measured no faster: the
    /// block's range has already cut the stretch to a cell or two of relief.)
    fn cells<F: FnMut(u32, &LocalTriangle, f32) -> f32>(
        &self,
        lo: [u32; 2],
        hi: [u32; 2],
        t: (f32, f32),
        bound: f32,
        test: &mut F,
    ) -> f32 {
        let grid = self.grid;
        let w = grid.width;
        sweep(self.ray, 1, lo, hi, t, bound, |i, j, _, _, bound| {
            let row = grid.ny - 1 - j;
            let bit = 2 * (row as usize * grid.nx as usize + i as usize);
            let word = grid.occupancy[bit / 64];
            let bits = (word >> (bit % 64)) & 3;
            if bits == 0 {
                return bound;
            }
            let tl = (grid.first_vertex + row * w + i) as usize;
            let (w, p) = (w as usize, self.positions);
            let corners = [p[tl], p[tl + w + 1], p[tl + w], p[tl + 1]];
            let local = |p: DVec3| {
                let v = (p - self.frame).as_vec3();
                [v.x, v.y, v.z, 0.0]
            };
            let (vtl, vbr) = (local(corners[0]), local(corners[1]));
            let (vbl, vtr) = (local(corners[2]), local(corners[3]));
            let id0 = grid.first_triangle
                + grid.before[bit / 64]
                + (word & ((1u64 << (bit % 64)) - 1)).count_ones();
            let mut bound = bound;
            if bits & 1 != 0 {
                bound = min(bound, test(id0, &[vtl, vbl, vbr], bound));
                if bound == f32::NEG_INFINITY {
                    return bound;
                }
            }
            if bits & 2 != 0 {
                bound = min(
                    bound,
                    test(id0 + (bits & 1) as u32, &[vtl, vbr, vtr], bound),
                );
            }
            bound
        })
    }
}

/// Visit the blocks of `span × span` cells with indices in `lo..hi` that the ray's stretch
/// `ta..tb` passes over (through their boxes padded by the ray's `pad`), in order along the
/// ray: `visit(bx, by, t0, t1, bound)` gets each block with the ray's stretch over it and the
/// closest hit so far, and returns the new bound; the sweep stops at the first block entered
/// beyond the bound, or when the bound becomes `f32::NEG_INFINITY`. Returns the final bound.
///
/// The sweep is a 2-D DDA that cannot skip a block through round-off: it steps along the
/// ray's major horizontal axis one column (a row of blocks across that axis) at a time, and in
/// each column visits every block of the padded stretch's extent along the minor axis — one or
/// two, since the ray moves less along the minor axis than along the major one.
#[inline(always)]
fn sweep(
    ray: &GridRay,
    span: u32,
    lo: [u32; 2],
    hi: [u32; 2],
    (ta, tb): (f32, f32),
    bound: f32,
    mut visit: impl FnMut(u32, u32, f32, f32, f32) -> f32,
) -> f32 {
    let (major, minor) = (ray.major, 1 - ray.major);
    let inv_s = 1.0 / span as f32; // exact: spans are powers of two
    // The blocks along axis `a` that the padded stretch t0..t1 reaches, clamped to lo..hi.
    let extent = |a: usize, t0: f32, t1: f32| {
        let (p0, p1) = (ray.at(a, t0), ray.at(a, t1));
        // floor(p / s) clamped: the cast truncates a value already ≥ lo ≥ 0, which floors it.
        let index = |p: f32| (max(p * inv_s, lo[a] as f32) as u32).min(hi[a] - 1);
        (
            index(min(p0, p1) - ray.pad[a]),
            index(max(p0, p1) + ray.pad[a]),
        )
    };
    let mut bound = bound;
    let (c0, c1) = extent(major, ta, tb);
    for k in 0..=c1 - c0 {
        let c = if ray.dir[major] >= 0.0 {
            c0 + k
        } else {
            c1 - k
        };
        let (u0, u1) = ray.slab_axis(major, (c * span) as f32, ((c + 1) * span) as f32);
        let (u0, u1) = (max(u0, ta), min(min(u1, tb), bound));
        if u0 > bound {
            break;
        }
        if u0 > u1 {
            continue;
        }
        let (r0, r1) = extent(minor, u0, u1);
        for m in 0..=r1 - r0 {
            let r = if ray.dir[minor] >= 0.0 {
                r0 + m
            } else {
                r1 - m
            };
            let (v0, v1) = ray.slab_axis(minor, (r * span) as f32, ((r + 1) * span) as f32);
            let (t0, t1) = (max(u0, v0), min(u1, v1));
            if t0 > t1 {
                continue;
            }
            let (bx, by) = if major == 0 { (c, r) } else { (r, c) };
            bound = visit(bx, by, t0, t1, bound);
            if bound == f32::NEG_INFINITY {
                return bound;
            }
        }
    }
    bound
}

/// The smaller of two floats as one `minss` (`f32::min` also handles NaN, which costs a few
/// instructions more in the inner loops; no NaN reaches them).
#[inline(always)]
fn min(a: f32, b: f32) -> f32 {
    if a < b { a } else { b }
}

/// The larger of two floats (see [`min`]).
#[inline(always)]
fn max(a: f32, b: f32) -> f32 {
    if a > b { a } else { b }
}
