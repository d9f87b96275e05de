//! The JSON API the page uses (and scripts may):
//!
//! - `GET /api/info` — image size, the primary cube's bands and wavelengths (µm), every product
//!   with its kind, bands and names, the material legend, the files present and what was skipped;
//! - `GET /api/pixel?col=C&row=R` — the pixel's values: `wavelength` (µm, the primary cube's),
//!   one array per spectrum product under its name (`reflectance`, `shaded`, …), one value per
//!   single-band label product (`curve-index`, `mask`), `{"bands": [...], "values": [...]}` per
//!   multi-band label product (abundances), and `material` `{value, name}`;
//! - `GET /api/band/K.png?product=NAME&stretch=S` — band K (0-based) of a product as a grey PNG
//!   (see [`super::stretch`]); the limits used are in the `X-Stretch-Limits` header.
//!
//! Values are the cube's samples exactly (f32 widened to f64 prints as the shortest decimal that
//! reads back to the same f64), the `data ignore value` included: the header's value is in
//! `/api/info` for a client to mask.

use serde_json::{Map, Value, json};

use super::folder::{MATERIAL_PNG, MATERIALS_JSON, PREVIEW, ProductKind, REPORT_JSON, SceneFolder};
use super::stretch::{BandPng, Stretch, band_png};
use crate::error::Error;
use crate::io::envi::DataType;

/// A request the API refuses: the HTTP status and a message for the client.
#[derive(Debug, Clone, PartialEq)]
pub struct ApiError {
    pub status: u16,
    pub message: String,
}

impl ApiError {
    pub fn bad_request(message: impl Into<String>) -> Self {
        ApiError {
            status: 400,
            message: message.into(),
        }
    }
    pub fn not_found(message: impl Into<String>) -> Self {
        ApiError {
            status: 404,
            message: message.into(),
        }
    }
}

impl From<Error> for ApiError {
    fn from(e: Error) -> Self {
        ApiError::bad_request(e.to_string())
    }
}

/// Parsed `key=value` pairs of a query string (percent-decoded).
pub struct Query(Vec<(String, String)>);

impl Query {
    pub fn parse(query: &str) -> std::result::Result<Query, ApiError> {
        let mut pairs = Vec::new();
        for part in query.split('&').filter(|p| !p.is_empty()) {
            let (k, v) = part.split_once('=').unwrap_or((part, ""));
            let decode = |s: &str| {
                super::routes::percent_decode(&s.replace('+', " "))
                    .ok_or_else(|| ApiError::bad_request(format!("query '{part}': bad % escape")))
            };
            pairs.push((decode(k)?, decode(v)?));
        }
        Ok(Query(pairs))
    }

    pub fn get(&self, key: &str) -> Option<&str> {
        self.0
            .iter()
            .find(|(k, _)| k == key)
            .map(|(_, v)| v.as_str())
    }

    /// A required non-negative integer below `limit`.
    fn index(&self, key: &str, limit: usize, what: &str) -> std::result::Result<usize, ApiError> {
        let v = self
            .get(key)
            .ok_or_else(|| ApiError::bad_request(format!("missing '{key}': expected {what}")))?;
        let i = v.parse::<usize>().map_err(|_| {
            ApiError::bad_request(format!("'{key}={v}': expected a whole number, {what}"))
        })?;
        if i >= limit {
            return Err(ApiError::bad_request(format!(
                "'{key}={v}' is out of range: expected {what}"
            )));
        }
        Ok(i)
    }
}

/// `GET /api/info`.
pub fn info(folder: &SceneFolder) -> Value {
    let products: Vec<Value> = folder
        .products()
        .iter()
        .map(|p| {
            let h = p.cube.header();
            json!({
                "name": p.name,
                "kind": p.kind,
                "file": p.cube.header_path().file_name().map(|n| n.to_string_lossy()),
                "bands": h.bands,
                "band_names": p.band_names(),
                "wavelength": p.cube.wavelengths_um(),
                "data_type": h.data_type.code(),
                "interleave": h.interleave.name(),
                "data_ignore_value": h.data_ignore_value,
                "description": h.description,
            })
        })
        .collect();
    let primary = folder.primary();
    let files: Map<String, Value> = [PREVIEW, MATERIAL_PNG, MATERIALS_JSON, REPORT_JSON]
        .iter()
        .map(|f| (f.to_string(), Value::Bool(folder.has_file(f))))
        .collect();
    json!({
        "folder": folder.root().file_name().map(|n| n.to_string_lossy()),
        "width": folder.width(),
        "height": folder.height(),
        "primary": primary.map(|p| p.name.clone()),
        "bands": primary.map_or(0, |p| p.cube.bands()),
        "wavelength": primary.and_then(|p| p.cube.wavelengths_um()),
        "products": products,
        "materials": folder.material().map(|m| &m.legend),
        "files": files,
        "skipped": folder.skipped(),
    })
}

/// `GET /api/pixel?col=C&row=R`.
pub fn pixel(folder: &SceneFolder, q: &Query) -> std::result::Result<Value, ApiError> {
    let (w, h) = (folder.width(), folder.height());
    let col = q.index("col", w, &format!("a column 0–{}", w.saturating_sub(1)))?;
    let row = q.index("row", h, &format!("a row 0–{}", h.saturating_sub(1)))?;
    let mut out = Map::new();
    out.insert("col".into(), json!(col));
    out.insert("row".into(), json!(row));
    out.insert(
        "wavelength".into(),
        json!(folder.primary().and_then(|p| p.cube.wavelengths_um())),
    );
    for p in folder.products() {
        let values = p.cube.spectrum(col, row).expect("col, row checked above");
        let integer = !matches!(p.cube.header().data_type, DataType::F32 | DataType::F64);
        // Integer types print as integers (`14`, not `14.0`); every value is exact either way.
        let number = |v: f64| if integer { json!(v as i64) } else { json!(v) };
        let numbers = || Value::Array(values.iter().map(|&v| number(v)).collect());
        let v = match (p.kind, values.len()) {
            (ProductKind::Spectrum, _) => numbers(),
            (ProductKind::Label, 1) => number(values[0]),
            (ProductKind::Label, _) => json!({"bands": p.band_names(), "values": numbers()}),
        };
        out.insert(p.name.clone(), v);
    }
    if let Some(m) = folder.material() {
        let (value, name) = m.at(w, col, row);
        out.insert("material".into(), json!({"value": value, "name": name}));
    }
    Ok(Value::Object(out))
}

/// `GET /api/band/K.png` with `K` the text before `.png`.
pub fn band(folder: &SceneFolder, k: &str, q: &Query) -> std::result::Result<BandPng, ApiError> {
    let product = match q.get("product") {
        Some(name) => folder.product(name).ok_or_else(|| {
            let names: Vec<&str> = folder.products().iter().map(|p| p.name.as_str()).collect();
            ApiError::bad_request(format!(
                "'product={name}': no such cube here (expected one of: {})",
                names.join(", ")
            ))
        })?,
        None => folder
            .primary()
            .ok_or_else(|| ApiError::not_found("this folder has no ENVI cube"))?,
    };
    let bands = product.cube.bands();
    let band = k
        .parse::<usize>()
        .ok()
        .filter(|&b| b < bands)
        .ok_or_else(|| {
            ApiError::bad_request(format!(
                "band '{k}': expected a whole number 0–{} ({} has {bands} bands)",
                bands - 1,
                product.name
            ))
        })?;
    let stretch = match q.get("stretch") {
        Some(s) => Stretch::parse(s)?,
        None => Stretch::default(),
    };
    let values = product.cube.band_image(band).expect("band checked above");
    let ignore = product.cube.header().data_ignore_value;
    Ok(band_png(
        &values,
        product.cube.width(),
        product.cube.height(),
        stretch,
        ignore,
    )?)
}
