//! The parallel-ray grid: a 2-D grid over the plane across one ray direction, each cell listing
//! the triangles whose projection along that direction may cover it, nearest first. It serves
//! the ray families of a render that share one direction exactly — an orthographic camera's rays
//! and the shadow rays towards the sun — in place of the BVH: a ray's whole line projects to a
//! single point of the plane, so its candidates are the few triangles of one cell, where a BVH
//! walk visits every node whose box the ray passes through (a shadow ray that reaches the sun
//! crosses the whole scene's boxes above it).
//!
//! The plane and its coordinates are those of the watertight triangle test
//! ([`intersect`](super::intersect::intersect), Woop, Benthin & Wald 2013): with `kz` the
//! direction's largest axis and the shear `sx = d_kx / d_kz`, `sy = d_ky / d_kz`, a point `p`
//! projects to `P(p) = (p_kx − sx·p_kz, p_ky − sy·p_kz)`, and the test decides whether `P(origin)`
//! lies in the triangle `P(v₀) P(v₁) P(v₂)` from the vertices' own `f32` coordinates. Its
//! distance is the barycentric mean of the vertices' `(v_kz − o_kz) / d_kz`, so it lies between
//! the smallest and largest of those: each triangle keeps that range (`near`, `far`, less the
//! origin's share) for the cell walk to stop at the first triangle beyond the closest hit.
//!
//! The footprints and depths are computed in `f64` from the triangles' `f32` vertices and
//! rounded outward; a query widens the ray's point by a margin of more than a hundred times the
//! `f32` round-off of the test's coordinates, so every triangle the test could accept is a
//! candidate. The hits are then exactly the BVH's (the same triangles under the same test, and
//! the closest-hit tie rule of the caller), which `tests/it/trace/parallel.rs` checks on every
//! kind of ray.

use arrayvec::ArrayVec;
use glam::Vec3A;

use super::intersect::{LocalTriangle, ShearedRay};

/// Relative size of the margins (against the coordinates' magnitude): the test's `f32`
/// coordinates carry a few units of 2⁻²⁴ of it.
const MARGIN: f64 = 4e-6;

/// The most cells a grid may have, and entries per triangle beyond which its cells are made
/// coarser (a few huge triangles over a fine grid would otherwise list themselves everywhere).
const MAX_CELLS: usize = 1 << 23;
const MAX_ENTRIES_PER_TRIANGLE: usize = 24;

/// Marks a footprint that covers two triangles, `id` and `id + 1` (the two of a heightfield
/// cell, or an OBJ quad: consecutive triangles of one object sharing an edge), whose footprints
/// nearly coincide; one entry a cell then stands for both.
const PAIR: u32 = 1 << 31;

/// A triangle's projection: its footprint on the plane (`a`, `b` ranges) and the range of its
/// vertices' depth `v_kz / d_kz`, all rounded outward to `f32`.
#[derive(Clone, Copy)]
struct Footprint {
    a: [f32; 2],
    b: [f32; 2],
    near: f32,
    far: f32,
}

/// The triangles of a scene binned across one ray direction (see the module documentation).
pub struct ParallelGrid {
    /// The prepared (`f32`, see `Tracer::prepare`) direction it serves, bit for bit.
    pub direction: Vec3A,
    /// The triangle test's ray of that direction (from the origin; `ShearedRay::moved` gives
    /// any other's).
    pub sheared: ShearedRay,
    /// The test's axes (kx, ky, kz) and shear (sx, sy, sz) for that direction.
    axes: [usize; 3],
    shear: [f64; 3],
    /// Plane coordinates of the grid's first corner, cell size, cells along a and b.
    corner: [f64; 2],
    inv_cell: f64,
    cells: [usize; 2],
    /// `entries[first[c]..first[c + 1]]` are cell `c`'s triangles (indices into `footprints`
    /// and `ids`), by increasing `near`.
    first: Vec<u32>,
    entries: Vec<u32>,
    footprints: Vec<Footprint>,
    /// Geometry triangle index of each footprint, with [`PAIR`] when it covers that triangle
    /// and the next.
    ids: Vec<u32>,
    /// Largest magnitude of a vertex coordinate, and of a vertex depth.
    reach: f64,
    depth_reach: f64,
}

impl ParallelGrid {
    /// Bin `triangles` (geometry index and `f32` local vertices) for rays of the prepared
    /// direction `direction`, whose triangle test's ray is `sheared`; `pairs` says whether
    /// triangle `id` and `id + 1` (both listed) share an edge in one object, so one footprint
    /// may stand for both. `None`
    /// when the scene projects to nothing usable (no triangles, or non-finite coordinates).
    pub fn build(
        direction: Vec3A,
        sheared: ShearedRay,
        triangles: impl Iterator<Item = (u32, LocalTriangle)>,
        pairs: impl Fn(u32) -> bool,
    ) -> Option<ParallelGrid> {
        let (axes, shear) = sheared.shear_frame();
        let shear = shear.map(f64::from);
        let [kx, ky, kz] = axes;
        let mut footprints: Vec<Footprint> = Vec::new();
        let mut ids = Vec::new();
        let (mut reach, mut depth_reach) = (0f64, 0f64);
        let mut lo = [f64::INFINITY; 2];
        let mut hi = [f64::NEG_INFINITY; 2];
        for (id, tri) in triangles {
            let mut a = [f64::INFINITY, f64::NEG_INFINITY];
            let mut b = a;
            let mut z = a;
            for v in &tri {
                let v = v.map(f64::from);
                reach = reach.max(v[kx].abs()).max(v[ky].abs()).max(v[kz].abs());
                let (pa, pb, pz) = (
                    v[kx] - shear[0] * v[kz],
                    v[ky] - shear[1] * v[kz],
                    v[kz] * shear[2],
                );
                a = [a[0].min(pa), a[1].max(pa)];
                b = [b[0].min(pb), b[1].max(pb)];
                z = [z[0].min(pz), z[1].max(pz)];
            }
            depth_reach = depth_reach.max(z[0].abs()).max(z[1].abs());
            lo = [lo[0].min(a[0]), lo[1].min(b[0])];
            hi = [hi[0].max(a[1]), hi[1].max(b[1])];
            let outward = |r: [f64; 2]| [(r[0] as f32).next_down(), (r[1] as f32).next_up()];
            let (a, b, z) = (outward(a), outward(b), outward(z));
            let f = Footprint {
                a,
                b,
                near: z[0],
                far: z[1],
            };
            // The second of a pair joins the first's footprint.
            if let (Some(last), Some(prev)) = (ids.last_mut(), footprints.last_mut())
                && *last & PAIR == 0
                && *last + 1 == id
                && pairs(*last)
            {
                *last |= PAIR;
                *prev = prev.union(&f);
                continue;
            }
            footprints.push(f);
            ids.push(id);
        }
        let n = footprints.len();
        if n == 0 || !(lo[0].is_finite() && lo[1].is_finite() && hi[0].is_finite()) {
            return None;
        }
        // A cell for two footprints, square cells; coarser while the footprints would list
        // themselves too often (huge triangles) or the grid would be too large. (A cell a
        // footprint measured 1.5 % fewer instructions on the detection scene, but 12 % slower
        // rays on a terrain whose cells it matched, where every footprint's outward rounding
        // spills into its neighbours.)
        let span = [(hi[0] - lo[0]).max(0.0), (hi[1] - lo[1]).max(0.0)];
        let target = (n / 2).clamp(1, MAX_CELLS) as f64;
        // A footprint of no area (every triangle seen edge-on along one line) takes cells along
        // its length; one of no extent at all, a single cell.
        let usable = |c: f64| c.is_finite() && c > 0.0;
        let cell = [
            (span[0] * span[1] / target).sqrt(),
            span[0].max(span[1]) / target,
            1.0,
        ];
        let mut cell = cell.into_iter().find(|&c| usable(c)).unwrap_or(1.0);
        let corner = lo;
        loop {
            let cells = span.map(|s| ((s / cell).floor() as usize + 1).max(1));
            let grid = Binning {
                corner,
                inv_cell: 1.0 / cell,
                cells,
            };
            let too_many = cells[0].saturating_mul(cells[1]) > MAX_CELLS;
            let entries: usize = if too_many {
                usize::MAX
            } else {
                footprints.iter().map(|f| grid.count(f)).sum()
            };
            if entries <= MAX_ENTRIES_PER_TRIANGLE * n + (1 << 20) && entries < u32::MAX as usize {
                let (first, entries) = grid.fill(&footprints, entries);
                return Some(ParallelGrid {
                    direction,
                    sheared,
                    axes,
                    shear,
                    corner,
                    inv_cell: grid.inv_cell,
                    cells,
                    first,
                    entries,
                    footprints,
                    ids,
                    reach,
                    depth_reach,
                });
            }
            cell *= 2.0;
        }
    }

    /// Bytes held by the grid.
    pub fn memory_bytes(&self) -> usize {
        self.first.len() * 4
            + self.entries.len() * 4
            + self.footprints.len() * std::mem::size_of::<Footprint>()
            + self.ids.len() * 4
    }

    /// Where the ray from the local `origin` along this grid's direction, starting at `t_min`,
    /// meets the plane: its query box and depth limits.
    #[inline(always)]
    pub fn locate(&self, origin: Vec3A, t_min: f32) -> PlanePoint {
        let [kx, ky, kz] = self.axes;
        let o = [origin.x as f64, origin.y as f64, origin.z as f64];
        let pa = o[kx] - self.shear[0] * o[kz];
        let pb = o[ky] - self.shear[1] * o[kz];
        let s = o[kz] * self.shear[2];
        // The margins: the test's coordinates are vertex minus origin, sheared (|sx|, |sy| ≤ 1).
        let extent = self.reach + o[kx].abs().max(o[ky].abs()).max(o[kz].abs());
        let pad = MARGIN * 3.0 * extent;
        let pad_t = MARGIN * (self.depth_reach + s.abs());
        // The query box and the depth before which a footprint lies wholly before the ray's
        // start, in f32: the conversions' round-off (2⁻²⁴ relative) is far inside the margins.
        PlanePoint {
            qa: [(pa - pad) as f32, (pa + pad) as f32],
            qb: [(pb - pad) as f32, (pb + pad) as f32],
            s,
            pad_t,
            behind: (t_min as f64 + s - pad_t) as f32,
        }
    }

    /// The cells a query box overlaps along each plane axis (inclusive), found as the binning
    /// found a footprint's (so a footprint that overlaps the box shares one of them with it);
    /// `None` when the box lies outside the grid.
    #[inline]
    fn cells_of(&self, point: &PlanePoint) -> Option<[(usize, usize); 2]> {
        let range = |axis: usize, q: [f32; 2]| {
            let n = self.cells[axis];
            let lo = (q[0] as f64 - self.corner[axis]) * self.inv_cell;
            let hi = (q[1] as f64 - self.corner[axis]) * self.inv_cell;
            // NaN fails both comparisons' negations: no cells.
            if !(hi >= 0.0 && lo < n as f64) {
                return None;
            }
            // The casts saturate (a negative `lo` gives cell 0).
            Some(((lo as usize).min(n - 1), (hi as usize).min(n - 1)))
        };
        Some([range(0, point.qa)?, range(1, point.qb)?])
    }

    /// Visit the candidate triangles of the ray from the local `origin` along this grid's
    /// direction, within `t_min ..= t_max`, nearest first per cell: `test(id, triangle,
    /// bound)` returns the distance of an accepted hit (≤ `bound`, which it shrinks) or
    /// infinity, `f32::NEG_INFINITY` to stop (an any-hit query's occluder); `triangle(id)` gives
    /// a triangle's local vertices. Returns the final bound, as the BVH's traversals do.
    #[inline]
    pub fn walk(
        &self,
        origin: Vec3A,
        t_min: f32,
        t_max: f32,
        triangle: impl Fn(u32) -> LocalTriangle,
        test: impl FnMut(u32, &LocalTriangle, f32) -> f32,
    ) -> f32 {
        self.walk_cells(&self.locate(origin, t_min), t_max, triangle, test)
    }

    /// [`ParallelGrid::walk`] from the ray's plane point, through its cells' lists.
    #[inline]
    pub fn walk_cells(
        &self,
        point: &PlanePoint,
        t_max: f32,
        triangle: impl Fn(u32) -> LocalTriangle,
        mut test: impl FnMut(u32, &LocalTriangle, f32) -> f32,
    ) -> f32 {
        let Some([ia, ib]) = self.cells_of(point) else {
            return t_max;
        };
        let mut bound = t_max;
        let mut limit = point.beyond(bound);
        for j in ib.0..=ib.1 {
            for i in ia.0..=ia.1 {
                let c = j * self.cells[0] + i;
                let list = &self.entries[self.first[c] as usize..self.first[c + 1] as usize];
                'cell: for chunk in list.chunks(64) {
                    let mut cover =
                        point.covered(chunk.iter().map(|&k| &self.footprints[k as usize]));
                    while cover != 0 {
                        let k = chunk[cover.trailing_zeros() as usize] as usize;
                        cover &= cover - 1;
                        // Sorted by `near`: every later triangle lies beyond the closest hit too.
                        if self.footprints[k].near > limit {
                            break 'cell;
                        }
                        bound = test_footprint(self.ids[k], &triangle, bound, &mut test);
                        if bound == f32::NEG_INFINITY {
                            return bound;
                        }
                        limit = point.beyond(bound);
                    }
                }
            }
        }
        bound
    }

    /// How the leading rays of `rays` are walked: `(n, Some(union))` when the first `n` of them
    /// — at least `min`, and on while the union of their query boxes spans at most
    /// [`BUNDLE_CELLS`] cells: consecutive nearby rays, such as a pixel's — go into one bundle
    /// whose boxes' union is `union`; `(n, None)` when the first `n` walk their cells one by
    /// one (fewer than `min` rays, or the first `min` already too spread out). `point(ray)` is
    /// a ray's plane point, `None` for one that sees nothing.
    pub fn bundle_of<T>(
        &self,
        rays: &[T],
        min: usize,
        point: impl Fn(&T) -> Option<&PlanePoint>,
    ) -> (usize, Option<PlanePoint>) {
        let spans = |u: &PlanePoint| self.cells_of(u).map_or(0, cell_count);
        let join = |u: Option<PlanePoint>, r: &T| match (u, point(r)) {
            (Some(u), Some(p)) => Some(u.union(p)),
            (u, p) => u.or(p.copied()),
        };
        if rays.len() < min {
            return (rays.len(), None);
        }
        // The first `min` rays, tried together once (so rays too spread out to bundle cost one
        // cell count per `min` of them).
        let union = rays[..min].iter().fold(None, join);
        let Some(mut union) = union.filter(|u| spans(u) <= BUNDLE_CELLS) else {
            return (min, None);
        };
        let mut n = min;
        for r in &rays[min..] {
            if let Some(p) = point(r) {
                let wider = union.union(p);
                if spans(&wider) > BUNDLE_CELLS {
                    break;
                }
                union = wider;
            }
            n += 1;
        }
        (n, Some(union))
    }

    /// Gather into `bundle` the candidates of the rays of a bundle whose query boxes' union is
    /// `union` ([`ParallelGrid::bundle_of`]) from their cells once: every footprint that covers
    /// the union and reaches past the earliest start, nearest first, with its triangles'
    /// vertices (`triangle(id)`). Each ray then walks that short list
    /// ([`ParallelGrid::walk_bundle`]) instead of its cells. `false` (and an empty bundle) when
    /// the union spans more than [`BUNDLE_CELLS`] cells or covers more than [`BUNDLE`]
    /// footprints: the rays walk their cells.
    pub fn gather(
        &self,
        union: &PlanePoint,
        triangle: impl Fn(u32) -> LocalTriangle,
        bundle: &mut Bundle,
    ) -> bool {
        bundle.candidates.clear();
        let Some(cells @ [ia, ib]) = self.cells_of(union) else {
            return false;
        };
        if cell_count(cells) > BUNDLE_CELLS {
            return false;
        }
        // The covering footprints of every cell (a footprint over several cells comes once
        // per cell), kept without branching on which do; then by increasing `near` (ties by
        // index), without the repeats.
        let mut found = [0u32; 4 * BUNDLE];
        let mut n = 0;
        for j in ib.0..=ib.1 {
            for i in ia.0..=ia.1 {
                let c = j * self.cells[0] + i;
                let list = &self.entries[self.first[c] as usize..self.first[c + 1] as usize];
                for &k in list {
                    if n == found.len() {
                        return false;
                    }
                    found[n] = k;
                    n += usize::from(union.covers(&self.footprints[k as usize]));
                }
            }
        }
        let found = &mut found[..n];
        found.sort_unstable_by(|&x, &y| {
            let (fx, fy) = (&self.footprints[x as usize], &self.footprints[y as usize]);
            fx.near.total_cmp(&fy.near).then(x.cmp(&y))
        });
        let mut m = usize::from(n > 0);
        for i in 1..n {
            found[m] = found[i];
            m += usize::from(found[i] != found[m - 1]);
        }
        if m > BUNDLE {
            return false;
        }
        bundle.candidates.extend(found[..m].iter().map(|&k| {
            let id = self.ids[k as usize];
            let first = id & !PAIR;
            let second = if id & PAIR != 0 {
                triangle(first + 1)
            } else {
                [[0.0; 4]; 3]
            };
            Candidate {
                footprint: self.footprints[k as usize],
                id,
                triangles: [triangle(first), second],
            }
        }));
        true
    }

    /// [`ParallelGrid::walk_cells`] on the candidates a [`ParallelGrid::gather`] of the
    /// ray's bundle collected (with the ray's point among its points): the same triangles
    /// under the same test, so the same hits.
    #[inline]
    pub fn walk_bundle(
        &self,
        bundle: &Bundle,
        point: &PlanePoint,
        t_max: f32,
        mut test: impl FnMut(u32, &LocalTriangle, f32) -> f32,
    ) -> f32 {
        let candidates = &bundle.candidates;
        let mut cover = point.covered(candidates.iter().map(|c| &c.footprint));
        let mut bound = t_max;
        let mut limit = point.beyond(bound);
        while cover != 0 {
            let c = &candidates[cover.trailing_zeros() as usize];
            cover &= cover - 1;
            if c.footprint.near > limit {
                break;
            }
            let first = c.id & !PAIR;
            let triangle = |id: u32| c.triangles[(id - first) as usize];
            bound = test_footprint(c.id, triangle, bound, &mut test);
            if bound == f32::NEG_INFINITY {
                return bound;
            }
            limit = point.beyond(bound);
        }
        bound
    }
}

impl Footprint {
    fn union(&self, o: &Footprint) -> Footprint {
        Footprint {
            a: [self.a[0].min(o.a[0]), self.a[1].max(o.a[1])],
            b: [self.b[0].min(o.b[0]), self.b[1].max(o.b[1])],
            near: self.near.min(o.near),
            far: self.far.max(o.far),
        }
    }
}

/// Cells in the ranges [`ParallelGrid::cells_of`] gives.
fn cell_count([a, b]: [(usize, usize); 2]) -> usize {
    (a.1 - a.0 + 1) * (b.1 - b.0 + 1)
}

/// Test the triangle of footprint id `id` under `test` within `bound`, and the next one too
/// for a [`PAIR`] (unless the first stopped the walk); returns the new bound.
#[inline(always)]
fn test_footprint(
    id: u32,
    triangle: impl Fn(u32) -> LocalTriangle,
    bound: f32,
    test: &mut impl FnMut(u32, &LocalTriangle, f32) -> f32,
) -> f32 {
    let first = id & !PAIR;
    let mut bound = bound.min(test(first, &triangle(first), bound));
    if id & PAIR != 0 && bound != f32::NEG_INFINITY {
        bound = bound.min(test(first + 1, &triangle(first + 1), bound));
    }
    bound
}

/// Where one ray of a grid's direction meets the plane ([`ParallelGrid::locate`]).
#[derive(Clone, Copy, Debug)]
pub struct PlanePoint {
    /// The ray's point widened by the margin: the query box.
    qa: [f32; 2],
    qb: [f32; 2],
    /// The origin's share of the depths (`o_kz · sz`) and the depth margin.
    s: f64,
    pad_t: f64,
    /// The depth before which a footprint lies wholly before the ray's start.
    behind: f32,
}

impl PlanePoint {
    /// The depth beyond which a footprint lies wholly past `bound`.
    #[inline]
    fn beyond(&self, bound: f32) -> f32 {
        (bound as f64 + self.s + self.pad_t) as f32
    }

    /// Whether footprint `f` covers the query box and reaches past the ray's start.
    #[inline(always)]
    fn covers(&self, f: &Footprint) -> bool {
        (self.qa[1] >= f.a[0])
            & (self.qa[0] <= f.a[1])
            & (self.qb[1] >= f.b[0])
            & (self.qb[0] <= f.b[1])
            & (f.far >= self.behind)
    }

    /// A bit for each of up to 64 `footprints` that covers the point, found without branching
    /// on them (which do is data, not a pattern a branch predictor learns).
    #[inline(always)]
    fn covered<'f>(&self, footprints: impl Iterator<Item = &'f Footprint>) -> u64 {
        let mut cover = 0u64;
        for (b, f) in footprints.enumerate() {
            cover |= u64::from(self.covers(f)) << b;
        }
        cover
    }

    /// The point standing for both `self` and `o` in a gather: the union of the query boxes,
    /// the earlier start.
    fn union(&self, o: &PlanePoint) -> PlanePoint {
        PlanePoint {
            qa: [self.qa[0].min(o.qa[0]), self.qa[1].max(o.qa[1])],
            qb: [self.qb[0].min(o.qb[0]), self.qb[1].max(o.qb[1])],
            s: self.s,
            pad_t: self.pad_t,
            behind: self.behind.min(o.behind),
        }
    }
}

/// The most candidates a bundle holds, and the most cells its rays may spread over.
pub const BUNDLE: usize = 32;
pub const BUNDLE_CELLS: usize = 4;

/// The candidates of a bundle of nearby rays ([`ParallelGrid::gather`]), nearest first.
#[derive(Default)]
pub struct Bundle {
    candidates: ArrayVec<Candidate, BUNDLE>,
}

/// A footprint of a bundle, with its triangle index ([`PAIR`] and all) and the vertices of
/// its triangles (both of a pair).
struct Candidate {
    footprint: Footprint,
    id: u32,
    triangles: [LocalTriangle; 2],
}

/// A grid's cells while it is being sized and filled.
struct Binning {
    corner: [f64; 2],
    inv_cell: f64,
    cells: [usize; 2],
}

impl Binning {
    /// The cells a footprint overlaps along each axis (inclusive).
    fn span(&self, f: &Footprint) -> [(usize, usize); 2] {
        let along = |axis: usize, r: [f32; 2]| {
            let n = self.cells[axis];
            let at = |x: f32| {
                let c = ((x as f64 - self.corner[axis]) * self.inv_cell).max(0.0);
                (c as usize).min(n - 1)
            };
            (at(r[0]), at(r[1]))
        };
        [along(0, f.a), along(1, f.b)]
    }

    fn count(&self, f: &Footprint) -> usize {
        let [(a0, a1), (b0, b1)] = self.span(f);
        (a1 - a0 + 1) * (b1 - b0 + 1)
    }

    /// The cell lists (offsets and entries, `total` of them), each by increasing `near` (ties
    /// by index, so the layout is one for any build).
    fn fill(&self, footprints: &[Footprint], total: usize) -> (Vec<u32>, Vec<u32>) {
        let n_cells = self.cells[0] * self.cells[1];
        let mut first = vec![0u32; n_cells + 1];
        for f in footprints {
            let [(a0, a1), (b0, b1)] = self.span(f);
            for j in b0..=b1 {
                for i in a0..=a1 {
                    first[j * self.cells[0] + i + 1] += 1;
                }
            }
        }
        for c in 0..n_cells {
            first[c + 1] += first[c];
        }
        let mut next = first.clone();
        let mut entries = vec![0u32; total];
        for (k, f) in footprints.iter().enumerate() {
            let [(a0, a1), (b0, b1)] = self.span(f);
            for j in b0..=b1 {
                for i in a0..=a1 {
                    let slot = &mut next[j * self.cells[0] + i];
                    entries[*slot as usize] = k as u32;
                    *slot += 1;
                }
            }
        }
        for c in 0..n_cells {
            let list = &mut entries[first[c] as usize..first[c + 1] as usize];
            list.sort_unstable_by(|&x, &y| {
                let (fx, fy) = (&footprints[x as usize], &footprints[y as usize]);
                fx.near.total_cmp(&fy.near).then(x.cmp(&y))
            });
        }
        (first, entries)
    }
}
