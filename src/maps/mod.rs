//! Property maps (SPEC §5): material, texture, mixture and curve maps, and their evaluation at a hit.
