//! Helpers shared by the integration tests, one module per layer they serve.

pub mod expand;
pub mod maps;
pub mod render;
pub mod select;
