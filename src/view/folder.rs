//! What the viewer shows of a folder: every ENVI cube in it (any `*.hdr`, so products other tools
//! add appear without code changes), the material map with its legend, the preview and the
//! report.
//!
//! The products are sorted into two kinds by their headers alone:
//! - a **spectrum** product has `wavelength` and more than one band (reflectance, shaded,
//!   radiance, a `mottle select` cube): plotted against wavelength;
//! - a **label** product is anything else (curve index, mask, abundance truth with one band a
//!   material): shown as values, and as an overlay.
//!
//! The *primary* cube sets the image size: `reflectance` if present, else the first spectrum
//! product by name, else the first product. A cube of another size, or a header that does not
//! open, is listed with the reason it is not shown.

use std::path::{Path, PathBuf};

use serde::Serialize;

use super::cube::MappedCube;
use crate::error::{Error, Result};

/// A product's kind (see the module documentation).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum ProductKind {
    Spectrum,
    Label,
}

/// One cube of the folder.
pub struct Product {
    /// The header's file name without `.hdr` (`reflectance`, `curve-index`, …).
    pub name: String,
    pub kind: ProductKind,
    pub cube: MappedCube,
}

impl Product {
    /// Band names: the header's, else `band 1`, `band 2`, …
    pub fn band_names(&self) -> Vec<String> {
        match &self.cube.header().band_names {
            Some(n) => n.clone(),
            None => (1..=self.cube.bands())
                .map(|i| format!("band {i}"))
                .collect(),
        }
    }
}

/// A file that was found but is not shown, with the reason.
#[derive(Debug, Clone, Serialize)]
pub struct Skipped {
    pub file: String,
    pub reason: String,
}

/// One entry of `materials.json`'s legend.
#[derive(Debug, Clone, Serialize, serde::Deserialize)]
pub struct LegendEntry {
    pub value: u32,
    pub name: String,
    pub colour: [u8; 3],
    #[serde(default)]
    pub pixels: u64,
}

#[derive(serde::Deserialize)]
struct MaterialsFile {
    materials: Vec<LegendEntry>,
}

/// The material map: one value per pixel (the palette index of `material.png`), and its legend.
pub struct MaterialMap {
    pub values: Vec<u8>,
    pub legend: Vec<LegendEntry>,
}

impl MaterialMap {
    /// The value at `(col, row)` and its name from the legend (if it has one).
    pub fn at(&self, width: usize, col: usize, row: usize) -> (u8, Option<&str>) {
        let v = self.values[row * width + col];
        let name = self
            .legend
            .iter()
            .find(|e| e.value == v as u32)
            .map(|e| e.name.as_str());
        (v, name)
    }
}

/// Everything the viewer serves from one folder.
pub struct SceneFolder {
    root: PathBuf,
    width: usize,
    height: usize,
    products: Vec<Product>,
    primary: Option<usize>,
    material: Option<MaterialMap>,
    skipped: Vec<Skipped>,
}

/// Files the page uses when they exist.
pub const PREVIEW: &str = "preview.png";
pub const MATERIAL_PNG: &str = "material.png";
pub const MATERIALS_JSON: &str = "materials.json";
pub const REPORT_JSON: &str = "report.json";

impl SceneFolder {
    /// Scan `dir` (not its subfolders): open every `*.hdr` as a cube, the material map if there
    /// is one. Fails only when `dir` is not a readable folder or holds nothing to show.
    pub fn open(dir: &Path) -> Result<SceneFolder> {
        let root = dir.canonicalize().map_err(|e| Error::io(dir, e))?;
        if !root.is_dir() {
            return Err(Error::usage(format!(
                "{}: not a folder (give the folder mottle render, demo or select wrote)",
                dir.display()
            )));
        }
        let mut headers: Vec<PathBuf> = std::fs::read_dir(&root)
            .map_err(|e| Error::io(&root, e))?
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| p.extension().is_some_and(|e| e.eq_ignore_ascii_case("hdr")))
            .collect();
        headers.sort();
        let mut skipped = Vec::new();
        let mut opened = Vec::new();
        for h in headers {
            let file = file_name(&h);
            // Only files inside the folder: a header symlinked from elsewhere is not served.
            if !inside(&root, &h) {
                skipped.push(Skipped {
                    file,
                    reason: "links outside the folder".into(),
                });
                continue;
            }
            match MappedCube::open(&h) {
                Ok(cube) if inside(&root, cube.data_path()) => {
                    let kind = if cube.wavelengths_um().is_some() && cube.bands() > 1 {
                        ProductKind::Spectrum
                    } else {
                        ProductKind::Label
                    };
                    let name = file.strip_suffix(".hdr").unwrap_or(&file).to_string();
                    let name = name.strip_suffix(".bil").unwrap_or(&name).to_string();
                    opened.push(Product { name, kind, cube });
                }
                Ok(_) => skipped.push(Skipped {
                    file,
                    reason: "its data file links outside the folder".into(),
                }),
                Err(e) => skipped.push(Skipped {
                    file,
                    reason: e.to_string(),
                }),
            }
        }
        let primary = opened
            .iter()
            .position(|p| p.name == "reflectance")
            .or_else(|| opened.iter().position(|p| p.kind == ProductKind::Spectrum))
            .or(if opened.is_empty() { None } else { Some(0) });
        let (width, height) = match primary {
            Some(i) => (opened[i].cube.width(), opened[i].cube.height()),
            None => png_size(&root.join(PREVIEW)).unwrap_or((0, 0)),
        };
        let mut products = Vec::new();
        let mut primary_index = None;
        for (i, p) in opened.into_iter().enumerate() {
            if (p.cube.width(), p.cube.height()) != (width, height) {
                skipped.push(Skipped {
                    file: file_name(p.cube.header_path()),
                    reason: format!(
                        "{}×{} pixels, but the folder's image is {width}×{height}",
                        p.cube.width(),
                        p.cube.height()
                    ),
                });
                continue;
            }
            if Some(i) == primary {
                primary_index = Some(products.len());
            }
            products.push(p);
        }
        let material = match load_material(&root, width, height) {
            Ok(m) => m,
            Err(e) => {
                skipped.push(Skipped {
                    file: MATERIAL_PNG.into(),
                    reason: e.to_string(),
                });
                None
            }
        };
        if products.is_empty() && material.is_none() && width == 0 {
            return Err(Error::invalid(format!(
                "{}: nothing to show: no ENVI cube (*.hdr), material.png or preview.png",
                root.display()
            )));
        }
        Ok(SceneFolder {
            root,
            width,
            height,
            products,
            primary: primary_index,
            material,
            skipped,
        })
    }

    /// The folder, canonical (symlinks resolved).
    pub fn root(&self) -> &Path {
        &self.root
    }
    pub fn width(&self) -> usize {
        self.width
    }
    pub fn height(&self) -> usize {
        self.height
    }
    pub fn products(&self) -> &[Product] {
        &self.products
    }
    pub fn primary(&self) -> Option<&Product> {
        self.primary.map(|i| &self.products[i])
    }
    pub fn product(&self, name: &str) -> Option<&Product> {
        self.products.iter().find(|p| p.name == name)
    }
    pub fn material(&self) -> Option<&MaterialMap> {
        self.material.as_ref()
    }
    pub fn skipped(&self) -> &[Skipped] {
        &self.skipped
    }
    /// Whether `name` (a file directly in the folder) exists.
    pub fn has_file(&self, name: &str) -> bool {
        self.root.join(name).is_file()
    }
}

/// Whether `path` resolves (symlinks followed) to a file inside `root` (canonical).
pub fn inside(root: &Path, path: &Path) -> bool {
    path.canonicalize().is_ok_and(|p| p.starts_with(root))
}

fn file_name(p: &Path) -> String {
    p.file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default()
}

/// Width and height of a PNG from its header.
fn png_size(path: &Path) -> Option<(usize, usize)> {
    let file = std::fs::File::open(path).ok()?;
    let reader = ::png::Decoder::new(std::io::BufReader::new(file))
        .read_info()
        .ok()?;
    let info = reader.info();
    Some((info.width as usize, info.height as usize))
}

/// `material.png` as values (palette indices, or gray levels of an 8-bit gray PNG) and the
/// legend of `materials.json` (empty without it). `None` when there is no `material.png`.
fn load_material(root: &Path, width: usize, height: usize) -> Result<Option<MaterialMap>> {
    let path = root.join(MATERIAL_PNG);
    if !path.is_file() || !inside(root, &path) {
        return Ok(None);
    }
    let file = std::fs::File::open(&path).map_err(|e| Error::io(&path, e))?;
    // No EXPAND: the palette index *is* the material value.
    let mut reader = ::png::Decoder::new(std::io::BufReader::new(file))
        .read_info()
        .map_err(|e| Error::parse(&path, None, format!("not a readable PNG: {e}")))?;
    let info = reader.info();
    let (w, h) = (info.width as usize, info.height as usize);
    let one_byte = info.bit_depth == ::png::BitDepth::Eight
        && matches!(
            info.color_type,
            ::png::ColorType::Indexed | ::png::ColorType::Grayscale
        );
    if !one_byte {
        return Err(Error::parse(
            &path,
            None,
            "expected an 8-bit palette or gray PNG (one material value a pixel)",
        ));
    }
    if (w, h) != (width, height) {
        return Err(Error::invalid(format!(
            "{}: {w}×{h} pixels, but the folder's image is {width}×{height}",
            path.display()
        )));
    }
    let mut values = vec![0u8; w * h];
    reader
        .next_frame(&mut values)
        .map_err(|e| Error::parse(&path, None, format!("not a readable PNG: {e}")))?;
    let json = root.join(MATERIALS_JSON);
    let legend = if json.is_file() && inside(root, &json) {
        let text = std::fs::read_to_string(&json).map_err(|e| Error::io(&json, e))?;
        serde_json::from_str::<MaterialsFile>(&text)
            .map_err(|e| Error::parse(&json, Some(e.line()), e.to_string()))?
            .materials
    } else {
        Vec::new()
    };
    Ok(Some(MaterialMap { values, legend }))
}
