//! Issue 3, determinism: a family is a pure function of (measured curves, count, seed). The same
//! seed gives identical bytes on 1 and 2 threads; another seed gives other curves; curve i drawn
//! alone equals curve i of any larger family; the seed is written into the output.

use crate::support::expand::{data, mottle, spectra, stderr};
use mottle::stats::{Clip, Expansion, ExpansionOptions, Model};

fn in_pool<T: Send>(threads: usize, f: impl FnOnce() -> T + Send) -> T {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap()
        .install(f)
}

fn bits(v: &[f64]) -> Vec<u64> {
    v.iter().map(|x| x.to_bits()).collect()
}

#[test]
fn library_draws_do_not_depend_on_threads_or_on_count() {
    let measured = spectra("earthlib/built_asphalt.csv");
    for model in [Model::Gaussian, Model::LogNormal] {
        let e = Expansion::with_options(
            &measured,
            &ExpansionOptions {
                model,
                ..Default::default()
            },
        )
        .unwrap();
        let one = in_pool(1, || e.draw(1000, 77, Clip::Zero).unwrap());
        let two = in_pool(2, || e.draw(1000, 77, Clip::Zero).unwrap());
        assert_eq!(bits(one.values()), bits(two.values()), "{model:?}");
        // Curve i alone, and the first 100 of the 1000, are the same curves.
        for i in [0usize, 31, 32, 999] {
            assert_eq!(bits(&e.curve(77, i as u64, Clip::Zero)), bits(one.curve(i)));
        }
        let short = e.draw(100, 77, Clip::Zero).unwrap();
        assert_eq!(
            bits(short.values()),
            bits(&one.values()[..100 * one.n_bands()])
        );
        // Another seed: other curves.
        let other = e.draw(1000, 78, Clip::Zero).unwrap();
        assert!((0..1000).all(|i| other.curve(i) != one.curve(i)));
    }
}

#[test]
fn cli_output_is_identical_on_one_and_two_threads() {
    let dir = tempfile::tempdir().unwrap();
    let input = data("spectra/usgs_splib07/vegetation_conifer_needles.csv");
    let input = input.to_str().unwrap();
    let run = |threads: &str, seed: Option<&str>, name: &str| {
        let out = dir.path().join(name);
        let mut args = vec![
            "expand",
            input,
            "-o",
            out.to_str().unwrap(),
            "--count",
            "300",
            "--json",
        ];
        if let Some(s) = seed {
            args.extend(["--seed", s]);
        }
        let o = mottle(&args, &[("RAYON_NUM_THREADS", threads)]);
        assert!(o.status.success(), "{}", stderr(&o));
        (std::fs::read(out).unwrap(), o.stdout)
    };
    let (a, ja) = run("1", None, "a.csv");
    let (b, jb) = run("2", None, "b.csv");
    assert_eq!(a, b, "1 and 2 threads wrote different bytes");
    assert_eq!(ja.replace_output("a.csv"), jb.replace_output("b.csv"));
    let text = String::from_utf8(a.clone()).unwrap();
    assert!(text.starts_with("# mottle expand"), "{}", &text[..80]);
    assert!(
        text.lines().next().unwrap().contains("seed 1995"),
        "the default seed is recorded"
    );

    let (c, _) = run("2", Some("1996"), "c.csv");
    let text_c = String::from_utf8(c).unwrap();
    assert!(text_c.lines().next().unwrap().contains("seed 1996"));
    // Same header row, different numbers on every data row.
    let rows_a: Vec<&str> = text.lines().skip(2).collect();
    let rows_c: Vec<&str> = text_c.lines().skip(2).collect();
    assert_eq!(rows_a.len(), rows_c.len());
    assert!(rows_a.iter().zip(&rows_c).all(|(x, y)| x != y));
}

/// The `--json` reports name their output file; compare them with that name taken out.
trait ReplaceOutput {
    fn replace_output(&self, name: &str) -> String;
}
impl ReplaceOutput for Vec<u8> {
    fn replace_output(&self, name: &str) -> String {
        String::from_utf8_lossy(self).replace(name, "OUT")
    }
}
