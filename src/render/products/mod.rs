//! Every product a render writes, in one table. Adding a product (say an `abundance` truth
//! cube): a file here that declares its [`ProductKind`] and implements [`Product`], and one line
//! in [`PRODUCTS`]; the output folder's checks, the commit order, the mosaic's cubes and the
//! list in `--help` follow from the table (`docs/render.md`, "Adding an output product").

mod abundance;
mod curve_index;
mod envi_product;
mod mask;
mod material;
mod object_id;
mod preview;
mod radiance;
mod reflectance;
mod sensed;
mod shaded;
mod shadow;
mod temperature;

pub use abundance::{ABUNDANCE, NONE_BAND};
pub use curve_index::CURVE_INDEX;
pub use mask::MASK;
pub use material::{LEGEND, MATERIAL_PNG};
pub use object_id::{OBJECT_ID, OBJECTS, ObjectEntry};
pub use preview::PREVIEW;
pub use radiance::{RADIANCE, RADIANCE_IDEAL, RADIANCE_UNITS};
pub use reflectance::{REFLECTANCE, REFLECTANCE_IDEAL};
pub use sensed::DN_NODATA;
pub use shaded::{SHADED, SHADED_IDEAL};
pub use shadow::SHADOW;
pub use temperature::TEMPERATURE;

use std::path::Path;
use std::sync::LazyLock;

#[cfg(doc)]
use super::product::Product;
use super::product::{Commit, ProductKind};
use crate::error::{Error, Result};
use crate::io::cube_format::CubeFormat;
use crate::io::envi::Interleave;
use crate::scene::OutputSettings;

/// The render's products, in the order their files are listed and committed within a phase.
pub const PRODUCTS: &[ProductKind] = &[
    reflectance::KIND,
    shaded::KIND,
    radiance::KIND,
    curve_index::KIND,
    mask::KIND,
    material::KIND,
    preview::KIND,
    abundance::KIND,
    object_id::KIND,
    shadow::KIND,
    temperature::KIND,
];

/// `report.json`, written last by the renderer: its presence says the folder holds a render's
/// complete set.
pub const REPORT: &str = "report.json";

/// Every file a render may write, in the order a finished render renames them onto their final
/// names: the data files (each ENVI data file also under its other names: the interleaves of a
/// `.bil` cube and `.tif`), then their headers (a header never points at missing data), the
/// pictures and legend (`report.json`, last, is not in the list).
pub fn all_outputs() -> Vec<&'static str> {
    let mut files: Vec<_> = PRODUCTS.iter().flat_map(|p| p.files).collect();
    files.sort_by_key(|f| f.commit); // stable: product order within a phase
    files
        .into_iter()
        .flat_map(|f| match f.commit {
            Commit::Data => name_variants(f.name),
            _ => vec![f.name],
        })
        .collect()
}

/// The ENVI data files of the products (what `mottle mosaic` assembles), in commit order, each
/// under every interleave's name.
pub fn envi_data_files() -> Vec<&'static str> {
    PRODUCTS
        .iter()
        .flat_map(|p| p.files)
        .filter(|f| f.commit == Commit::Data)
        .flat_map(|f| name_variants(f.name))
        .filter(|n| !n.ends_with(".tif"))
        .collect()
}

/// The name of a product's data file, declared as `declared` (`reflectance.bil`, `mask.img`),
/// in `format`: `name.tif` for GeoTIFF and COG; for ENVI the declared name, with the extension
/// of `interleave` when it is a `.bil`/`.bsq`/`.bip` name.
pub fn data_file_name(
    declared: &'static str,
    format: CubeFormat,
    interleave: Interleave,
) -> &'static str {
    let variants = name_variants(declared);
    let stem = |ext: &str| {
        variants
            .iter()
            .copied()
            .find(|v| Path::new(v).extension().is_some_and(|e| e == ext))
    };
    let wanted = match format {
        CubeFormat::Envi if Interleave::parse(extension(declared)).is_some() => interleave.name(),
        CubeFormat::Envi => return declared,
        CubeFormat::GeoTiff | CubeFormat::Cog => "tif",
    };
    stem(wanted).unwrap_or(declared)
}

fn extension(name: &str) -> &str {
    Path::new(name)
        .extension()
        .and_then(|e| e.to_str())
        .unwrap_or("")
}

/// `declared` and its other names (see [`all_outputs`]), each made once for the process.
fn name_variants(declared: &'static str) -> Vec<&'static str> {
    static NAMES: LazyLock<Vec<(&'static str, Vec<&'static str>)>> = LazyLock::new(|| {
        PRODUCTS
            .iter()
            .flat_map(|p| p.files)
            .filter(|f| f.commit == Commit::Data)
            .map(|f| {
                let ext = extension(f.name);
                let stem = &f.name[..f.name.len() - ext.len()];
                let mut names = vec![f.name];
                if Interleave::parse(ext).is_some() {
                    for il in ["bil", "bsq", "bip"].into_iter().filter(|&e| e != ext) {
                        names.push(&*format!("{stem}{il}").leak());
                    }
                }
                names.push(&*format!("{stem}tif").leak());
                (f.name, names)
            })
            .collect()
    });
    NAMES
        .iter()
        .find(|(d, _)| *d == declared)
        .map_or_else(|| vec![declared], |(_, v)| v.clone())
}

/// The products `output` asks for, checked against the table: `None` = every product the scene
/// has. An unknown name is an error naming where the list came from and listing the known ones.
pub fn wanted_products(output: &OutputSettings) -> Result<Option<Vec<&'static str>>> {
    let Some(list) = &output.products else {
        return Ok(None);
    };
    let mut out = Vec::new();
    for name in list {
        let kind = PRODUCTS
            .iter()
            .find(|p| p.name == name.trim())
            .ok_or_else(|| {
                Error::usage(format!(
                    "{}: unknown product '{name}': expected some of {}",
                    output.products_origin,
                    product_names().join(", ")
                ))
            })?;
        if !out.contains(&kind.name) {
            out.push(kind.name);
        }
    }
    if out.is_empty() {
        return Err(Error::usage(format!(
            "{}: the list is empty: name at least one of {}",
            output.products_origin,
            product_names().join(", ")
        )));
    }
    Ok(Some(out))
}

/// The products' names, in the table's order.
pub fn product_names() -> Vec<&'static str> {
    PRODUCTS.iter().map(|p| p.name).collect()
}

/// One line per product: its files and what it holds (for `--help` and the docs).
pub fn products_help() -> String {
    let mut out = String::new();
    for p in PRODUCTS {
        let files: Vec<&str> = p.files.iter().map(|f| f.name).collect();
        out.push_str(&format!("{} ({}): {}\n", p.name, files.join(", "), p.help));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_table_gives_the_files_in_commit_order() {
        assert_eq!(
            all_outputs(),
            [
                "reflectance.bil",
                "reflectance.bsq",
                "reflectance.bip",
                "reflectance.tif",
                "reflectance-ideal.bil",
                "reflectance-ideal.bsq",
                "reflectance-ideal.bip",
                "reflectance-ideal.tif",
                "shaded.bil",
                "shaded.bsq",
                "shaded.bip",
                "shaded.tif",
                "shaded-ideal.bil",
                "shaded-ideal.bsq",
                "shaded-ideal.bip",
                "shaded-ideal.tif",
                "radiance.bil",
                "radiance.bsq",
                "radiance.bip",
                "radiance.tif",
                "radiance-ideal.bil",
                "radiance-ideal.bsq",
                "radiance-ideal.bip",
                "radiance-ideal.tif",
                "curve-index.img",
                "curve-index.tif",
                "mask.img",
                "mask.tif",
                "abundance.bil",
                "abundance.bsq",
                "abundance.bip",
                "abundance.tif",
                "object-id.img",
                "object-id.tif",
                "shadow.img",
                "shadow.tif",
                "temperature.img",
                "temperature.tif",
                "reflectance.hdr",
                "reflectance-ideal.hdr",
                "shaded.hdr",
                "shaded-ideal.hdr",
                "radiance.hdr",
                "radiance-ideal.hdr",
                "curve-index.hdr",
                "mask.hdr",
                "abundance.hdr",
                "object-id.hdr",
                "shadow.hdr",
                "temperature.hdr",
                "material.png",
                "materials.json",
                "preview.png",
                "objects.json",
            ]
        );
        assert_eq!(
            envi_data_files(),
            [
                "reflectance.bil",
                "reflectance.bsq",
                "reflectance.bip",
                "reflectance-ideal.bil",
                "reflectance-ideal.bsq",
                "reflectance-ideal.bip",
                "shaded.bil",
                "shaded.bsq",
                "shaded.bip",
                "shaded-ideal.bil",
                "shaded-ideal.bsq",
                "shaded-ideal.bip",
                "radiance.bil",
                "radiance.bsq",
                "radiance.bip",
                "radiance-ideal.bil",
                "radiance-ideal.bsq",
                "radiance-ideal.bip",
                "curve-index.img",
                "mask.img",
                "abundance.bil",
                "abundance.bsq",
                "abundance.bip",
                "object-id.img",
                "shadow.img",
                "temperature.img"
            ]
        );
        let (bsq, tif) = (Interleave::Bsq, CubeFormat::GeoTiff);
        assert_eq!(
            data_file_name("reflectance.bil", CubeFormat::Envi, bsq),
            "reflectance.bsq"
        );
        assert_eq!(
            data_file_name("mask.img", CubeFormat::Envi, bsq),
            "mask.img"
        );
        assert_eq!(data_file_name("mask.img", tif, bsq), "mask.tif");
        assert_eq!(
            data_file_name("shaded.bil", CubeFormat::Cog, bsq),
            "shaded.tif"
        );
        let mut names: Vec<&str> = PRODUCTS.iter().map(|p| p.name).collect();
        names.sort_unstable();
        names.dedup();
        assert_eq!(names.len(), PRODUCTS.len(), "product names are unique");
        assert!(!all_outputs().contains(&REPORT));
    }
}
