//! The integration tests, one crate with a module per layer of `src/` (see `src/lib.rs` for the
//! order): each layer's folder holds the tests of that layer's modules and of the command-line
//! tools that front them (`stats` holds `mottle expand`, `render` holds `mottle render`, `cli` the
//! cross-cutting checks: every bad input, the demo, the fuzz regressions).
//!
//! One crate compiles and links once, where a crate per file linked the library 50 times. Tests
//! that must own their process stay separate crates at the top of `tests/`: `maps_no_alloc.rs`
//! (a counting global allocator), `render_memory.rs` (address-space limits) and
//! `render_interrupt.rs` (signals to a running render).

mod support;

// The architecture itself: no module under `src/` imports from a layer above it.
mod layers;

mod cli;
mod import;
mod io;
mod maps;
mod project;
mod render;
mod scene;
mod select;
mod stats;
mod trace;
mod view;
