//! A pixel's curve contributions summed as weights before they are summed as spectra.
//!
//! A pixel's mean is a sum over its rays of weighted curves, `Σᵢ wᵢ·ρ_c(i)` (docs/theory.md
//! eq. 54). Many rays of a pixel see the same curve — every ray of a panel's pixel sees
//! its one curve, a terrain pixel's rays a few texels' — so the sum is taken as
//! `Σ_c (Σ_{i: c(i)=c} wᵢ)·ρ_c`: the weights of each curve first, then one pass over the bands
//! a curve instead of one a ray. The same sum, rounded differently (the weights add in `f32`
//! before they multiply); the bits depend on the pixel's rays alone, so they are the same on
//! any number of threads or tiles.

use crate::geometry::MaterialId;

/// The most distinct curves held at once; a pixel that sees more passes over the bands for
/// these first and starts again (the same sum).
pub const CURVE_SUMS: usize = 16;

/// The weights of one curve of one material: of its reflectance (`w`), of its sunlit
/// reflectance (`w·(cos θᵢ·visible + sky)`) and of its direct radiance term (`w·cos θᵢ·visible`).
#[derive(Clone, Copy, Debug)]
pub struct CurveSum {
    pub material: MaterialId,
    pub curve: u32,
    pub weight: f32,
    pub shaded: f32,
    pub direct: f32,
}

/// The distinct curves a pixel's rays have seen so far, in the order first seen.
#[derive(Clone, Debug)]
pub struct CurveSums {
    len: usize,
    sums: [CurveSum; CURVE_SUMS],
}

impl Default for CurveSums {
    fn default() -> CurveSums {
        let none = CurveSum {
            material: MaterialId(0),
            curve: 0,
            weight: 0.0,
            shaded: 0.0,
            direct: 0.0,
        };
        CurveSums {
            len: 0,
            sums: [none; CURVE_SUMS],
        }
    }
}

impl CurveSums {
    /// Add the weights of curve `curve` of `material`; `false` (nothing added) when the table
    /// is full and holds another curve: the caller sums the table's spectra, clears it and adds
    /// again.
    #[inline]
    pub fn add(
        &mut self,
        material: MaterialId,
        curve: u32,
        weight: f32,
        shaded: f32,
        direct: f32,
    ) -> bool {
        let held = &mut self.sums[..self.len];
        if let Some(s) = held
            .iter_mut()
            .find(|s| s.curve == curve && s.material == material)
        {
            s.weight += weight;
            s.shaded += shaded;
            s.direct += direct;
            return true;
        }
        if self.len == CURVE_SUMS {
            return false;
        }
        self.sums[self.len] = CurveSum {
            material,
            curve,
            weight,
            shaded,
            direct,
        };
        self.len += 1;
        true
    }

    /// The curves held, in the order first seen.
    pub fn held(&self) -> &[CurveSum] {
        &self.sums[..self.len]
    }

    pub fn clear(&mut self) {
        self.len = 0;
    }
}
