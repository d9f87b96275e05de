//! Packets: up to [`PACKET`] rays traversing the BVH together, for rays that share an
//! origin/direction pattern — a pixel's camera rays, and the shadow rays from a pixel's hits,
//! which all point at the sun from within the pixel's footprint.
//!
//! A packet walks one stack of nodes, each entry carrying the mask of the packet's rays that
//! entered it (Wald, Slusallek, Benthin & Wagner, "Interactive rendering with coherent ray
//! tracing", Eurographics 2001, with the per-ray masks of their later BVH packets). At a node
//! every ray of the entry's mask gets the same four-box slab test as alone, and a child is
//! pushed, once, with the mask of the rays that entered it; at a leaf each of those rays tests
//! the leaf's triangles. A ray therefore tests exactly the triangles of the leaves it enters
//! itself within its own range, as a lone ray's traversal does, and since the closest hit is the
//! least (distance, triangle index) over those tests and occlusion their existence, a packet's
//! results equal single-ray tracing's bit for bit, whatever the order the packet visits nodes.
//!
//! What it saves: a lone ray's traversal is a chain of dependent steps — pop, load the node,
//! test, push — whose latency, and a mispredicted branch or two a node, dominate; a packet pays
//! that chain once for all its rays, and the rays' box tests, independent of each other, run
//! back to back.

use glam::{BVec4A, Vec4};

use super::wide_bvh::{LEAF, Stack, TraversalRay, WideBvh, intersect_children_lanes, leaf_range};

/// The most rays a packet holds (one bit each in a `u32` mask; eight keep a node's work for the
/// packet within the registers and the L1 cache).
pub const PACKET: usize = 8;

/// The lanes set in `mask`, lowest first.
#[inline(always)]
fn lanes(mut mask: u32) -> impl Iterator<Item = usize> {
    std::iter::from_fn(move || {
        (mask != 0).then(|| {
            let i = mask.trailing_zeros() as usize;
            mask &= mask - 1;
            i
        })
    })
}

/// The children of `node` that the rays of `mask` enter: for each child the mask of the rays
/// that enter it within their `t_max`, and the nearest of their entry distances (+∞ for a child
/// no ray enters).
///
/// Every lane is tested and the inactive ones masked out afterwards: a loop of fixed length
/// whose branches the predictor learns, where skipping lanes branched on data.
#[inline(always)]
fn children_entered(
    bvh: &WideBvh,
    node: u32,
    rays: &[impl AsRef<TraversalRay>],
    t_max: &[f32],
    mask: u32,
) -> ([u32; 4], [f32; 4], [u32; 4]) {
    let node = bvh.node(node);
    let mut masks = [0u32; 4];
    let mut nearest = Vec4::INFINITY;
    for (i, (ray, &t_max)) in rays.iter().zip(t_max).enumerate() {
        let (t_near, entered) = intersect_children_lanes(node, ray.as_ref(), t_max);
        let hit = entered.bitmask() & 0u32.wrapping_sub((mask >> i) & 1);
        nearest = Vec4::select(lanes_of(hit), nearest.min(t_near), nearest);
        for (c, m) in masks.iter_mut().enumerate() {
            *m |= ((hit >> c) & 1) << i;
        }
    }
    (masks, nearest.to_array(), node.child)
}

/// The four-lane mask of the low four bits of `bits`.
#[inline(always)]
fn lanes_of(bits: u32) -> BVec4A {
    BVec4A::new(bits & 1 != 0, bits & 2 != 0, bits & 4 != 0, bits & 8 != 0)
}

/// `mask` without the lanes whose bound `t_max` lies before `t_enter` (no branch per lane).
#[inline(always)]
fn entering(mask: u32, t_enter: f32, t_max: &[f32]) -> u32 {
    let mut keep = 0;
    for (i, &t) in t_max.iter().enumerate() {
        keep |= ((t_enter <= t) as u32) << i;
    }
    mask & keep
}

impl WideBvh {
    /// [`WideBvh::closest`] for a packet of rays (at most [`PACKET`]): `test(lane, slot,
    /// t_max)` returns the distance of lane's accepted hit on `slot` (≤ `t_max`, which it
    /// shrinks for that lane) or infinity. `t_max` holds each lane's range on entry and its
    /// closest accepted distance on return.
    pub fn closest_packet(
        &self,
        rays: &[impl AsRef<TraversalRay>],
        t_max: &mut [f32],
        mut test: impl FnMut(usize, u32, f32) -> f32,
    ) {
        assert!(rays.len() <= PACKET && t_max.len() == rays.len());
        let all = (1u32 << rays.len()) - 1;
        let t_min = rays
            .iter()
            .fold(f32::INFINITY, |m, r| m.min(r.as_ref().t_min));
        let mut stack = Stack::new();
        stack.push((0u32, all, t_min));
        while let Some((r, mask, t_enter)) = stack.pop() {
            // Every ray of the entry enters the node at `t_enter` or later: those whose closest
            // hit is nearer leave it, as a lone ray does.
            let mask = entering(mask, t_enter, t_max);
            if mask == 0 {
                continue;
            }
            if r & LEAF != 0 {
                let (first, count) = leaf_range(r);
                for i in lanes(mask) {
                    for slot in first..first + count {
                        let t = test(i, slot, t_max[i]);
                        if t < t_max[i] {
                            t_max[i] = t;
                        }
                    }
                }
                continue;
            }
            let (masks, near, child) = children_entered(self, r, rays, t_max, mask);
            // Farthest first, so the nearest is popped next (any order gives the same hits).
            let mut order = [(0f32, 0u32, 0u32); 4];
            let mut n = 0;
            for c in 0..4 {
                if masks[c] != 0 {
                    let mut j = n;
                    while j > 0 && order[j - 1].0 < near[c] {
                        order[j] = order[j - 1];
                        j -= 1;
                    }
                    order[j] = (near[c], child[c], masks[c]);
                    n += 1;
                }
            }
            for &(t, c, m) in &order[..n] {
                stack.push((c, m, t));
            }
        }
    }

    /// [`WideBvh::any`] for a packet of rays (at most [`PACKET`]): `test(lane, slot)` says
    /// whether lane's ray is blocked by `slot`. Returns the mask of the blocked lanes; a lane
    /// stops at its first blocker, the packet when every lane has one.
    pub fn any_packet(
        &self,
        rays: &[impl AsRef<TraversalRay>],
        t_max: &[f32],
        mut test: impl FnMut(usize, u32) -> bool,
    ) -> u32 {
        assert!(rays.len() <= PACKET && t_max.len() == rays.len());
        let all = (1u32 << rays.len()) - 1;
        let mut open = all;
        let mut stack = Stack::new();
        stack.push((0u32, all));
        while let Some((r, mask)) = stack.pop() {
            let mask = mask & open;
            if mask == 0 {
                continue;
            }
            if r & LEAF != 0 {
                let (first, count) = leaf_range(r);
                for i in lanes(mask) {
                    if (first..first + count).any(|slot| test(i, slot)) {
                        open &= !(1 << i);
                    }
                }
                if open == 0 {
                    break;
                }
                continue;
            }
            let (masks, _, child) = children_entered(self, r, rays, t_max, mask);
            let entered = (masks[0] != 0) as u32
                | ((masks[1] != 0) as u32) << 1
                | ((masks[2] != 0) as u32) << 2
                | ((masks[3] != 0) as u32) << 3;
            stack.push_masked([0, 1, 2, 3].map(|c| (child[c], masks[c])), entered);
        }
        all & !open
    }
}
