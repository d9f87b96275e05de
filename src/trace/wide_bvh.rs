//! The BVH: a 4-wide tree with uncompressed `f32` child boxes, built top-down with the binned
//! surface-area heuristic, and its closest-hit and any-hit traversals.
//!
//! Why hand-written rather than `obvhs` (the fastest BVH crate in our crate survey): on the
//! 2 M-triangle benchmark terrain (benches/trace.rs, CPU time per ray, same rays as Embree)
//! - `obvhs` 0.4 CWBVH, its own traversal: 2.0 M rays per CPU-second — Embree 3: 7.4;
//! - `obvhs` PLOC tree collapsed into the 4-wide layout below: 3.5–4.0, 16.9 nodes visited a ray;
//! - binned-SAH tree (below): 4.7–4.9, 10.3 nodes a ray; on a terrain-plus-3000-buildings scene
//!   it also beat PLOC for nadir (3.3 vs 2.8) and oblique perspective rays (8.7 vs 8.1).
//!
//! `obvhs`'s CWBVH decodes quantised child boxes at every node (a layout made for GPU memory
//! bandwidth), and PLOC's bottom-up clusters of grid cells have ragged, overlapping boxes; a
//! top-down split of a terrain gives clean rectangles. The target — half of Embree's
//! throughput — needs both changes. The code stays safe Rust but for the traversal stack's
//! uninitialised slots ([`Stack`]): the node test is four-lane min/max on glam's `Vec4`,
//! one SSE register.
//!
//! Layout: each node holds the boxes of up to four children as `[min/max][axis][child]` and a
//! reference per child: an inner node index, a leaf (first triangle slot and count), or empty
//! (with an inverted box that no ray enters). Nodes are stored depth first. A primitive is one
//! triangle or a pair (see `Tracer::new`); every leaf holds one primitive, and its triangles are
//! consecutive slots.
//!
//! The build is a pure function of the boxes (subtrees are built in parallel but joined in
//! order), so the tree — and every result — is the same on any number of threads.

use std::mem::MaybeUninit;

use glam::{Vec3A, Vec4};
use rayon::prelude::*;

use crate::error::{Error, Result};

/// Traversal stack capacity; the build refuses trees that could overflow it.
const STACK: usize = 128;
/// A traversal stack of [`STACK`] entries whose slots start uninitialised.
///
/// Why not `[T; STACK]`: zeroing 1 KB at every ray's start was 4 % of a nadir terrain ray's
/// CPU time (a `memset` per query). Soundness does not rest on the tree's depth: `push` and
/// `push_masked` index the array with a bounds check, and `pop` reads only a slot they wrote.
pub(super) struct Stack<T: Copy> {
    slots: [MaybeUninit<T>; STACK],
    len: usize,
}

impl<T: Copy> Stack<T> {
    #[inline(always)]
    pub(super) fn new() -> Self {
        Stack {
            slots: [const { MaybeUninit::uninit() }; STACK],
            len: 0,
        }
    }
    #[inline(always)]
    pub(super) fn push(&mut self, value: T) {
        self.slots[self.len] = MaybeUninit::new(value);
        self.len += 1;
    }
    /// Push the `values` whose bit is set in `mask`, in order, without a branch per value:
    /// each is written at the top, which advances past it only when it is kept. Needs four
    /// free slots (see the build's depth check).
    #[inline(always)]
    pub(super) fn push_masked(&mut self, values: [T; 4], mask: u32) {
        let top = &mut self.slots[self.len..self.len + 4];
        let mut kept = 0;
        for (i, &value) in values.iter().enumerate() {
            top[kept & 3] = MaybeUninit::new(value);
            kept += ((mask >> i) & 1) as usize;
        }
        self.len += kept;
    }
    #[inline(always)]
    pub(super) fn pop(&mut self) -> Option<T> {
        self.len = self.len.checked_sub(1)?;
        // SAFETY: slots below `len` were all written: `push` writes a slot before counting it,
        // `push_masked` counts only the slots below `len + kept`, each written when `kept`
        // reached it; `len` only decreases here.
        Some(unsafe { self.slots[self.len].assume_init() })
    }
}

/// Binned-SAH bins per axis.
const BINS: usize = 16;
/// Groups at least this large are built as separate parts in parallel.
const PARALLEL_MIN: usize = 16 * 1024;

const EMPTY: u32 = u32::MAX;
pub(super) const LEAF: u32 = 1 << 31;
const COUNT_SHIFT: u32 = 27;
const FIRST_MASK: u32 = (1 << COUNT_SHIFT) - 1;

/// An axis-aligned box.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Box3 {
    pub min: Vec3A,
    pub max: Vec3A,
}

impl Box3 {
    pub const EMPTY: Box3 = Box3 {
        min: Vec3A::splat(f32::INFINITY),
        max: Vec3A::splat(f32::NEG_INFINITY),
    };

    pub fn of_points(points: &[Vec3A]) -> Box3 {
        points.iter().fold(Box3::EMPTY, |b, &p| Box3 {
            min: b.min.min(p),
            max: b.max.max(p),
        })
    }
    pub fn union(&self, o: &Box3) -> Box3 {
        Box3 {
            min: self.min.min(o.min),
            max: self.max.max(o.max),
        }
    }
    /// Half the surface area (the SAH only compares areas).
    fn half_area(&self) -> f32 {
        let d = (self.max - self.min).max(Vec3A::ZERO);
        d.x * d.y + d.y * d.z + d.z * d.x
    }
    fn centroid(&self) -> [f32; 3] {
        ((self.min + self.max) * 0.5).to_array()
    }
}

#[derive(Debug, Clone, Copy)]
#[repr(C, align(64))]
pub(super) struct Node {
    /// `bounds[0]` = min, `bounds[1]` = max; then axis, then child.
    bounds: [[[f32; 4]; 3]; 2],
    pub(super) child: [u32; 4],
}

impl Node {
    const EMPTY: Node = Node {
        bounds: [[[f32::INFINITY; 4]; 3], [[f32::NEG_INFINITY; 4]; 3]],
        child: [EMPTY; 4],
    };

    fn set_child(&mut self, slot: usize, b: &Box3, r: u32) {
        for axis in 0..3 {
            self.bounds[0][axis][slot] = b.min[axis];
            self.bounds[1][axis][slot] = b.max[axis];
        }
        self.child[slot] = r;
    }
}

/// A ray as the traversal sees it: origin, inverse direction (all components finite and
/// non-zero), and which bound is near on each axis.
#[derive(Debug, Clone, Copy, Default)]
pub struct TraversalRay {
    origin: [f32; 3],
    inv_dir: [f32; 3],
    near: [usize; 3],
    pub(super) t_min: f32,
}

impl TraversalRay {
    /// `direction` must have no component of magnitude below `f32::EPSILON` (the tracer makes
    /// sure of it), so the inverse is finite.
    pub fn new(origin: [f32; 3], direction: [f32; 3], t_min: f32) -> TraversalRay {
        let inv_dir = direction.map(|d| 1.0 / d);
        TraversalRay {
            origin,
            inv_dir,
            near: inv_dir.map(|i| if i >= 0.0 { 0 } else { 1 }),
            t_min,
        }
    }

    /// The same direction from another origin (equal to [`TraversalRay::new`] with it).
    #[inline]
    pub fn moved(&self, origin: [f32; 3], t_min: f32) -> TraversalRay {
        TraversalRay {
            origin,
            t_min,
            ..*self
        }
    }
}

pub struct WideBvh {
    nodes: Vec<Node>,
    /// Input primitives in leaf order; their triangles fill the slots the leaves address.
    pub order: Vec<u32>,
}

/// A subtree under construction: its nodes (indices local to the part) and primitive order.
struct Part {
    nodes: Vec<Node>,
    order: Vec<u32>,
    /// Triangle slots used.
    slots: u32,
    depth: usize,
}

/// What the build reads.
struct Input<'a> {
    boxes: &'a [Box3],
    centroids: Vec<[f32; 3]>,
    sizes: &'a [u32],
}

impl WideBvh {
    /// Build over primitive boxes; primitive `i` stands for `sizes[i]` (1 to 16) consecutive
    /// triangle slots, laid out primitive after primitive in [`WideBvh::order`].
    pub fn build(boxes: &[Box3], sizes: &[u32]) -> Result<WideBvh> {
        let total: u64 = sizes.iter().map(|&s| s as u64).sum();
        if boxes.is_empty() || boxes.len() != sizes.len() || total > FIRST_MASK as u64 {
            return Err(Error::invalid(format!(
                "cannot build a BVH over {total} triangles: expected 1 to {FIRST_MASK}"
            )));
        }
        debug_assert!(sizes.iter().all(|s| (1..=16).contains(s)));
        let input = Input {
            boxes,
            centroids: boxes.iter().map(Box3::centroid).collect(),
            sizes,
        };
        let mut prims: Vec<u32> = (0..boxes.len() as u32).collect();
        let part = if prims.len() == 1 {
            // One primitive: a root with one leaf child.
            let mut node = Node::EMPTY;
            node.set_child(0, &boxes[0], LEAF | ((sizes[0] - 1) << COUNT_SHIFT));
            Part {
                nodes: vec![node],
                order: vec![0],
                slots: sizes[0],
                depth: 1,
            }
        } else {
            build_part(&input, &mut prims)
        };
        // Three entries a level below the root, and four free slots for a node's pushes.
        if 3 * part.depth + 4 > STACK {
            return Err(Error::invalid(format!(
                "the BVH is {} levels deep: too deep to traverse",
                part.depth
            )));
        }
        Ok(WideBvh {
            nodes: part.nodes,
            order: part.order,
        })
    }

    #[inline(always)]
    pub(super) fn node(&self, index: u32) -> &Node {
        &self.nodes[index as usize]
    }

    /// Bytes of the nodes and the primitive order.
    pub fn memory_bytes(&self) -> usize {
        self.nodes.len() * std::mem::size_of::<Node>() + self.order.len() * 4
    }

    /// Visit primitives along the ray nearest first. `test(slot, t_max)` returns the distance of
    /// an accepted hit (≤ `t_max`), or infinity; accepted hits shrink `t_max`.
    #[inline]
    pub fn closest(&self, ray: &TraversalRay, t_max: f32, mut test: impl FnMut(u32, f32) -> f32) {
        let mut t_max = t_max;
        let mut stack = Stack::new();
        stack.push((0u32, ray.t_min));
        while let Some((r, t_enter)) = stack.pop() {
            if t_enter > t_max {
                continue;
            }
            if r & LEAF != 0 {
                let (first, count) = leaf_range(r);
                for slot in first..first + count {
                    let t = test(slot, t_max);
                    if t < t_max {
                        t_max = t;
                    }
                }
                continue;
            }
            let node = &self.nodes[r as usize];
            let (t_near, hit) = intersect_children(node, ray, t_max);
            // Push the children hit, farthest first, so the nearest is popped next. One child
            // hit (the common case deep in the tree) skips the sort and its four branches on
            // the mask, which the branch predictor cannot learn.
            if hit & (hit.wrapping_sub(1)) == 0 {
                if hit != 0 {
                    let i = hit.trailing_zeros() as usize & 3;
                    stack.push((node.child[i], t_near[i]));
                }
                continue;
            }
            let mut order = [(0f32, 0u32); 4];
            let mut n = 0;
            for (i, (&t, &child)) in t_near.iter().zip(&node.child).enumerate() {
                if hit & (1 << i) != 0 {
                    let mut j = n;
                    while j > 0 && order[j - 1].0 < t {
                        order[j] = order[j - 1];
                        j -= 1;
                    }
                    order[j] = (t, child);
                    n += 1;
                }
            }
            for &(t, c) in &order[..n] {
                stack.push((c, t));
            }
        }
    }

    /// True as soon as `test(slot)` accepts a primitive along the ray within `t_max`.
    #[inline]
    pub fn any(&self, ray: &TraversalRay, t_max: f32, mut test: impl FnMut(u32) -> bool) -> bool {
        let mut stack = Stack::new();
        stack.push(0u32);
        while let Some(r) = stack.pop() {
            if r & LEAF != 0 {
                let (first, count) = leaf_range(r);
                if (first..first + count).any(&mut test) {
                    return true;
                }
                continue;
            }
            let node = &self.nodes[r as usize];
            let (_, hit) = intersect_children(node, ray, t_max);
            // The children entered, without a branch per child: which boxes a ray enters is
            // data the branch predictor cannot learn.
            stack.push_masked(node.child, hit);
        }
        false
    }
}

#[inline(always)]
pub(super) fn leaf_range(r: u32) -> (u32, u32) {
    (r & FIRST_MASK, ((r & !LEAF) >> COUNT_SHIFT) + 1)
}

/// Slab test of the four child boxes: entry distances and a bit mask of the boxes entered
/// within `[ray.t_min, t_max]`, four lanes at once; empty children have inverted boxes and
/// never pass. A NaN distance (a ray in a box's plane) keeps the lane's running bound.
#[inline(always)]
fn intersect_children(node: &Node, ray: &TraversalRay, t_max: f32) -> ([f32; 4], u32) {
    let (t_near, entered) = intersect_children_lanes(node, ray, t_max);
    (t_near.to_array(), entered.bitmask())
}

/// [`intersect_children`] with its results in lanes: the entry distances and which boxes are
/// entered.
#[inline(always)]
pub(super) fn intersect_children_lanes(
    node: &Node,
    ray: &TraversalRay,
    t_max: f32,
) -> (Vec4, glam::BVec4A) {
    // glam's Vec4 is one SSE register: written as loops over four floats, the test was
    // vectorised or not depending on the code around it.
    let mut t_near = Vec4::splat(ray.t_min);
    let mut t_far = Vec4::splat(t_max);
    for axis in 0..3 {
        let near = Vec4::from_array(node.bounds[ray.near[axis] & 1][axis]);
        let far = Vec4::from_array(node.bounds[(ray.near[axis] ^ 1) & 1][axis]);
        let (o, inv) = (
            Vec4::splat(ray.origin[axis]),
            Vec4::splat(ray.inv_dir[axis]),
        );
        // max/min as `a > b ? a : b` and `a < b ? a : b` (maxps, minps).
        t_near = ((near - o) * inv).max(t_near);
        t_far = ((far - o) * inv).min(t_far);
    }
    (t_near, t_near.cmple(t_far))
}

/// Build the subtree over `prims` (at least two) as a part whose root is its node 0.
fn build_part(input: &Input, prims: &mut [u32]) -> Part {
    let mut part = Part {
        nodes: Vec::new(),
        order: Vec::new(),
        slots: 0,
        depth: 0,
    };
    part.depth = build_node(input, prims, &mut part);
    part
}

/// Emit the node over `prims` (at least two) into `part`; returns the subtree depth.
fn build_node(input: &Input, prims: &mut [u32], part: &mut Part) -> usize {
    let index = part.nodes.len();
    part.nodes.push(Node::EMPTY);
    // Up to four groups: split in two, then split each half that holds more than one.
    let (a, b) = split_sah(input, prims);
    let mut groups: Vec<&mut [u32]> = Vec::with_capacity(4);
    for half in [a, b] {
        if half.len() == 1 {
            groups.push(half);
        } else {
            let (c, d) = split_sah(input, half);
            groups.push(c);
            groups.push(d);
        }
    }
    let boxes: Vec<Box3> = groups.iter().map(|g| bounds_of(input.boxes, g)).collect();
    let mut depth = 1;
    if groups.iter().any(|g| g.len() >= PARALLEL_MIN) {
        // Large groups become parts of their own, built in parallel, appended in order.
        let parts: Vec<Option<Part>> = groups
            .par_iter_mut()
            .map(|g| (g.len() > 1).then(|| build_part(input, g)))
            .collect();
        for (slot, (g, sub)) in groups.iter().zip(parts).enumerate() {
            let r = match sub {
                None => leaf(input, g[0], part),
                Some(sub) => {
                    depth = depth.max(1 + sub.depth);
                    append(part, sub)
                }
            };
            part.nodes[index].set_child(slot, &boxes[slot], r);
        }
    } else {
        for (slot, g) in groups.into_iter().enumerate() {
            let r = if g.len() == 1 {
                leaf(input, g[0], part)
            } else {
                let child = part.nodes.len() as u32;
                depth = depth.max(1 + build_node(input, g, part));
                child
            };
            part.nodes[index].set_child(slot, &boxes[slot], r);
        }
    }
    depth
}

/// A leaf over one primitive, appended to the part's order.
fn leaf(input: &Input, prim: u32, part: &mut Part) -> u32 {
    let first = part.slots;
    let count = input.sizes[prim as usize];
    part.order.push(prim);
    part.slots += count;
    LEAF | ((count - 1) << COUNT_SHIFT) | first
}

/// Append `sub` to `part`, shifting its node and slot references; returns its root reference.
fn append(part: &mut Part, sub: Part) -> u32 {
    let (node_offset, slot_offset) = (part.nodes.len() as u32, part.slots);
    part.nodes.extend(sub.nodes.into_iter().map(|mut n| {
        for c in &mut n.child {
            if *c == EMPTY {
            } else if *c & LEAF != 0 {
                *c += slot_offset;
            } else {
                *c += node_offset;
            }
        }
        n
    }));
    part.order.extend(sub.order);
    part.slots += sub.slots;
    node_offset
}

fn bounds_of(boxes: &[Box3], prims: &[u32]) -> Box3 {
    prims
        .iter()
        .fold(Box3::EMPTY, |b, &p| b.union(&boxes[p as usize]))
}

/// Split `prims` (at least two) in two by the binned surface-area heuristic (Wald, "On fast
/// construction of SAH-based bounding volume hierarchies", 2007): 16 bins per axis over the
/// centroid bounds, the plane minimising `area(left)·n_left + area(right)·n_right`. Falls back
/// to the median along the longest axis when every centroid falls in one bin.
fn split_sah<'a>(input: &Input, prims: &'a mut [u32]) -> (&'a mut [u32], &'a mut [u32]) {
    let c = &input.centroids;
    let mut lo = [f32::INFINITY; 3];
    let mut hi = [f32::NEG_INFINITY; 3];
    for &p in prims.iter() {
        for a in 0..3 {
            lo[a] = lo[a].min(c[p as usize][a]);
            hi[a] = hi[a].max(c[p as usize][a]);
        }
    }
    let bin = |p: u32, axis: usize, scale: f32| {
        (((c[p as usize][axis] - lo[axis]) * scale) as usize).min(BINS - 1)
    };
    // (cost, axis, last bin of the left side)
    let mut best: Option<(f32, usize, usize)> = None;
    for axis in 0..3 {
        let extent = hi[axis] - lo[axis];
        if extent <= 0.0 {
            continue;
        }
        let scale = BINS as f32 / extent;
        let mut counts = [0u32; BINS];
        let mut boxes = [Box3::EMPTY; BINS];
        for &p in prims.iter() {
            let b = bin(p, axis, scale);
            counts[b] += 1;
            boxes[b] = boxes[b].union(&input.boxes[p as usize]);
        }
        // Right-side areas and counts for every plane, then sweep from the left.
        let mut right = [(0f32, 0u32); BINS];
        let (mut acc, mut n) = (Box3::EMPTY, 0);
        for b in (1..BINS).rev() {
            acc = acc.union(&boxes[b]);
            n += counts[b];
            right[b] = (acc.half_area(), n);
        }
        let (mut acc, mut n) = (Box3::EMPTY, 0);
        for b in 0..BINS - 1 {
            acc = acc.union(&boxes[b]);
            n += counts[b];
            let (area_r, n_r) = right[b + 1];
            if n == 0 || n_r == 0 {
                continue;
            }
            let cost = acc.half_area() * n as f32 + area_r * n_r as f32;
            if best.is_none_or(|(c, _, _)| cost < c) {
                best = Some((cost, axis, b));
            }
        }
    }
    let Some((_, axis, last)) = best else {
        return split_median(input, prims);
    };
    let scale = BINS as f32 / (hi[axis] - lo[axis]);
    let mut left = 0;
    for j in 0..prims.len() {
        if bin(prims[j], axis, scale) <= last {
            prims.swap(left, j);
            left += 1;
        }
    }
    prims.split_at_mut(left)
}

/// Split at the median centroid along the longest axis (ties by primitive index).
fn split_median<'a>(input: &Input, prims: &'a mut [u32]) -> (&'a mut [u32], &'a mut [u32]) {
    let c = &input.centroids;
    let b = prims.iter().fold(Box3::EMPTY, |b, &p| {
        let q = Vec3A::from(c[p as usize]);
        Box3 {
            min: b.min.min(q),
            max: b.max.max(q),
        }
    });
    let d = b.max - b.min;
    let axis = if d.x >= d.y && d.x >= d.z {
        0
    } else if d.y >= d.z {
        1
    } else {
        2
    };
    let mid = prims.len() / 2;
    prims.select_nth_unstable_by(mid, |&p, &q| {
        c[p as usize][axis]
            .total_cmp(&c[q as usize][axis])
            .then(p.cmp(&q))
    });
    prims.split_at_mut(mid)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Boxes on a jittered grid with a few large ones, as a terrain with buildings would give.
    fn boxes(n: usize) -> Vec<Box3> {
        (0..n)
            .map(|i| {
                let h = (i as u32).wrapping_mul(2654435761) as f32 / u32::MAX as f32;
                let (x, y) = ((i % 300) as f32, (i / 300) as f32);
                let size = if i % 97 == 0 { 8.0 } else { 1.0 };
                let min = Vec3A::new(x, y, h * 5.0);
                Box3 {
                    min,
                    max: min + Vec3A::new(size, size, 1.0 + h),
                }
            })
            .collect()
    }

    #[test]
    fn every_primitive_once_and_the_same_tree_on_any_thread_count() {
        let b = boxes(60_000);
        let sizes: Vec<u32> = (0..b.len()).map(|i| 1 + (i % 2) as u32).collect();
        let build = |threads| {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap();
            pool.install(|| WideBvh::build(&b, &sizes).unwrap())
        };
        let (one, two) = (build(1), build(2));
        assert_eq!(one.order, two.order);
        assert_eq!(one.nodes.len(), two.nodes.len());
        for (p, q) in one.nodes.iter().zip(&two.nodes) {
            assert_eq!(p.child, q.child);
            assert_eq!(p.bounds, q.bounds);
        }
        let mut seen = one.order.clone();
        seen.sort();
        assert_eq!(seen, (0..b.len() as u32).collect::<Vec<_>>());
        // Leaves address consecutive slots covering all triangles exactly once.
        let mut slots = Vec::new();
        for n in &one.nodes {
            for &c in &n.child {
                if c != EMPTY && c & LEAF != 0 {
                    let (f, k) = leaf_range(c);
                    slots.extend(f..f + k);
                }
            }
        }
        slots.sort();
        let total: u32 = sizes.iter().sum();
        assert_eq!(slots, (0..total).collect::<Vec<_>>());
    }

    #[test]
    fn children_boxes_contain_their_primitives() {
        let b = boxes(5_000);
        let sizes = vec![1; b.len()];
        let bvh = WideBvh::build(&b, &sizes).unwrap();
        // Walk the tree with each node's box of each child and check containment.
        let mut stack = vec![(
            0u32,
            Box3 {
                min: Vec3A::splat(-1e9),
                max: Vec3A::splat(1e9),
            },
        )];
        while let Some((r, outer)) = stack.pop() {
            let n = &bvh.nodes[r as usize];
            for i in 0..4 {
                if n.child[i] == EMPTY {
                    continue;
                }
                let cb = Box3 {
                    min: Vec3A::new(n.bounds[0][0][i], n.bounds[0][1][i], n.bounds[0][2][i]),
                    max: Vec3A::new(n.bounds[1][0][i], n.bounds[1][1][i], n.bounds[1][2][i]),
                };
                assert!(cb.min.cmpge(outer.min).all() && cb.max.cmple(outer.max).all());
                if n.child[i] & LEAF != 0 {
                    let (f, _) = leaf_range(n.child[i]);
                    let p = &b[bvh.order[f as usize] as usize];
                    assert!(p.min.cmpge(cb.min).all() && p.max.cmple(cb.max).all());
                } else {
                    stack.push((n.child[i], cb));
                }
            }
        }
    }
}
