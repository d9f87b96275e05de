//! Importers: other simulators' inputs turned into mottle scene files.
//!
//! * [`dirsig`]: a DIRSIG material database and scene `<maplist>` → a scene file
//!   (`mottle import dirsig`, `docs/dirsig.md`).
//!
//! An importer writes the scene file's text from the configuration types of the layers below it
//! (projectors, maps); it sits above the scene layer so that it may use the scene's types too.

pub mod dirsig;
