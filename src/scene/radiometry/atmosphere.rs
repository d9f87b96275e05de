//! `[radiometry] atmosphere`: `"none"` (the top of the atmosphere) or a table of what a
//! radiative-transfer run gives (docs/radiometry.md, "The atmosphere table").

use std::path::Path;

use super::table::{Tabulated, check_value, grid_of, numeric_rows};
use crate::error::{Error, Result};

/// The atmosphere between the Sun, the ground and the sensor, as spectra on the table's grid.
#[derive(Debug, Clone, PartialEq)]
pub struct Atmosphere {
    /// τ_s: transmittance of the Sun–ground path (0–1).
    pub sun_transmittance: Tabulated,
    /// τ_v: transmittance of the ground–sensor path (0–1).
    pub view_transmittance: Tabulated,
    /// L_path: path radiance at the sensor, W m⁻² sr⁻¹ µm⁻¹.
    pub path_radiance: Tabulated,
    /// E_sky: diffuse sky irradiance on a horizontal ground, W m⁻² µm⁻¹.
    pub sky_irradiance: Tabulated,
    /// L_down: downwelling thermal radiance (isotropic), W m⁻² sr⁻¹ µm⁻¹; zero when the table
    /// has no sixth column.
    pub downwelling: Tabulated,
}

/// Column names, in order, for messages.
const COLUMNS: [&str; 6] = [
    "wavelength",
    "sun-path transmittance",
    "view-path transmittance",
    "path radiance",
    "sky irradiance",
    "downwelling radiance",
];

impl Atmosphere {
    /// Read the table at `path`: rows of `wavelength_um, tau_sun, tau_view, path_radiance,
    /// sky_irradiance[, downwelling]` (commas or blanks; a header line and `#` lines skipped),
    /// every row with the same number of columns (5 or 6). Transmittances lie in 0–1,
    /// radiances and irradiances are finite and ≥ 0; an error names the line and column.
    pub fn read(path: &Path) -> Result<Atmosphere> {
        let text = crate::io::text::read_text(path)?;
        let rows = numeric_rows(path, &text, 5)?;
        let n = rows[0].values.len();
        if n > 6 {
            return Err(Error::parse(
                path,
                Some(rows[0].line),
                format!("{n} columns: expected 5 or 6 ({})", COLUMNS.join(", ")),
            ));
        }
        if let Some(r) = rows.iter().find(|r| r.values.len() != n) {
            return Err(Error::parse(
                path,
                Some(r.line),
                format!(
                    "{} columns, but the first row has {n}: every row needs the same columns",
                    r.values.len()
                ),
            ));
        }
        let grid = grid_of(path, &rows, 1.0)?;
        let column = |k: usize, max: Option<f64>| -> Result<Tabulated> {
            let values = if k < n {
                rows.iter()
                    .map(|r| check_value(path, r, k, COLUMNS[k], max))
                    .collect::<Result<_>>()?
            } else {
                vec![0.0; rows.len()]
            };
            Ok(Tabulated {
                grid: grid.clone(),
                values,
            })
        };
        Ok(Atmosphere {
            sun_transmittance: column(1, Some(1.0))?,
            view_transmittance: column(2, Some(1.0))?,
            path_radiance: column(3, None)?,
            sky_irradiance: column(4, None)?,
            downwelling: column(5, None)?,
        })
    }
}
