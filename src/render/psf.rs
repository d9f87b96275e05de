//! The sensor's point spread function applied to a cube streamed row by row (docs/theory.md
//! eq. 50–51): rows go in top to bottom, blurred rows come out top to bottom, `radius_y` rows
//! behind. Memory is a ring of kernel-height rows, whatever the image height; every value is
//! computed once from its neighbours (one pass over the cube).
//!
//! Edges and nodata: the weights of neighbours outside the image or without data are left out
//! and the others renormalised to sum 1 (eq. 51), so a flat area stays flat up to its edges; a
//! nodata pixel stays nodata. The arithmetic of a pixel depends on its neighbours only, not on
//! how the rows arrive, so the output is the same for any strip size.
//!
//! A separable PSF (the Gaussian) is applied as two 1-D passes: along the row when it arrives
//! (kept in the ring with its weight sum), down the columns when the rows below it are in. Both
//! carry the sum of the weights they used, so the result equals the 2-D sum of eq. 51 exactly
//! (in exact arithmetic) with the same edge and nodata rule.

use crate::error::Result;
use crate::scene::Psf;

/// Where a blurred row goes: `emit(row, values, valid)`.
pub type EmitRow<'a> = dyn FnMut(usize, &[f32], &[bool]) -> Result<()> + 'a;

/// A PSF applied to a `width`-pixel-wide cube of `bands` values a pixel (BIP rows).
pub struct PsfStream {
    psf: Psf,
    width: usize,
    height: usize,
    bands: usize,
    /// Kernel-height rows: the input rows (2-D kernel) or the rows blurred along x
    /// (separable), row `r` in slot `r % kernel height`.
    ring: Vec<f32>,
    /// Per ring pixel: 1/0 whether the input pixel has data (2-D kernel), or the sum of the
    /// x weights of the neighbours with data (separable).
    ring_weight: Vec<f32>,
    /// Per ring pixel: whether the input pixel has data.
    ring_valid: Vec<bool>,
    rows_in: usize,
    rows_out: usize,
    /// One output row and its per-pixel sums (reused).
    out: Vec<f32>,
    out_valid: Vec<bool>,
    sums: Vec<f32>,
}

impl PsfStream {
    /// The stream of a `width × height` image of `bands` values a pixel.
    pub fn new(psf: &Psf, width: usize, height: usize, bands: usize) -> PsfStream {
        let kh = psf.height();
        PsfStream {
            psf: psf.clone(),
            width,
            height,
            bands,
            ring: vec![0.0; kh * width * bands],
            ring_weight: vec![0.0; kh * width],
            ring_valid: vec![false; kh * width],
            rows_in: 0,
            rows_out: 0,
            out: vec![0.0; width * bands],
            out_valid: vec![false; width],
            sums: vec![0.0; width],
        }
    }

    /// Take the next input row (`width × bands` values, BIP; `valid[x]`: pixel x has data) and
    /// hand every row that is now complete to `emit(row, values, valid)`; the values of pixels
    /// without data mean nothing there (the caller writes its nodata).
    pub fn push_row(
        &mut self,
        values: &[f32],
        valid: &[bool],
        emit: &mut EmitRow<'_>,
    ) -> Result<()> {
        let (w, b) = (self.width, self.bands);
        debug_assert_eq!(values.len(), w * b);
        let slot = self.rows_in % self.psf.height();
        let ring = &mut self.ring[slot * w * b..(slot + 1) * w * b];
        let weight = &mut self.ring_weight[slot * w..(slot + 1) * w];
        self.ring_valid[slot * w..(slot + 1) * w].copy_from_slice(valid);
        match self.psf.separable() {
            Some(wx) => blur_row(wx, values, valid, b, ring, weight),
            None => {
                ring.copy_from_slice(values);
                for (s, &v) in weight.iter_mut().zip(valid) {
                    *s = f32::from(u8::from(v));
                }
            }
        }
        self.rows_in += 1;
        while self.rows_out < self.rows_in.saturating_sub(self.psf.radius_y()) {
            self.emit_next(emit)?;
        }
        Ok(())
    }

    /// After the last input row: hand the remaining rows to `emit`.
    pub fn finish(&mut self, emit: &mut EmitRow<'_>) -> Result<()> {
        debug_assert_eq!(self.rows_in, self.height);
        while self.rows_out < self.rows_in {
            self.emit_next(emit)?;
        }
        Ok(())
    }

    /// Output row `rows_out`: eq. 51 over the rows of the ring inside the image.
    fn emit_next(&mut self, emit: &mut EmitRow<'_>) -> Result<()> {
        let (w, b, kh) = (self.width, self.bands, self.psf.height());
        let (ry, rx) = (self.psf.radius_y() as i64, self.psf.radius_x() as i64);
        let r = self.rows_out as i64;
        let centre = (self.rows_out % kh) * w;
        self.out_valid
            .copy_from_slice(&self.ring_valid[centre..centre + w]);
        self.out.fill(0.0);
        self.sums.fill(0.0);
        let rows = (r - ry).max(0)..=(r + ry).min(self.height as i64 - 1);
        for src in rows {
            let slot = src as usize % kh;
            let ring = &self.ring[slot * w * b..(slot + 1) * w * b];
            let weight = &self.ring_weight[slot * w..(slot + 1) * w];
            // The kernel row that weighs input row `src` for output row `r`: offset r − src
            // (a convolution: the kernel's row j spreads a point down by j − ry).
            let j = (r - src + ry) as usize;
            match self.psf.separable() {
                Some(wy) => {
                    let wj = wy[j];
                    for x in 0..w {
                        self.sums[x] += wj * weight[x];
                        let (o, i) = (&mut self.out[x * b..(x + 1) * b], &ring[x * b..(x + 1) * b]);
                        o.iter_mut().zip(i).for_each(|(o, i)| *o += wj * i);
                    }
                }
                None => {
                    let kw = self.psf.width();
                    let krow = &self.psf.weights()[j * kw..(j + 1) * kw];
                    for x in 0..w as i64 {
                        let o = &mut self.out[x as usize * b..(x as usize + 1) * b];
                        let mut sum = 0.0;
                        for (i, &k) in krow.iter().enumerate() {
                            let sx = x - (i as i64 - rx);
                            if k == 0.0
                                || !(0..w as i64).contains(&sx)
                                || weight[sx as usize] == 0.0
                            {
                                continue;
                            }
                            sum += k;
                            let s = &ring[sx as usize * b..(sx as usize + 1) * b];
                            o.iter_mut().zip(s).for_each(|(o, s)| *o += k * s);
                        }
                        self.sums[x as usize] += sum;
                    }
                }
            }
        }
        let own = &self.ring[centre * b..(centre + w) * b];
        for x in 0..w {
            let o = &mut self.out[x * b..(x + 1) * b];
            if !self.out_valid[x] {
                continue;
            }
            if self.sums[x] > 0.0 {
                let inv = 1.0 / self.sums[x];
                o.iter_mut().for_each(|v| *v *= inv);
            } else {
                // A 2-D kernel with no weight on any neighbour with data (a ring-shaped kernel
                // around an isolated pixel): the pixel keeps its own value (the ring holds the
                // input rows of a 2-D kernel; a separable PSF has a positive centre weight).
                o.copy_from_slice(&own[x * b..(x + 1) * b]);
            }
        }
        emit(self.rows_out, &self.out, &self.out_valid)?;
        self.rows_out += 1;
        Ok(())
    }
}

/// One row blurred along x with the 1-D weights `wx` (eq. 51 along x): `out` the weighted sums
/// of the neighbours with data, `weight` the sum of their weights.
fn blur_row(
    wx: &[f32],
    values: &[f32],
    valid: &[bool],
    b: usize,
    out: &mut [f32],
    weight: &mut [f32],
) {
    let w = valid.len() as i64;
    let r = (wx.len() / 2) as i64;
    out.fill(0.0);
    for x in 0..w {
        let o = &mut out[x as usize * b..(x as usize + 1) * b];
        let mut sum = 0.0;
        for (i, &k) in wx.iter().enumerate() {
            let sx = x - (i as i64 - r);
            if !(0..w).contains(&sx) || !valid[sx as usize] {
                continue;
            }
            sum += k;
            let s = &values[sx as usize * b..(sx as usize + 1) * b];
            o.iter_mut().zip(s).for_each(|(o, s)| *o += k * s);
        }
        weight[x as usize] = sum;
    }
}
