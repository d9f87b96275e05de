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
mod reflectance;
mod shaded;
mod shadow;

pub use abundance::{ABUNDANCE, NONE_BAND};
pub use curve_index::CURVE_INDEX;
pub use mask::MASK;
pub use material::{LEGEND, MATERIAL_PNG};
pub use object_id::{OBJECT_ID, OBJECTS, ObjectEntry};
pub use preview::PREVIEW;
pub use reflectance::REFLECTANCE;
pub use shaded::SHADED;
pub use shadow::SHADOW;

#[cfg(doc)]
use super::product::Product;
use super::product::{Commit, ProductKind};

/// The render's products, in the order their files are listed and committed within a phase.
pub const PRODUCTS: &[ProductKind] = &[
    reflectance::KIND,
    shaded::KIND,
    curve_index::KIND,
    mask::KIND,
    material::KIND,
    preview::KIND,
    abundance::KIND,
    object_id::KIND,
    shadow::KIND,
];

/// `report.json`, written last by the renderer: its presence says the folder holds a render's
/// complete set.
pub const REPORT: &str = "report.json";

/// Every file a render may write, in the order a finished render renames them onto their final
/// names: the data files, then their headers (a header never points at missing data), the
/// pictures and legend (`report.json`, last, is not in the list).
pub fn all_outputs() -> Vec<&'static str> {
    let mut files: Vec<_> = PRODUCTS.iter().flat_map(|p| p.files).collect();
    files.sort_by_key(|f| f.commit); // stable: product order within a phase
    files.into_iter().map(|f| f.name).collect()
}

/// The ENVI data files of the products (what `mottle mosaic` assembles), in commit order.
pub fn envi_data_files() -> Vec<&'static str> {
    PRODUCTS
        .iter()
        .flat_map(|p| p.files)
        .filter(|f| f.commit == Commit::Data)
        .map(|f| f.name)
        .collect()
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
                "shaded.bil",
                "curve-index.img",
                "mask.img",
                "abundance.bil",
                "object-id.img",
                "shadow.img",
                "reflectance.hdr",
                "shaded.hdr",
                "curve-index.hdr",
                "mask.hdr",
                "abundance.hdr",
                "object-id.hdr",
                "shadow.hdr",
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
                "shaded.bil",
                "curve-index.img",
                "mask.img",
                "abundance.bil",
                "object-id.img",
                "shadow.img"
            ]
        );
        let mut names: Vec<&str> = PRODUCTS.iter().map(|p| p.name).collect();
        names.sort_unstable();
        names.dedup();
        assert_eq!(names.len(), PRODUCTS.len(), "product names are unique");
        assert!(!all_outputs().contains(&REPORT));
    }
}
