//! `preview.png`: a true-colour picture of the shaded cube when there is a sun, else of the
//! reflectance (see [`preview`](crate::render::preview) for the bands and the stretch),
//! collected while the strips pass (decimated beyond 2048 pixels a side).

use crate::error::Result;
use crate::io::atomic::Staged;
use crate::render::outputs::Tally;
use crate::render::preview::PreviewCollector;
use crate::render::product::{Commit, OutputFile, OutputSpec, Product, ProductKind, Strip};

pub const PREVIEW: &str = "preview.png";

pub(super) const KIND: ProductKind = ProductKind {
    name: "preview",
    files: &[OutputFile::picture(PREVIEW)],
    help: "true colour: one gain for R, G, B, reflectance 1 = white, sRGB-encoded",
    open: |spec| Ok(Some(Box::new(Preview::new(spec)))),
};

struct Preview {
    path: std::path::PathBuf,
    width: usize,
    height: usize,
    collector: PreviewCollector,
}

impl Preview {
    fn new(spec: &OutputSpec<'_>) -> Preview {
        Preview {
            path: spec.dir.join(PREVIEW),
            width: spec.width,
            height: spec.height,
            collector: PreviewCollector::new(spec.sensor.wavelengths(), spec.width, spec.height),
        }
    }
}

impl Product for Preview {
    fn write_strip(&mut self, strip: &Strip<'_>, _scratch: &mut Vec<u8>) -> Result<()> {
        for p in strip.pixels() {
            let shown = p.shaded.unwrap_or(p.reflectance);
            self.collector.push(shown, p.labels.hits > 0);
        }
        Ok(())
    }

    fn finish(self: Box<Self>, _tally: &Tally) -> Result<Vec<(Commit, Staged)>> {
        let png = self.collector.stage(&self.path, self.width, self.height)?;
        Ok(vec![(Commit::Picture, png)])
    }
}
