//! `mottle select`: choose one curve of a family for every pixel of a texture (docs/theory.md §3),
//! or at random per texel (docs/theory.md eq. 17), and write the hyperspectral cube, the index map
//! and the report.

use std::io::IsTerminal;
use std::path::PathBuf;

use clap::{ArgMatches, FromArgMatches};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};

use super::Global;
use mottle::io::curves::{ReadOptions, read_curves};
use mottle::io::envi::Interleave;
use mottle::io::raster::{BandSelection, read_raster};
use mottle::select::{SelectPlan, SelectionReport, TextureBand, TextureSelector, random_index_map};
use mottle::spectral::parse_wavelength;
use mottle::{Error, Result};

/// Choose one curve of a family for every pixel and write the hyperspectral cube.
///
/// Each pixel takes the curve whose bandpass mean, as a z-score over the family, is nearest the
/// pixel's z-score over the whole texture (docs/theory.md §3); ties go to the lowest curve index.
/// Several `--texture … --bandpass …` pairs (e.g. one visible, one near-infrared image of the same
/// size) choose by the least sum of squared z differences. Without a texture, `--random` picks a
/// curve uniformly per texel from a hash of (seed, material, texel) (docs/theory.md eq. 17).
///
/// The cube is ENVI float32 (`name.hdr` + `name.bil`, BIL unless asked), with wavelengths in µm
/// and band names; every pixel's spectrum is exactly its chosen curve.
///
/// Example: mottle select --family soil.csv --texture gravel.png --bandpass 0.6:0.7 -o soil.bil
/// --index-map soil_idx.png --json
#[derive(clap::Args, Debug)]
#[command(after_help = "Wavelengths are µm; a nm suffix is accepted: --bandpass 550nm:700nm.")]
pub struct RawArgs {
    /// The curve family (CSV, ENVI .sli, USGS splib07 ASCII or DIRSIG .ems).
    #[arg(long, value_name = "FAMILY")]
    pub family: PathBuf,

    /// Multiply the family's values by this factor (0.01 for percent files).
    #[arg(long, value_name = "FACTOR")]
    pub scale: Option<f64>,

    /// A texture image (PNG, JPEG, WebP, PGM, TIFF/GeoTIFF or ENVI; 8/16-bit integer or float);
    /// give one per texture band, each followed by its --bandpass.
    #[arg(long, value_name = "IMG")]
    pub texture: Vec<PathBuf>,

    /// The band (1-based) of a multi-channel image for the --texture before it.
    #[arg(long, value_name = "K", value_parser = clap::value_parser!(u32).range(1..))]
    pub texture_band: Vec<u32>,

    /// The bandpass A:B (µm) the --texture before it was taken in, e.g. 0.6:0.7 or 600nm:700nm.
    #[arg(long, value_name = "A:B")]
    pub bandpass: Vec<String>,

    /// The output cube: name.bil (or .bsq/.bip: that interleave), name.hdr (data beside it), or
    /// any other name for the data file (its header is name.hdr); name.tif writes a GeoTIFF.
    #[arg(short, long, value_name = "CUBE")]
    pub output: PathBuf,

    /// File format of the cube: envi (data + .hdr), geotiff (one tiled, DEFLATE-compressed,
    /// band-interleaved .tif) or cog (the same laid out as a Cloud-Optimized GeoTIFF). Default:
    /// geotiff for a .tif name, else envi.
    #[arg(long, value_name = "FORMAT", value_parser = parse_format)]
    pub format: Option<mottle::io::cube_format::CubeFormat>,

    /// Also write the chosen curve (0-based) of every pixel: a 16-bit PNG for .png, else a
    /// one-band ENVI uint16 image.
    #[arg(long, value_name = "IDX")]
    pub index_map: Option<PathBuf>,

    /// Interleave of the cube (default: the extension's, else bil).
    #[arg(long, value_enum)]
    pub interleave: Option<InterleaveArg>,

    /// Print the quality report (docs/theory.md §7) as one JSON object on stdout.
    #[arg(long)]
    pub json: bool,

    /// No texture: choose uniformly at random per texel (needs --size).
    #[arg(long, conflicts_with_all = ["texture", "texture_band", "bandpass"], requires = "size")]
    pub random: bool,

    /// Size of the random map, WxH pixels (e.g. 512x512).
    #[arg(long, value_name = "WxH", requires = "random")]
    pub size: Option<String>,

    /// Seed of the random choice.
    #[arg(long, default_value_t = 0, requires = "random")]
    pub seed: u64,

    /// Material identifier mixed into the random choice (materials sharing a seed differ).
    #[arg(
        long,
        default_value_t = 0,
        requires = "random",
        conflicts_with = "material"
    )]
    pub material_id: u64,

    /// Material name whose key (FNV-1a of the name) is mixed into the random choice, exactly as
    /// `mottle render` keys a texture map in random mode: the same seed, name and size give the
    /// renderer's curve of every texel.
    #[arg(long, requires = "random")]
    pub material: Option<String>,
}

fn parse_format(s: &str) -> std::result::Result<mottle::io::cube_format::CubeFormat, String> {
    s.parse()
}

/// Cube interleave on the command line.
#[derive(clap::ValueEnum, Debug, Clone, Copy, PartialEq, Eq)]
pub enum InterleaveArg {
    Bil,
    Bsq,
    Bip,
}

impl From<InterleaveArg> for Interleave {
    fn from(a: InterleaveArg) -> Self {
        match a {
            InterleaveArg::Bil => Interleave::Bil,
            InterleaveArg::Bsq => Interleave::Bsq,
            InterleaveArg::Bip => Interleave::Bip,
        }
    }
}

/// The parsed arguments plus the command-line positions of the repeated options, which pair each
/// `--texture` with the `--bandpass` and `--texture-band` that follow it.
#[derive(Debug)]
pub struct Args {
    /// Boxed: the subcommand enum stays small.
    raw: Box<RawArgs>,
    texture_at: Vec<usize>,
    band_at: Vec<usize>,
    bandpass_at: Vec<usize>,
}

impl FromArgMatches for Args {
    fn from_arg_matches(m: &ArgMatches) -> std::result::Result<Self, clap::Error> {
        let at = |id: &str| m.indices_of(id).map(|i| i.collect()).unwrap_or_default();
        Ok(Args {
            raw: Box::new(RawArgs::from_arg_matches(m)?),
            texture_at: at("texture"),
            band_at: at("texture_band"),
            bandpass_at: at("bandpass"),
        })
    }
    fn update_from_arg_matches(&mut self, m: &ArgMatches) -> std::result::Result<(), clap::Error> {
        *self = Self::from_arg_matches(m)?;
        Ok(())
    }
}

impl clap::Args for Args {
    fn augment_args(cmd: clap::Command) -> clap::Command {
        RawArgs::augment_args(cmd)
    }
    fn augment_args_for_update(cmd: clap::Command) -> clap::Command {
        RawArgs::augment_args_for_update(cmd)
    }
}

/// One texture band as the command line gives it.
#[derive(Debug, Clone, PartialEq)]
struct TextureArg {
    path: PathBuf,
    band: Option<usize>,
    bandpass: (f64, f64),
}

pub fn run(args: Args, g: Global) -> Result<()> {
    let textures = pair_textures(&args)?;
    let a = args.raw;
    let plan = SelectPlan::new(
        &a.output,
        a.interleave.map(Into::into),
        a.index_map.as_deref(),
        a.format,
    )?;
    let (data_path, header_path, interleave) =
        (plan.data_path(), plan.header_path(), plan.interleave());
    if textures.is_empty() && !a.random {
        return Err(Error::usage(
            "nothing drives the choice: give --texture IMG --bandpass A:B (one pair per texture \
             band), or --random --size WxH",
        ));
    }

    let file = read_curves(
        &a.family,
        &ReadOptions {
            scale: a.scale,
            ..Default::default()
        },
    )?;
    for n in &file.notes {
        g.note(format!("{}: {n}", a.family.display()));
    }
    let family = file.family;
    let fam_name = a.family.display().to_string();

    // The choice: an index map and its report.
    let (width, height, index, report, description) = if a.random {
        let (w, h) = parse_size(a.size.as_deref().unwrap_or_default())?;
        let n = u32::try_from(family.n_curves())
            .map_err(|_| Error::invalid(format!("{fam_name}: too many curves")))?;
        let material_id = a
            .material
            .as_deref()
            .map_or(a.material_id, mottle::select::material_key);
        let index = random_index_map(a.seed, material_id, w, h, n);
        let report = SelectionReport::counts("random", w, h, &index, family.n_curves());
        let d = format!(
            "mottle select --random: family {fam_name} ({} curves), seed {}, material {}",
            family.n_curves(),
            a.seed,
            material_id
        );
        (w, h, index, report, d)
    } else {
        let mut bands = Vec::with_capacity(textures.len());
        for t in &textures {
            let sel = t.band.map_or(BandSelection::Single, BandSelection::One);
            let raster = read_raster(&t.path, sel)?;
            bands.push(TextureBand {
                raster,
                bandpass: t.bandpass,
            });
        }
        let sel = TextureSelector::new(&family, &bands)?;
        let report = SelectionReport::for_texture(&sel, &bands, &family);
        let pairs: Vec<String> = textures
            .iter()
            .map(|t| {
                let band = t.band.map_or(String::new(), |k| format!(" band {k}"));
                format!(
                    "{}{band} in {}-{} um",
                    t.path.display(),
                    t.bandpass.0,
                    t.bandpass.1
                )
            })
            .collect();
        let d = format!(
            "mottle select: family {fam_name} ({} curves); texture {}",
            family.n_curves(),
            pairs.join("; ")
        );
        let (w, h) = (sel.width(), sel.height());
        // The index map is all that is needed from here on; the textures can go.
        drop(bands);
        (w, h, sel.index_map().to_vec(), report, d)
    };

    // The cube, then the index map (committed only after the cube).
    let bar = progress_bar(height as u64, g);
    plan.write(&family, width, height, &index, description, |n| {
        bar.inc(n as u64)
    })?;
    bar.finish_and_clear();

    for n in &report.notes {
        g.note(n);
    }
    if a.json {
        let mut out = serde_json::json!({
            "command": "select",
            "family": fam_name,
            "cube": data_path.display().to_string(),
            "header": header_path.map(|h| h.display().to_string()),
            "format": plan.format().name(),
            "interleave": interleave.name(),
            "index_map": plan.index_map().map(|p| p.files()[0].display().to_string()),
        });
        if a.random {
            out["seed"] = a.seed.into();
            out["material_id"] = a
                .material
                .as_deref()
                .map_or(a.material_id, mottle::select::material_key)
                .into();
        }
        let serde_json::Value::Object(fields) =
            serde_json::to_value(&report).map_err(|e| Error::invalid(format!("report: {e}")))?
        else {
            unreachable!("a report serialises to an object")
        };
        out.as_object_mut().expect("object").extend(fields);
        println!("{out}");
    } else if !g.quiet {
        for b in &report.bands {
            let r = b
                .correlation
                .map_or("undefined".into(), |r| format!("{r:.4}"));
            eprintln!(
                "{}: bandpass {}–{} µm, correlation texture ↔ chosen curves {r}",
                b.texture, b.bandpass_um[0], b.bandpass_um[1]
            );
        }
        eprintln!(
            "wrote {} ({width}×{height}, {} bands, {}): {} of {} curves used",
            data_path.display(),
            family.n_bands(),
            match plan.format() {
                mottle::io::cube_format::CubeFormat::Envi => interleave.name(),
                f => f.name(),
            },
            report.curves_used,
            report.curves_in_family
        );
    }
    Ok(())
}

/// Pair each `--texture` with the `--bandpass` (required) and `--texture-band` (optional) given
/// after it and before the next `--texture`.
fn pair_textures(args: &Args) -> Result<Vec<TextureArg>> {
    let raw = &args.raw;
    let tex = &args.texture_at;
    // The texture an option at command-line position `pos` belongs to.
    let owner = |pos: usize| tex.iter().rposition(|&t| t < pos);
    let mut bandpass: Vec<Option<(f64, f64)>> = vec![None; tex.len()];
    let mut band: Vec<Option<usize>> = vec![None; tex.len()];
    for (text, &pos) in raw.bandpass.iter().zip(&args.bandpass_at) {
        let Some(j) = owner(pos) else {
            return Err(Error::usage(format!(
                "--bandpass {text} comes before any --texture: give each --texture IMG first, \
                 then its --bandpass A:B"
            )));
        };
        if bandpass[j].is_some() {
            return Err(Error::usage(format!(
                "--texture {} is followed by two --bandpass values: give one per texture",
                raw.texture[j].display()
            )));
        }
        bandpass[j] = Some(parse_bandpass(text)?);
    }
    for (&k, &pos) in raw.texture_band.iter().zip(&args.band_at) {
        let Some(j) = owner(pos) else {
            return Err(Error::usage(format!(
                "--texture-band {k} comes before any --texture: it chooses the band of the \
                 --texture before it"
            )));
        };
        if band[j].is_some() {
            return Err(Error::usage(format!(
                "--texture {} is followed by two --texture-band values: give one per texture",
                raw.texture[j].display()
            )));
        }
        band[j] = Some(k as usize);
    }
    raw.texture
        .iter()
        .enumerate()
        .map(|(j, path)| {
            let bp = bandpass[j].ok_or_else(|| {
                Error::usage(format!(
                    "--texture {} has no --bandpass after it: each texture needs the bandpass \
                     A:B (µm) it was taken in, e.g. --bandpass 0.6:0.7",
                    path.display()
                ))
            })?;
            Ok(TextureArg {
                path: path.clone(),
                band: band[j],
                bandpass: bp,
            })
        })
        .collect()
}

/// `A:B` in µm (nm suffixes accepted), A < B.
fn parse_bandpass(text: &str) -> Result<(f64, f64)> {
    let (a, b) = text.split_once(':').ok_or_else(|| {
        Error::usage(format!(
            "--bandpass {text}: expected A:B, two wavelengths in µm such as 0.6:0.7 or 600nm:700nm"
        ))
    })?;
    let ctx = |e: Error| e.context(format!("--bandpass {text}"));
    let (a, b) = (
        parse_wavelength(a).map_err(ctx)?,
        parse_wavelength(b).map_err(ctx)?,
    );
    if a >= b {
        return Err(Error::usage(format!(
            "--bandpass {text}: the lower edge ({a} µm) must be below the upper edge ({b} µm)"
        )));
    }
    Ok((a, b))
}

/// `WxH` (or `W×H`), both positive, at most 2³⁰ pixels (the index map is held in memory).
fn parse_size(text: &str) -> Result<(usize, usize)> {
    const MAX_PIXELS: usize = 1 << 30;
    let parsed = text
        .split_once(['x', 'X', '×'])
        .and_then(|(w, h)| {
            Some((
                w.trim().parse::<usize>().ok()?,
                h.trim().parse::<usize>().ok()?,
            ))
        })
        .filter(|&(w, h)| w > 0 && h > 0);
    let (w, h) = parsed.ok_or_else(|| {
        Error::usage(format!(
            "--size {text}: expected WxH, two positive pixel counts such as 512x512"
        ))
    })?;
    if w.checked_mul(h).is_none_or(|n| n > MAX_PIXELS) {
        return Err(Error::usage(format!(
            "--size {text}: {w}×{h} pixels is more than the {MAX_PIXELS} a map may have"
        )));
    }
    Ok((w, h))
}

/// A progress bar on stderr, hidden when stderr is not a terminal or with `--quiet`.
fn progress_bar(lines: u64, g: Global) -> ProgressBar {
    if g.quiet || !std::io::stderr().is_terminal() {
        return ProgressBar::hidden();
    }
    let bar = ProgressBar::with_draw_target(Some(lines), ProgressDrawTarget::stderr());
    if let Ok(style) =
        ProgressStyle::with_template("writing cube {bar:40} {pos}/{len} lines ({eta})")
    {
        bar.set_style(style);
    }
    bar
}

#[cfg(test)]
mod tests {
    use super::*;

    fn args(argv: &[&str]) -> Args {
        use clap::{Args as _, Command};
        let cmd = Args::augment_args(Command::new("select"));
        let m = cmd
            .try_get_matches_from(std::iter::once("select").chain(argv.iter().copied()))
            .unwrap();
        Args::from_arg_matches(&m).unwrap()
    }

    #[test]
    fn textures_pair_with_what_follows_them() {
        let a = args(&[
            "--family",
            "f.csv",
            "-o",
            "c.bil",
            "--texture",
            "vis.png",
            "--bandpass",
            "0.4:0.7",
            "--texture",
            "rgb.png",
            "--texture-band",
            "3",
            "--bandpass",
            "800nm:900nm",
        ]);
        let t = pair_textures(&a).unwrap();
        assert_eq!(t.len(), 2);
        assert_eq!(
            (t[0].path.to_str().unwrap(), t[0].band, t[0].bandpass),
            ("vis.png", None, (0.4, 0.7))
        );
        assert_eq!(t[1].band, Some(3));
        assert!((t[1].bandpass.0 - 0.8).abs() < 1e-12 && (t[1].bandpass.1 - 0.9).abs() < 1e-12);
    }

    #[test]
    fn misplaced_options_are_named() {
        let e = pair_textures(&args(&[
            "--family",
            "f",
            "-o",
            "c",
            "--bandpass",
            "0.4:0.5",
            "--texture",
            "t.png",
        ]))
        .unwrap_err()
        .to_string();
        assert!(
            e.contains("--bandpass 0.4:0.5 comes before any --texture"),
            "{e}"
        );
        let e = pair_textures(&args(&[
            "--family",
            "f",
            "-o",
            "c",
            "--texture",
            "a.png",
            "--texture",
            "b.png",
            "--bandpass",
            "0.4:0.5",
        ]))
        .unwrap_err()
        .to_string();
        assert!(e.contains("--texture a.png has no --bandpass"), "{e}");
        let e = pair_textures(&args(&[
            "--family",
            "f",
            "-o",
            "c",
            "--texture",
            "a.png",
            "--bandpass",
            "0.5:0.4",
        ]))
        .unwrap_err()
        .to_string();
        assert!(e.contains("0.5:0.4") && e.contains("must be below"), "{e}");
    }

    #[test]
    fn sizes_parse() {
        assert_eq!(parse_size("512x256").unwrap(), (512, 256));
        assert_eq!(parse_size("3×4").unwrap(), (3, 4));
        assert!(
            parse_size("0x4")
                .unwrap_err()
                .to_string()
                .contains("--size 0x4")
        );
    }
}
