//! `MapConfig`: one `[[map]]` table of the scene file, as the kind its `type` names — the enum
//! the `map_kinds!` list in `maps/mod.rs` generates over every kind's configuration.
//!
//! Every key is documented in `docs/maps.md`. Image paths are relative to the scene file's folder.

use std::path::Path;

use super::{MAP_KINDS, MapConfig};
use crate::project::ProjectorConfig;

/// Generates, from the list of kinds — one line each,
/// `"type" => Variant(Config) builds Level(Map)`, where `Config` implements
/// [`MapKind`](super::MapKind) and `Map`, what it builds, implements `Level`
/// ([`MaterialLevel`](super::MaterialLevel) or [`CurveLevel`](super::CurveLevel)):
///
/// - the serde enum [`MapConfig`] tagged by `type`, the list [`MAP_KINDS`] of the names, and
///   [`MapConfig::kind`], the one dispatch from a configuration to its kind;
/// - the enums `MaterialLevelMap` and `CurveLevelMap` of the built maps of each level, which
///   implement their level by a `match` — a static dispatch the compiler inlines, which a
///   `dyn` call would not be (measured: ~10 % of the evaluation time of a hit).
macro_rules! map_kinds {
    ($($type:literal => $variant:ident($config:ty) builds $level:ident($built:ty),)+) => {
        /// One map of the scene, as its `type` names it.
        #[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
        #[serde(tag = "type")]
        pub enum MapConfig {
            $(#[serde(rename = $type)] $variant($config),)+
        }

        /// Every map kind, as the scene file's `type` names it (the order of the messages that
        /// list them).
        pub const MAP_KINDS: &[&str] = &[$($type),+];

        impl MapConfig {
            /// The map's kind: what the loader asks of every map.
            pub fn kind(&self) -> &dyn $crate::maps::MapKind {
                match self {
                    $(MapConfig::$variant(c) => c,)+
                }
            }
        }

        $crate::maps::config::map_kinds!(@levels [] [] [] [] [] $($level $variant($built),)+);
    };
    // Sort the built maps into their levels, one kind at a time: [material] [curve] [normal]
    // [spectrum] [temperature].
    (@levels [$($m:tt)*] [$($c:tt)*] [$($n:tt)*] [$($s:tt)*] [$($t:tt)*] MaterialLevel $v:ident($b:ty), $($rest:tt)*) => {
        $crate::maps::config::map_kinds!(@levels [$($m)* $v($b),] [$($c)*] [$($n)*] [$($s)*] [$($t)*] $($rest)*);
    };
    (@levels [$($m:tt)*] [$($c:tt)*] [$($n:tt)*] [$($s:tt)*] [$($t:tt)*] CurveLevel $v:ident($b:ty), $($rest:tt)*) => {
        $crate::maps::config::map_kinds!(@levels [$($m)*] [$($c)* $v($b),] [$($n)*] [$($s)*] [$($t)*] $($rest)*);
    };
    (@levels [$($m:tt)*] [$($c:tt)*] [$($n:tt)*] [$($s:tt)*] [$($t:tt)*] NormalLevel $v:ident($b:ty), $($rest:tt)*) => {
        $crate::maps::config::map_kinds!(@levels [$($m)*] [$($c)*] [$($n)* $v($b),] [$($s)*] [$($t)*] $($rest)*);
    };
    (@levels [$($m:tt)*] [$($c:tt)*] [$($n:tt)*] [$($s:tt)*] [$($t:tt)*] SpectrumLevel $v:ident($b:ty), $($rest:tt)*) => {
        $crate::maps::config::map_kinds!(@levels [$($m)*] [$($c)*] [$($n)*] [$($s)* $v($b),] [$($t)*] $($rest)*);
    };
    (@levels [$($m:tt)*] [$($c:tt)*] [$($n:tt)*] [$($s:tt)*] [$($t:tt)*] TemperatureLevel $v:ident($b:ty), $($rest:tt)*) => {
        $crate::maps::config::map_kinds!(@levels [$($m)*] [$($c)*] [$($n)*] [$($s)*] [$($t)* $v($b),] $($rest)*);
    };
    (@levels [$($mv:ident($mb:ty),)*] [$($cv:ident($cb:ty),)*] [$($nv:ident($nb:ty),)*] [$($sv:ident($sb:ty),)*] [$($tv:ident($tb:ty),)*]) => {
        $crate::maps::config::map_kinds!(@normal $($nv($nb),)*);
        $crate::maps::config::map_kinds!(@temperature $($tv($tb),)*);
        $crate::maps::config::map_kinds!(@spectrum $($sv($sb),)*);
        /// A built map that decides which materials are at a point, of any kind.
        #[derive(Debug, Clone)]
        pub enum MaterialLevelMap {
            $($mv($mb),)*
        }

        $(impl From<$mb> for MaterialLevelMap {
            fn from(map: $mb) -> Self {
                MaterialLevelMap::$mv(map)
            }
        })*

        impl $crate::maps::MaterialLevel for MaterialLevelMap {
            fn name(&self) -> &str {
                match self {
                    $(MaterialLevelMap::$mv(m) => $crate::maps::MaterialLevel::name(m),)*
                }
            }
            fn label(&self) -> &'static str {
                match self {
                    $(MaterialLevelMap::$mv(m) => $crate::maps::MaterialLevel::label(m),)*
                }
            }
            fn projector(&self) -> &$crate::project::Projector {
                match self {
                    $(MaterialLevelMap::$mv(m) => $crate::maps::MaterialLevel::projector(m),)*
                }
            }
            #[inline]
            fn choose(&self, hit: &$crate::trace::Hit) -> $crate::maps::Choice {
                match self {
                    $(MaterialLevelMap::$mv(m) => $crate::maps::MaterialLevel::choose(m, hit),)*
                }
            }
            #[inline]
            fn blend(&self, hit: &$crate::trace::Hit) -> $crate::maps::Blend {
                match self {
                    $(MaterialLevelMap::$mv(m) => $crate::maps::MaterialLevel::blend(m, hit),)*
                }
            }
            fn outcomes(&self) -> Vec<$crate::maps::Outcome> {
                match self {
                    $(MaterialLevelMap::$mv(m) => $crate::maps::MaterialLevel::outcomes(m),)*
                }
            }
        }

        /// A built map that decides which curve of a material's family is used, of any kind.
        #[derive(Debug, Clone)]
        pub enum CurveLevelMap {
            $($cv($cb),)*
        }

        $(impl From<$cb> for CurveLevelMap {
            fn from(map: $cb) -> Self {
                CurveLevelMap::$cv(map)
            }
        })*

        impl $crate::maps::CurveLevel for CurveLevelMap {
            fn name(&self) -> &str {
                match self {
                    $(CurveLevelMap::$cv(m) => $crate::maps::CurveLevel::name(m),)*
                }
            }
            fn label(&self) -> &'static str {
                match self {
                    $(CurveLevelMap::$cv(m) => $crate::maps::CurveLevel::label(m),)*
                }
            }
            fn projector(&self) -> &$crate::project::Projector {
                match self {
                    $(CurveLevelMap::$cv(m) => $crate::maps::CurveLevel::projector(m),)*
                }
            }
            fn check_family(&self, material: &str, n_curves: usize) -> $crate::error::Result<()> {
                match self {
                    $(CurveLevelMap::$cv(m) => $crate::maps::CurveLevel::check_family(m, material, n_curves),)*
                }
            }
            #[inline]
            fn curve_at(&self, hit: &$crate::trace::Hit) -> Option<u32> {
                match self {
                    $(CurveLevelMap::$cv(m) => $crate::maps::CurveLevel::curve_at(m, hit),)*
                }
            }
        }
    };
    // The built maps that tilt the shading normal, of any kind.
    (@normal $($nv:ident($nb:ty),)*) => {
        /// A built map that tilts the shading normal, of any kind.
        #[derive(Debug, Clone)]
        pub enum NormalLevelMap {
            $($nv($nb),)*
        }

        $(impl From<$nb> for NormalLevelMap {
            fn from(map: $nb) -> Self {
                NormalLevelMap::$nv(map)
            }
        })*

        impl $crate::maps::NormalLevel for NormalLevelMap {
            fn name(&self) -> &str {
                match self {
                    $(NormalLevelMap::$nv(m) => $crate::maps::NormalLevel::name(m),)*
                }
            }
            fn label(&self) -> &'static str {
                match self {
                    $(NormalLevelMap::$nv(m) => $crate::maps::NormalLevel::label(m),)*
                }
            }
            fn projector(&self) -> &$crate::project::Projector {
                match self {
                    $(NormalLevelMap::$nv(m) => $crate::maps::NormalLevel::projector(m),)*
                }
            }
            #[inline]
            fn normal_at(&self, hit: &$crate::trace::Hit) -> Option<glam::DVec3> {
                match self {
                    $(NormalLevelMap::$nv(m) => $crate::maps::NormalLevel::normal_at(m, hit),)*
                }
            }
        }
    };
    // The built maps that give temperatures, of any kind.
    (@temperature $($tv:ident($tb:ty),)*) => {
        /// A built map that gives the surface temperature, of any kind.
        #[derive(Debug, Clone)]
        pub enum TemperatureLevelMap {
            $($tv($tb),)*
        }

        $(impl From<$tb> for TemperatureLevelMap {
            fn from(map: $tb) -> Self {
                TemperatureLevelMap::$tv(map)
            }
        })*

        impl $crate::maps::TemperatureLevel for TemperatureLevelMap {
            fn name(&self) -> &str {
                match self {
                    $(TemperatureLevelMap::$tv(m) => $crate::maps::TemperatureLevel::name(m),)*
                }
            }
            fn label(&self) -> &'static str {
                match self {
                    $(TemperatureLevelMap::$tv(m) => $crate::maps::TemperatureLevel::label(m),)*
                }
            }
            fn projector(&self) -> &$crate::project::Projector {
                match self {
                    $(TemperatureLevelMap::$tv(m) => $crate::maps::TemperatureLevel::projector(m),)*
                }
            }
            fn range(&self) -> (f64, f64) {
                match self {
                    $(TemperatureLevelMap::$tv(m) => $crate::maps::TemperatureLevel::range(m),)*
                }
            }
            #[inline]
            fn temperature_at(&self, hit: &$crate::trace::Hit) -> Option<f32> {
                match self {
                    $(TemperatureLevelMap::$tv(m) => $crate::maps::TemperatureLevel::temperature_at(m, hit),)*
                }
            }
        }
    };
    // The built maps whose texels are spectra, of any kind.
    (@spectrum $($sv:ident($sb:ty),)*) => {
        /// A built map whose texels are spectra, of any kind.
        #[derive(Debug, Clone)]
        pub enum SpectrumLevelMap {
            $($sv($sb),)*
        }

        $(impl From<$sb> for SpectrumLevelMap {
            fn from(map: $sb) -> Self {
                SpectrumLevelMap::$sv(map)
            }
        })*

        impl $crate::maps::SpectrumLevel for SpectrumLevelMap {
            fn name(&self) -> &str {
                match self {
                    $(SpectrumLevelMap::$sv(m) => $crate::maps::SpectrumLevel::name(m),)*
                }
            }
            fn label(&self) -> &'static str {
                match self {
                    $(SpectrumLevelMap::$sv(m) => $crate::maps::SpectrumLevel::label(m),)*
                }
            }
            fn projector(&self) -> &$crate::project::Projector {
                match self {
                    $(SpectrumLevelMap::$sv(m) => $crate::maps::SpectrumLevel::projector(m),)*
                }
            }
            fn quantity(&self) -> $crate::maps::SpectrumQuantity {
                match self {
                    $(SpectrumLevelMap::$sv(m) => $crate::maps::SpectrumLevel::quantity(m),)*
                }
            }
            #[inline]
            fn texels_at(&self, hit: &$crate::trace::Hit) -> Option<$crate::maps::TexelWeights> {
                match self {
                    $(SpectrumLevelMap::$sv(m) => $crate::maps::SpectrumLevel::texels_at(m, hit),)*
                }
            }
            fn max_texels(&self) -> usize {
                match self {
                    $(SpectrumLevelMap::$sv(m) => $crate::maps::SpectrumLevel::max_texels(m),)*
                }
            }
            fn wavelengths(&self) -> &$crate::spectral::Wavelengths {
                match self {
                    $(SpectrumLevelMap::$sv(m) => $crate::maps::SpectrumLevel::wavelengths(m),)*
                }
            }
            fn resample(&mut self, centres: &$crate::spectral::Wavelengths, bands: &[Vec<(usize, f64)>]) {
                match self {
                    $(SpectrumLevelMap::$sv(m) => $crate::maps::SpectrumLevel::resample(m, centres, bands),)*
                }
            }
            #[inline]
            fn spectrum(&self, texel: u32) -> &[f32] {
                match self {
                    $(SpectrumLevelMap::$sv(m) => $crate::maps::SpectrumLevel::spectrum(m, texel),)*
                }
            }
        }
    };
}
pub(super) use map_kinds;

/// The kinds for a message: `"material", "texture", "mixture" or "curve"`.
pub fn map_kinds_message() -> String {
    or_list(MAP_KINDS)
}

/// `["a", "b", "c"]` → `"a", "b" or "c"`.
fn or_list(words: &[&str]) -> String {
    let quoted: Vec<String> = words.iter().map(|k| format!("\"{k}\"")).collect();
    match quoted.split_last() {
        Some((last, [])) => last.clone(),
        Some((last, rest)) => format!("{} or {last}", rest.join(", ")),
        None => String::new(),
    }
}

impl MapConfig {
    /// Whether the map is UV-projected (so the geometry it lands on needs texture coordinates).
    pub fn needs_uvs(&self) -> bool {
        self.projector().needs_uvs()
    }
    /// The image files the map reads ([`MapKind::images`](super::MapKind::images)).
    pub fn images(&self) -> Vec<&Path> {
        self.kind().images()
    }
    /// The projector configuration.
    pub fn projector(&self) -> &ProjectorConfig {
        self.kind().projector()
    }
    /// The configured name, if any.
    pub fn name(&self) -> Option<&str> {
        self.kind().name()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_kinds_message_lists_every_kind() {
        assert_eq!(or_list(&["a"]), "\"a\"");
        assert_eq!(
            or_list(&["material", "texture", "mixture", "curve"]),
            "\"material\", \"texture\", \"mixture\" or \"curve\""
        );
        assert_eq!(map_kinds_message(), or_list(MAP_KINDS));
    }

    /// The fuzzers' scene dictionary and the map documentation know every kind of
    /// [`MAP_KINDS`], so a new kind cannot be left out of them.
    #[test]
    fn the_fuzz_dictionary_and_the_docs_hold_every_kind() {
        let root = env!("CARGO_MANIFEST_DIR");
        let dict = std::fs::read_to_string(format!("{root}/fuzz/scene_toml.dict")).unwrap();
        let docs = std::fs::read_to_string(format!("{root}/docs/maps.md")).unwrap();
        for kind in MAP_KINDS {
            let entry = format!("\"\\\"{kind}\\\"\"");
            assert!(
                dict.lines().any(|l| l == entry),
                "{entry} not in the dictionary"
            );
            let heading = format!("(`type = \"{kind}\"`)");
            assert!(
                docs.contains(&heading),
                "docs/maps.md has no {heading} section"
            );
        }
    }
}
