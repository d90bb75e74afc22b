//! The horizontal depth map (Eq. 1, Eq. 20) the simulated stereo camera of the hybrid-map
//! paper measures: the scene's slice at sensor height, with the depth noise σ_z = z²·σ_d/(f·b)
//! of [`StereoConfig`] and a seeded drop-out for pixels without texture ("null data",
//! Sec. 3.1.1).

use objloc_core::Se2;
use objloc_core::rng::{label, stream};
use objloc_hybrid::stereo::StereoConfig;
use objloc_render::{ScanConfig, Scene, render_scan};
use objloc_scanmatch::DepthMap360;
use rand::RngExt;
use rand_distr::StandardNormal;

/// Sub-stream of [`label::SENSOR`] for the stereo horizontal depth map.
const SCAN_NOISE_STREAM: u64 = 101;

/// The horizontal depth map (Eq. 1) the stereo camera measures from the robot at `pose`:
/// the exact ranges of the scene's slice at sensor height, each perturbed by N(0, σ_z(z)²)
/// and dropped with probability `scan_dropout`, from the stream `(seed, SENSOR, 101)`.
#[must_use]
pub fn horizontal_depth_map(
    scene: &Scene,
    pose: Se2,
    stereo: &StereoConfig,
    seed: u64,
) -> DepthMap360 {
    let config = ScanConfig {
        bins: 360,
        height: stereo.height_m,
        min_range: 0.0,
        max_range: f64::INFINITY,
        dropout: 0.0,
        range_sigma: 0.0,
    };
    let exact = render_scan(scene, pose, &config, seed);
    let mut rng = stream(seed, &[label::SENSOR, SCAN_NOISE_STREAM]);
    let ranges: Vec<Option<f64>> = exact
        .ranges
        .iter()
        .map(|r| {
            let noise: f64 = rng.sample(StandardNormal);
            let dropped = rng.random::<f64>() < stereo.scan_dropout;
            let r = (*r)?;
            let measured = r + stereo.depth_sigma(r) * noise;
            let in_range = r >= stereo.min_range_m && r <= stereo.max_range_m;
            (in_range && !dropped && measured > 0.0).then_some(measured)
        })
        .collect();
    DepthMap360::from_ranges(&ranges)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_room_scan_sees_the_walls_at_their_distance() {
        let scene = Scene::room(6.0, 4.0, 2.5);
        let stereo = StereoConfig::default().noiseless();
        let map = horizontal_depth_map(&scene, Se2::new(0.0, 0.0, 0.0), &stereo, 1);
        assert!((map.get(0).unwrap() - 3.0).abs() < 1e-9);
        assert!((map.get(90).unwrap() - 2.0).abs() < 1e-9);
        assert_eq!(map.valid_count(), 360);
        let noisy = horizontal_depth_map(&scene, Se2::IDENTITY, &StereoConfig::default(), 1);
        assert!(noisy.valid_count() < 360 && noisy.valid_count() > 280);
    }
}
