//! `mottle view`: a local web page for a folder mottle wrote (render, demo, select) — the
//! true-colour preview, any band with a contrast stretch, the material map and label products
//! as overlays with a legend, a clicked pixel's spectra and labels, and the report.
//!
//! - [`folder`] finds what the folder holds (every ENVI cube by its `*.hdr`);
//! - [`cube`] memory-maps a cube and reads one pixel or one band from it;
//! - [`stretch`] turns a band into a grey PNG;
//! - [`api`] answers the JSON API, [`routes`] maps requests to answers (and refuses everything
//!   outside the folder), [`server`] listens on loopback;
//! - [`assets`] is the page itself.
//!
//! See `docs/view.md` for the API and the choices made.

pub mod api;
pub mod assets;
pub mod cube;
pub mod folder;
pub mod routes;
pub mod server;
pub mod stretch;

pub use folder::SceneFolder;
pub use server::{RunningServer, ViewServer};
