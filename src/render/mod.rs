//! Rendering a scene into hyperspectral cubes and the companion outputs.
