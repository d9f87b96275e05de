//! The top-of-atmosphere solar spectral irradiance at 1 AU: the bundled ASTM E-490 or ASTM G173
//! table, or a user's file (docs/radiometry.md, "The Sun").

use std::path::{Path, PathBuf};

use super::table::{Tabulated, check_value, grid_of, numeric_rows};
use crate::error::Result;

/// ASTM E-490-00 air-mass-zero spectrum (µm, W m⁻² µm⁻¹), `data/solar/e490_00a.dat`.
const E490: &str = include_str!("../../../data/solar/e490_00a.dat");
/// ASTM G173-03 (nm; extraterrestrial, global, direct W m⁻² nm⁻¹), `data/solar/ASTMG173.csv`.
const G173: &str = include_str!("../../../data/solar/ASTMG173.csv");

/// Where the solar spectrum comes from (`[radiometry] solar`).
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum SolarSource {
    /// `"e490"` (the default): ASTM E-490-00, 0.1195–1000 µm.
    E490,
    /// `"g173"`: the extraterrestrial column of ASTM G173-03, 0.28–4.0 µm.
    G173,
    /// A file: wavelength (µm), irradiance at 1 AU (W m⁻² µm⁻¹).
    File(PathBuf),
}

impl SolarSource {
    /// `e490`, `g173`, or the file's path: how messages and headers name it.
    pub fn describe(&self) -> String {
        match self {
            SolarSource::E490 => "ASTM E-490-00 (data/solar/e490_00a.dat)".to_string(),
            SolarSource::G173 => {
                "ASTM G173-03 extraterrestrial (data/solar/ASTMG173.csv)".to_string()
            }
            SolarSource::File(p) => p.display().to_string(),
        }
    }

    /// The spectrum at 1 AU, in W m⁻² µm⁻¹ on its own grid (µm). A user file is read as
    /// `wavelength_um, irradiance` rows (commas or blanks between them; header and `#` lines
    /// skipped); a negative or non-finite irradiance is an error naming its line.
    pub fn read(&self) -> Result<Tabulated> {
        match self {
            SolarSource::E490 => parse(Path::new("data/solar/e490_00a.dat"), E490, 1, 1.0, 1.0),
            // nm → µm, and W m⁻² nm⁻¹ → W m⁻² µm⁻¹.
            SolarSource::G173 => parse(Path::new("data/solar/ASTMG173.csv"), G173, 1, 1e-3, 1e3),
            SolarSource::File(p) => {
                let text = crate::io::text::read_text(p)?;
                parse(p, &text, 1, 1.0, 1.0)
            }
        }
    }
}

/// Column 0 × `to_um` as the grid, column `column` × `scale` as the irradiance.
fn parse(path: &Path, text: &str, column: usize, to_um: f64, scale: f64) -> Result<Tabulated> {
    let rows = numeric_rows(path, text, column + 1)?;
    let grid = grid_of(path, &rows, to_um)?;
    let values = rows
        .iter()
        .map(|r| check_value(path, r, column, "irradiance", None).map(|v| v * scale))
        .collect::<Result<_>>()?;
    Ok(Tabulated { grid, values })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bundled_tables_read_with_their_units() {
        let e = SolarSource::E490.read().unwrap();
        assert_eq!(e.grid.len(), 1697); // 2434 lines, 736 of them blank
        assert_eq!((e.grid.first(), e.grid.last()), (0.1195, 1000.0));
        let g = SolarSource::G173.read().unwrap();
        assert_eq!(g.grid.len(), 2002);
        assert!((g.grid.first() - 0.28).abs() < 1e-12);
        // G173's first row: 280 nm, 0.082 W m⁻² nm⁻¹.
        assert!((g.values[0] - 82.0).abs() < 1e-9);
        // Both integrate to the solar constant, ≈ 1366 W m⁻² (E-490: 1366.1; G173's
        // extraterrestrial column over 0.28–4 µm: 1348, the rest lies outside it).
        let total = |t: &Tabulated| {
            let g = t.grid.as_slice();
            (1..g.len())
                .map(|i| 0.5 * (t.values[i] + t.values[i - 1]) * (g[i] - g[i - 1]))
                .sum::<f64>()
        };
        assert!((total(&e) - 1366.1).abs() < 1.0, "{}", total(&e));
        assert!((total(&g) - 1348.0).abs() < 2.0, "{}", total(&g));
    }
}
