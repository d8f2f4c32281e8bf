//! The tracking windows through the aligner, on a synthetic two-path channel
//! whose paths sit exactly on DFT beams 10 (the stronger) and 14: one fade of
//! the stronger path at period 3 makes beam 14 the strongest for one stage.
//! The paper's window then leans towards 14, drops beam 10 and holds the wrong
//! path for the rest of the run; the default window keeps both paths.

use aoba_protocol::*;
use num_complex::Complex32;

/// Amplitudes of the two paths at period `n`.
fn amplitudes(n: usize) -> (f32, f32) {
    if n == 3 {
        (0.9, 1.0)
    } else {
        (1.0, 0.8)
    }
}

/// Power of `beam` at period `n` (the paths are constant within a period).
fn power(n: usize, beam: usize) -> f64 {
    let (a, b) = amplitudes(n);
    match beam {
        10 => (a * a) as f64,
        14 => (b * b) as f64,
        _ => 1e-6,
    }
}

struct TwoPaths;

impl Environment for TwoPaths {
    fn periods(&self) -> usize {
        10
    }
    fn beams(&self) -> usize {
        64
    }
    fn query_taus(&self, _: usize) -> Vec<f64> {
        (1..100).map(|k| k as f64 / 100.0).collect()
    }
    fn pilots(&mut self, n: usize, probed: &[usize]) -> Vec<Complex32> {
        probed
            .iter()
            .map(|&b| Complex32::new(power(n, b).sqrt() as f32, 0.0))
            .collect()
    }
    fn noise_variance(&self, _: usize) -> f64 {
        1e-9
    }
    fn data_power(&mut self, n: usize, _: usize, beam: usize) -> f64 {
        power(n, beam)
    }
}

fn run(cfg: AlignerConfig) -> RunRecord {
    let mut hold = HoldLastBeam;
    BeamAligner::new(cfg, &mut hold)
        .run(&mut TwoPaths, None)
        .expect("a run")
}

fn track_only() -> AlignerConfig {
    AlignerConfig {
        switching: SwitchingRule::None,
        ..AlignerConfig::default()
    }
}

#[test]
fn the_default_window_keeps_the_other_path_through_a_fade() {
    let paper = run(track_only().with_paper_windows());
    let ours = run(track_only());
    // Period 3's stage measures beam 14 as the strongest: both follow it there.
    assert_eq!(paper.periods[3].beams[0], 14);
    assert_eq!(ours.periods[3].beams[0], 14);
    // The paper's window for period 4 leans up from 14 and leaves beam 10 out...
    assert_eq!(paper.periods[4].probed, (12..=22).collect::<Vec<_>>());
    for p in &paper.periods[4..] {
        assert!(!p.probed.contains(&10), "{:?}", p.probed);
        assert!(p.beams.iter().all(|&b| b == 14));
    }
    // ...the default one shifts down to keep it, and the hold is back on 10.
    assert_eq!(ours.periods[4].probed, (10..=20).collect::<Vec<_>>());
    for p in &ours.periods[4..] {
        assert!(p.beams.iter().all(|&b| b == 10), "{:?}", p.probed);
    }
    // Same overhead either way.
    assert_eq!(paper.overhead(), ours.overhead());
}
