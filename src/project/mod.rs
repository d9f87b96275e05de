//! Map projection (SPEC §4): from a ray hit to a texel, by drape (tiling) or by UV coordinates.
