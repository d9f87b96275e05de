//! `FamilyPlot`: a family (synthetic, or measured) against the measured curves it came from — the
//! measured curves, the family's mean with a ±2σ envelope (σ per band, 1/(N−1)) and a few of its curves,
//! against wavelength (µm) with labelled axes and a legend.

use std::io::BufRead;
use std::path::Path;

use plotters::prelude::*;

use super::font;
use crate::error::{Error, Result};
use crate::io::atomic::AtomicFile;
use crate::io::curves::CurveFormat;
use crate::io::envi::header_path_for;
use crate::spectral::CurveFamily;
use crate::stats::moments::{band_std, mean_vector};

const ENVELOPE: RGBColor = RGBColor(120, 160, 230);
const MEAN: RGBColor = RGBColor(20, 60, 170);
const MEASURED: RGBColor = RGBColor(40, 40, 40);
/// Colours of the individual synthetic curves (colour-blind-friendly "Okabe–Ito" hues).
const SAMPLES: [RGBColor; 6] = [
    RGBColor(230, 159, 0),
    RGBColor(0, 158, 115),
    RGBColor(204, 121, 167),
    RGBColor(213, 94, 0),
    RGBColor(86, 180, 233),
    RGBColor(240, 228, 66),
];

/// Where the plotted family's curves come from: what its legend entries call them.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FamilyKind {
    /// Drawn by an expansion (`mottle expand`): "synthetic mean", "5 of the 200 synthetic curves".
    Synthetic,
    /// Measured spectra: "measured mean", "5 of the 39 measured curves".
    Measured,
}

impl FamilyKind {
    /// The kind of the family in `path`: synthetic when the provenance `mottle expand` writes
    /// with a family is there (the first `#` comment lines of a CSV, the description of an
    /// .sli's header, the `.provenance.txt` sidecar of an .ems), measured otherwise.
    pub fn of_file(path: &Path) -> FamilyKind {
        const MARK: &str = "mottle expand ";
        let read = |p: &Path| std::fs::read_to_string(p).unwrap_or_default();
        let synthetic = match CurveFormat::from_path(path) {
            Ok(CurveFormat::Csv) => std::fs::File::open(path).is_ok_and(|f| {
                std::io::BufReader::new(f)
                    .lines()
                    .map_while(|l| l.ok())
                    .take_while(|l| l.trim_start().starts_with('#'))
                    .any(|l| l.contains(MARK))
            }),
            Ok(CurveFormat::Sli) => read(&header_path_for(path)).contains(MARK),
            Ok(CurveFormat::Ems) => {
                let mut sidecar = path.as_os_str().to_owned();
                sidecar.push(".provenance.txt");
                read(Path::new(&sidecar)).contains(MARK)
            }
            _ => false,
        };
        if synthetic {
            FamilyKind::Synthetic
        } else {
            FamilyKind::Measured
        }
    }

    fn word(self) -> &'static str {
        match self {
            FamilyKind::Synthetic => "synthetic",
            FamilyKind::Measured => "measured",
        }
    }
}

/// What to draw and how large.
#[derive(Debug, Clone)]
pub struct FamilyPlot<'a> {
    /// The family: its mean, ±2σ envelope and `samples` of its curves are drawn.
    pub family: &'a CurveFamily,
    /// What the legend calls the family's curves (synthetic by default).
    pub kind: FamilyKind,
    /// Measured curves, each drawn as a thin dark line on its own grid.
    pub measured: Option<&'a CurveFamily>,
    /// How many of the family's curves to draw individually (evenly spaced indices).
    pub samples: usize,
    /// Caption above the chart.
    pub title: String,
    /// Width and height in pixels.
    pub size: (u32, u32),
}

impl<'a> FamilyPlot<'a> {
    /// Defaults: 5 sample curves, 1200×700 pixels, a caption naming N and B.
    pub fn new(family: &'a CurveFamily) -> Self {
        FamilyPlot {
            family,
            kind: FamilyKind::Synthetic,
            measured: None,
            samples: 5,
            title: format!("{} curves × {} bands", family.n_curves(), family.n_bands()),
            size: (1200, 700),
        }
    }

    /// The legend's entries, top to bottom: the envelope, the `--against` curves (if any), the
    /// drawn curves of the family and its mean.
    pub fn legend_labels(&self) -> Vec<String> {
        let word = self.kind.word();
        let mut labels = vec![format!("{word} mean ± 2σ")];
        if let Some(m) = self.measured {
            labels.push(format!("measured ({} curves)", m.n_curves()));
        }
        let n = sample_indices(self.family.n_curves(), self.samples).len();
        if n > 0 {
            labels.push(format!(
                "{n} of the {} {word} curves",
                self.family.n_curves()
            ));
        }
        labels.push(format!("{word} mean"));
        labels
    }

    /// Draw into an RGB buffer (3 bytes a pixel, row after row).
    pub fn render_rgb(&self) -> Result<Vec<u8>> {
        let (w, h) = self.size;
        if !(200..=10_000).contains(&w) || !(150..=10_000).contains(&h) {
            return Err(Error::usage(format!(
                "plot size {w}×{h}: expected a width of 200–10000 and a height of 150–10000 pixels"
            )));
        }
        font::ensure_registered()?;
        let mut buf = vec![255u8; w as usize * h as usize * 3];
        self.draw(&mut buf)
            .map_err(|e| Error::invalid(format!("drawing the plot failed: {e}")))?;
        Ok(buf)
    }

    /// Draw and encode as an 8-bit RGB PNG.
    pub fn render_png(&self) -> Result<Vec<u8>> {
        let rgb = self.render_rgb()?;
        let mut out = Vec::new();
        {
            let mut enc = png::Encoder::new(&mut out, self.size.0, self.size.1);
            enc.set_color(png::ColorType::Rgb);
            enc.set_depth(png::BitDepth::Eight);
            let mut wr = enc
                .write_header()
                .map_err(|e| Error::invalid(format!("PNG encoding failed: {e}")))?;
            wr.write_image_data(&rgb)
                .map_err(|e| Error::invalid(format!("PNG encoding failed: {e}")))?;
        }
        Ok(out)
    }

    /// Render and write the PNG atomically (no file is left if anything fails).
    pub fn write_png(&self, path: impl AsRef<Path>) -> Result<()> {
        let path = path.as_ref();
        let bytes = self.render_png()?;
        let mut f = AtomicFile::create(path)?;
        f.write_all(&bytes)?;
        f.commit()
    }

    fn draw(&self, buf: &mut [u8]) -> std::result::Result<(), Box<dyn std::error::Error + 'a>> {
        let fam = self.family;
        let labels = self.legend_labels();
        let wl = fam.wavelengths().as_slice();
        let mean = mean_vector(fam);
        let sd = band_std(fam, &mean);
        let upper: Vec<f64> = mean.iter().zip(&sd).map(|(m, s)| m + 2.0 * s).collect();
        let lower: Vec<f64> = mean.iter().zip(&sd).map(|(m, s)| m - 2.0 * s).collect();
        let picks = sample_indices(fam.n_curves(), self.samples);

        // Axis ranges cover everything drawn; reflectance axes start at 0 unless values go below.
        let mut x0 = wl[0];
        let mut x1 = wl[wl.len() - 1];
        let mut lo = lower.iter().cloned().fold(0.0, f64::min);
        let mut hi = upper.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
        for &i in &picks {
            for &v in fam.curve(i) {
                lo = lo.min(v);
                hi = hi.max(v);
            }
        }
        if let Some(m) = self.measured {
            let mw = m.wavelengths();
            x0 = x0.min(mw.first());
            x1 = x1.max(mw.last());
            for &v in m.values() {
                lo = lo.min(v);
                hi = hi.max(v);
            }
        }
        if x1 <= x0 {
            x1 = x0 + 0.01;
        }
        if hi <= lo {
            hi = lo + 0.01;
        }
        let pad = 0.04 * (hi - lo);
        let (lo, hi) = (if lo < 0.0 { lo - pad } else { 0.0 }, hi + pad);

        let root = BitMapBackend::with_buffer(buf, self.size).into_drawing_area();
        root.fill(&WHITE)?;
        let mut chart = ChartBuilder::on(&root)
            .caption(&self.title, ("sans-serif", 24))
            .margin(16)
            .x_label_area_size(52)
            .y_label_area_size(72)
            .build_cartesian_2d(x0..x1, lo..hi)?;
        chart
            .configure_mesh()
            .x_desc("Wavelength (µm)")
            .y_desc("Reflectance")
            .axis_desc_style(("sans-serif", 20))
            .label_style(("sans-serif", 15))
            .light_line_style(WHITE.mix(0.0))
            .draw()?;

        let mut outline: Vec<(f64, f64)> = wl.iter().copied().zip(upper.iter().copied()).collect();
        outline.extend(wl.iter().copied().zip(lower.iter().copied()).rev());
        chart
            .draw_series(std::iter::once(Polygon::new(
                outline,
                ENVELOPE.mix(0.35).filled(),
            )))?
            .label(&labels[0])
            .legend(|(x, y)| {
                Rectangle::new([(x, y - 6), (x + 20, y + 6)], ENVELOPE.mix(0.35).filled())
            });

        if let Some(m) = self.measured {
            let mw = m.wavelengths().as_slice();
            for i in 0..m.n_curves() {
                let s = chart.draw_series(LineSeries::new(
                    mw.iter().copied().zip(m.curve(i).iter().copied()),
                    MEASURED.mix(0.8).stroke_width(1),
                ))?;
                if i == 0 {
                    s.label(&labels[1]).legend(|(x, y)| {
                        PathElement::new([(x, y), (x + 20, y)], MEASURED.stroke_width(1))
                    });
                }
            }
        }
        for (k, &i) in picks.iter().enumerate() {
            let colour = SAMPLES[k % SAMPLES.len()];
            let s = chart.draw_series(LineSeries::new(
                wl.iter().copied().zip(fam.curve(i).iter().copied()),
                colour.stroke_width(1),
            ))?;
            if k == 0 {
                s.label(&labels[labels.len() - 2]).legend(move |(x, y)| {
                    PathElement::new([(x, y), (x + 20, y)], colour.stroke_width(2))
                });
            }
        }
        chart
            .draw_series(LineSeries::new(
                wl.iter().copied().zip(mean.iter().copied()),
                MEAN.stroke_width(3),
            ))?
            .label(&labels[labels.len() - 1])
            .legend(|(x, y)| PathElement::new([(x, y), (x + 20, y)], MEAN.stroke_width(3)));

        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperRight)
            .label_font(("sans-serif", 16))
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK.mix(0.5))
            .draw()?;
        root.present()?;
        Ok(())
    }
}

/// `k` evenly spaced indices of `n` curves (all of them if k ≥ n).
fn sample_indices(n: usize, k: usize) -> Vec<usize> {
    let k = k.min(n);
    (0..k).map(|j| j * n / k).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sample_indices_are_spread_and_distinct() {
        assert_eq!(sample_indices(10, 5), vec![0, 2, 4, 6, 8]);
        assert_eq!(sample_indices(3, 5), vec![0, 1, 2]);
        assert!(sample_indices(4, 0).is_empty());
    }
}
