//! Reading DIRSIG's own inputs — a material database (`.mat`) and the `<maplist>` of a scene
//! file — and converting them into a mottle scene file (`mottle import dirsig`).
//!
//! * [`tagvalue`]: the tag-value syntax of `.mat` files;
//! * [`material_db`]: `MATERIAL_ENTRY` sections → IDs, names, emissivity files;
//! * [`maplist`]: the scene XML's `<materialmap>` / `<texturemap>` entries;
//! * [`projector`]: DIRSIG projector options → [`crate::project::ProjectorConfig`];
//! * [`convert`]: all of it → scene TOML, with notes on what cannot be carried.
//!
//! Every element and what becomes of it is listed in `docs/dirsig.md`.

pub mod convert;
pub mod maplist;
pub mod material_db;
pub mod projector;
pub mod tagvalue;

pub use convert::{Import, ImportOptions, ZeroRun, import_dirsig};
pub use maplist::{DirsigMap, MapKind, SceneMaps, TextureBand};
pub use material_db::{MaterialDatabase, MaterialEntry, TemperatureMap};
