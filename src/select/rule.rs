//! The choice rule of docs/theory.md §3 for fixed curve z-scores: the curve whose Zᵢ (one per
//! texture band) is nearest the pixel's Z, ties to the lowest curve index.

/// Curve z-scores of one or more bands and the search structures over them.
#[derive(Debug, Clone)]
pub struct ZRule {
    n_curves: usize,
    n_bands: usize,
    /// Zᵢₖ, curve after curve: `curve_z[i * n_bands + k]`.
    curve_z: Vec<f64>,
    /// One band only: the distinct Zᵢ in ascending order, with the lowest curve index that has
    /// each (`sorted_z[g]` belongs to curve `sorted_curve[g]`).
    sorted_z: Vec<f64>,
    sorted_curve: Vec<u32>,
}

impl ZRule {
    /// `per_band[k][i]` is Zᵢₖ (eq. 13) of curve `i` in band `k`. Every band lists the same number
    /// of curves (at least one); z-scores are finite.
    pub fn new(per_band: &[Vec<f64>]) -> Self {
        let n_bands = per_band.len();
        let n_curves = per_band.first().map_or(0, Vec::len);
        assert!(
            n_bands > 0 && n_curves > 0,
            "a rule needs at least one band and one curve"
        );
        assert!(
            per_band.iter().all(|b| b.len() == n_curves),
            "bands list different curve counts"
        );
        let mut curve_z = Vec::with_capacity(n_curves * n_bands);
        for i in 0..n_curves {
            curve_z.extend(per_band.iter().map(|b| b[i]));
        }
        let (mut sorted_z, mut sorted_curve): (Vec<f64>, Vec<u32>) = (Vec::new(), Vec::new());
        if n_bands == 1 {
            // Sort by (Z, index) so that the first of equal Zs is the lowest index, then keep one
            // entry per distinct Z.
            let mut order: Vec<(f64, u32)> = per_band[0]
                .iter()
                .enumerate()
                .map(|(i, &z)| (z, i as u32))
                .collect();
            order.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
            for (z, i) in order {
                match sorted_z.last() {
                    Some(&last) if last == z => {
                        // -0.0 and +0.0 sort apart but are equal: keep the lower index.
                        let g = sorted_curve.len() - 1;
                        sorted_curve[g] = sorted_curve[g].min(i);
                    }
                    _ => {
                        sorted_z.push(z);
                        sorted_curve.push(i);
                    }
                }
            }
        }
        ZRule {
            n_curves,
            n_bands,
            curve_z,
            sorted_z,
            sorted_curve,
        }
    }

    pub fn n_curves(&self) -> usize {
        self.n_curves
    }
    pub fn n_bands(&self) -> usize {
        self.n_bands
    }

    /// The chosen curve for the texture z-scores `zs` (one per band): by binary search over the
    /// sorted Zᵢ for one band, else [`ZRule::argmin`].
    #[inline]
    pub fn choose(&self, zs: &[f64]) -> u32 {
        debug_assert_eq!(zs.len(), self.n_bands);
        if self.n_bands == 1 {
            self.nearest_sorted(zs[0])
        } else {
            self.argmin(zs)
        }
    }

    /// argminᵢ Σₖ (Zᵢₖ − Zₖ)², ties to the lowest i, by trying every curve (docs/theory.md §3).
    pub fn argmin(&self, zs: &[f64]) -> u32 {
        let mut best = (f64::INFINITY, 0u32);
        for (i, cz) in self.curve_z.chunks_exact(self.n_bands).enumerate() {
            let mut d = 0.0;
            for (c, t) in cz.iter().zip(zs) {
                d += (c - t) * (c - t);
            }
            if d < best.0 {
                best = (d, i as u32);
            }
        }
        best.1
    }

    /// One band: the nearest Zᵢ by binary search, with exactly the result of [`ZRule::argmin`].
    ///
    /// The squared distance `(Zᵢ − Z)²` (computed as argmin computes it) does not decrease as
    /// Zᵢ moves away from Z on either side, so the minimum sits at the two neighbours of Z.
    /// Neighbours further out can only tie with it through round-off; they are scanned until the
    /// distance grows, and the lowest curve index among all tied ones wins.
    pub fn nearest_sorted(&self, zt: f64) -> u32 {
        let zs = &self.sorted_z;
        let d = |g: usize| (zs[g] - zt) * (zs[g] - zt);
        let p = zs.partition_point(|&v| v < zt);
        let mut best = f64::INFINITY;
        if p > 0 {
            best = d(p - 1);
        }
        if p < zs.len() && d(p) < best {
            best = d(p);
        }
        let mut chosen = u32::MAX;
        for g in (0..p).rev() {
            if d(g) != best {
                break;
            }
            chosen = chosen.min(self.sorted_curve[g]);
        }
        for g in p..zs.len() {
            if d(g) != best {
                break;
            }
            chosen = chosen.min(self.sorted_curve[g]);
        }
        // Only a NaN Z finds no curve; argmin then keeps curve 0, and so do we.
        if chosen == u32::MAX { 0 } else { chosen }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn binary_search_equals_argmin_with_duplicates_and_ties() {
        // Duplicated Zs, a symmetric pair (exact ties at 0) and unsorted order.
        let z = vec![0.5, -0.5, 1.5, -0.5, 0.5, -2.0, 3.0, 0.0];
        let rule = ZRule::new(std::slice::from_ref(&z));
        for k in -400..=400 {
            let zt = k as f64 / 100.0;
            assert_eq!(rule.nearest_sorted(zt), rule.argmin(&[zt]), "Z = {zt}");
        }
        // 0.25 is exactly between 0.0 (curve 7) and 0.5 (curves 0 and 4): the tie goes to curve 0.
        assert_eq!(rule.nearest_sorted(0.25), 0);
        assert_eq!(rule.nearest_sorted(-0.5), 1);
        assert_eq!(rule.nearest_sorted(f64::NAN), 0);
    }
}
