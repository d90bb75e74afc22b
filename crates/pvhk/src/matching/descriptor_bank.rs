//! Many descriptors of one length L in one contiguous buffer, compared against a query in a
//! single cache-friendly pass (the per-observation cost of the soft classifier).

use crate::bank_scan::InterleavedBank;
use crate::distance::{DistanceConfig, mhd_values};
use crate::{Pvhk, PvhkError};

/// Descriptors stored row after row, and interleaved for the library scan
/// ([`crate::bank_scan`]).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct DescriptorBank {
    len: usize,
    values: Vec<f64>,
    interleaved: InterleavedBank,
}

impl DescriptorBank {
    /// An empty bank of descriptors of length `len`.
    #[must_use]
    pub fn new(len: usize) -> Self {
        Self {
            len,
            values: Vec::new(),
            interleaved: InterleavedBank::new(len),
        }
    }

    /// Appends a descriptor.
    pub fn push(&mut self, d: &Pvhk) -> Result<(), PvhkError> {
        if d.values.len() != self.len {
            return Err(PvhkError::LengthMismatch {
                got: d.values.len(),
                expected: self.len,
            });
        }
        self.values.extend_from_slice(&d.values);
        self.interleaved.push(&d.values);
        Ok(())
    }

    /// L.
    #[must_use]
    pub fn descriptor_len(&self) -> usize {
        self.len
    }

    /// Number of stored descriptors.
    #[must_use]
    pub fn count(&self) -> usize {
        self.values.len().checked_div(self.len).unwrap_or(0)
    }

    /// Descriptor `k`, if stored.
    #[must_use]
    pub fn get(&self, k: usize) -> Option<&[f64]> {
        (k < self.count()).then(|| self.row(k))
    }

    fn row(&self, k: usize) -> &[f64] {
        &self.values[k * self.len..(k + 1) * self.len]
    }

    /// ρ(query, row k) for every row, into `out` (cleared first): bit for bit
    /// `mhd_values(query, row k, cfg, ∞)`, computed [`crate::bank_scan::LANES`] rows at a time.
    pub fn distances(
        &self,
        query: &Pvhk,
        cfg: &DistanceConfig,
        out: &mut Vec<f64>,
    ) -> Result<(), PvhkError> {
        self.check(query)?;
        out.clear();
        self.interleaved.distances(&query.values, cfg, out);
        Ok(())
    }

    /// The `k` rows nearest to `query`, nearest first, as `(row, ρ)`. Rows that provably cannot
    /// enter the current top k are abandoned early (the cutoff of [`mhd_values`]).
    pub fn nearest(
        &self,
        query: &Pvhk,
        k: usize,
        cfg: &DistanceConfig,
    ) -> Result<Vec<(usize, f64)>, PvhkError> {
        self.check(query)?;
        let mut best: Vec<(usize, f64)> = Vec::with_capacity(k + 1);
        for r in 0..self.count() {
            let cutoff = if best.len() < k {
                f64::INFINITY
            } else {
                best[k - 1].1
            };
            let d = mhd_values(&query.values, self.row(r), cfg, cutoff);
            if d < cutoff {
                let at = best.partition_point(|e| e.1 <= d);
                best.insert(at, (r, d));
                best.truncate(k);
            }
        }
        Ok(best)
    }

    fn check(&self, query: &Pvhk) -> Result<(), PvhkError> {
        if query.values.len() == self.len {
            Ok(())
        } else {
            Err(PvhkError::LengthMismatch {
                got: query.values.len(),
                expected: self.len,
            })
        }
    }
}
