//! Segmentation against ground-truth instance labels.
//!
//! - Each ground-truth object (a label with at least `min_pixels` pixels) is matched to the
//!   segment of best IoU; it is **found** when that IoU is > 0.5 (which makes the matching
//!   necessarily one-to-one). Recall = found / objects, precision = segments that are some
//!   object's match / segments.
//! - An object is **over-segmented** when at least two segments lie mostly (≥ 50 % of their
//!   pixels) inside it, each holding ≥ 10 % of it; a segment is **under-segmented** when it holds
//!   most (≥ 50 %) of at least two objects.

use objloc_mesh::LabelImage;
use serde::Serialize;
use std::collections::BTreeMap;

/// IoU above which an object counts as found.
pub const MATCH_IOU: f64 = 0.5;

/// A ground-truth object and the segment that found it.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct SegmentMatch {
    /// Ground-truth label.
    pub object: u16,
    /// Segment id.
    pub segment: u16,
    /// Their intersection over union.
    pub iou: f64,
}

/// Counts over one or many frames.
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct SegmentationScore {
    /// Frames scored.
    pub frames: usize,
    /// Ground-truth objects.
    pub objects: usize,
    /// Segments reported.
    pub segments: usize,
    /// Objects found (best IoU > 0.5).
    pub found: usize,
    /// Sum over objects of their best IoU (0 when no segment overlaps).
    pub iou_sum: f64,
    /// Objects split into several segments.
    pub over_segmented: usize,
    /// Segments merging several objects.
    pub under_segmented: usize,
}

impl SegmentationScore {
    /// Found objects over objects.
    #[must_use]
    pub fn recall(&self) -> f64 {
        ratio(self.found, self.objects)
    }

    /// Segments that found an object over segments.
    #[must_use]
    pub fn precision(&self) -> f64 {
        ratio(self.found, self.segments)
    }

    /// Mean best IoU per ground-truth object.
    #[must_use]
    pub fn mean_iou(&self) -> f64 {
        if self.objects == 0 {
            return 0.0;
        }
        self.iou_sum / self.objects as f64
    }

    /// Adds another score's counts.
    pub fn add(&mut self, o: &SegmentationScore) {
        self.frames += o.frames;
        self.objects += o.objects;
        self.segments += o.segments;
        self.found += o.found;
        self.iou_sum += o.iou_sum;
        self.over_segmented += o.over_segmented;
        self.under_segmented += o.under_segmented;
    }
}

fn ratio(a: usize, b: usize) -> f64 {
    if b == 0 { 0.0 } else { a as f64 / b as f64 }
}

/// Scores the `segments` of one frame against its `truth` labels (same size; 0 = nothing);
/// objects with fewer than `min_pixels` labelled pixels are not counted. Returns the score and
/// each found object's match.
#[must_use]
pub fn score_frame(
    segments: &LabelImage,
    truth: &LabelImage,
    min_pixels: usize,
) -> (SegmentationScore, Vec<SegmentMatch>) {
    let mut seg_size: BTreeMap<u16, usize> = BTreeMap::new();
    let mut obj_size: BTreeMap<u16, usize> = BTreeMap::new();
    let mut inter: BTreeMap<(u16, u16), usize> = BTreeMap::new();
    for (&s, &g) in segments.data.iter().zip(&truth.data) {
        if s != 0 {
            *seg_size.entry(s).or_default() += 1;
        }
        if g != 0 {
            *obj_size.entry(g).or_default() += 1;
        }
        if s != 0 && g != 0 {
            *inter.entry((s, g)).or_default() += 1;
        }
    }
    obj_size.retain(|_, n| *n >= min_pixels.max(1));
    let mut score = SegmentationScore {
        frames: 1,
        objects: obj_size.len(),
        segments: seg_size.len(),
        ..SegmentationScore::default()
    };
    let mut matches = Vec::new();
    for (&g, &gn) in &obj_size {
        let mut best = (0u16, 0.0f64);
        let mut parts = 0;
        for (&(s, _), &i) in inter.iter().filter(|((_, gg), _)| *gg == g) {
            let sn = seg_size[&s];
            let iou = i as f64 / (sn + gn - i) as f64;
            if iou > best.1 {
                best = (s, iou);
            }
            if 2 * i >= sn && 10 * i >= gn {
                parts += 1;
            }
        }
        score.iou_sum += best.1;
        if best.1 > MATCH_IOU {
            score.found += 1;
            matches.push(SegmentMatch {
                object: g,
                segment: best.0,
                iou: best.1,
            });
        }
        score.over_segmented += usize::from(parts >= 2);
    }
    for &s in seg_size.keys() {
        let held = inter
            .range((s, 0)..=(s, u16::MAX))
            .filter(|((_, g), i)| obj_size.get(g).is_some_and(|&gn| 2 * **i >= gn))
            .count();
        score.under_segmented += usize::from(held >= 2);
    }
    (score, matches)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn counts_matches_splits_and_merges() {
        // Truth: objects 1 (cols 0–3), 2 (cols 4–5), 3 (cols 6–7) on one 8-pixel row, twice.
        let truth = LabelImage::from_data(8, 2, [1, 1, 1, 1, 2, 2, 3, 3].repeat(2)).unwrap();
        // Segments: object 1 split in two, objects 2 and 3 merged into segment 9.
        let seg = LabelImage::from_data(8, 2, [5, 5, 6, 6, 9, 9, 9, 9].repeat(2)).unwrap();
        let (s, m) = score_frame(&seg, &truth, 1);
        assert_eq!((s.objects, s.segments, s.found), (3, 3, 0));
        assert_eq!((s.over_segmented, s.under_segmented), (1, 1));
        assert!(m.is_empty());
        assert!((s.mean_iou() - (0.5 + 0.5 + 0.5) / 3.0).abs() < 1e-12);
        // A perfect segmentation.
        let (p, m) = score_frame(&truth, &truth, 1);
        assert_eq!((p.found, p.over_segmented, p.under_segmented), (3, 0, 0));
        assert!((p.precision() - 1.0).abs() < 1e-12 && (p.recall() - 1.0).abs() < 1e-12);
        assert_eq!(
            m[1],
            SegmentMatch {
                object: 2,
                segment: 2,
                iou: 1.0
            }
        );
        // Objects below min_pixels are not counted.
        assert_eq!(score_frame(&truth, &truth, 5).0.objects, 1);
    }
}
