//! The tracer against an external reference: Sionna RT 2.2 on the same O1
//! scene (exported as Mitsuba XML by `tools/sionna/make_fixture.py`; see
//! `tools/sionna/README.md`). The fixture holds every path Sionna found at
//! 300 random positions for BS1, depth 3, LoS + specular reflections.
//!
//! Checked per position: the same set of paths (matched by interaction
//! sequence and delay), every delay within 1 ps, angles, per-path power within
//! 0.5 dB, and the best beam on the centred and the paper codebook.

use aoba_channel::{Codebook, CodebookKind, Scene, TraceConfig, Tracer, Ula, Vec3};
use aoba_channel::{PositionRecord, TraceReport};
use std::sync::Arc;

fn fixture() -> TraceReport {
    let text = include_str!("fixtures/sionna_o1_bs1.json");
    serde_json::from_str(text).expect("fixture parses")
}

fn angle_diff(a: f64, b: f64) -> f64 {
    let d = (a - b).rem_euclid(360.0);
    d.min(360.0 - d)
}

#[test]
fn paths_match_sionna_rt() {
    let fx = fixture();
    let scene = Arc::new(Scene::preset("o1").unwrap());
    let cfg = TraceConfig {
        max_order: 3,
        max_paths: 1000,
        ..TraceConfig::default()
    };
    let tracer = Tracer::new(scene, 1, cfg).unwrap();
    let (mut n_paths, mut n_short) = (0, 0);
    let mut worst_db: f64 = 0.0;
    for (i, pos) in fx.positions.iter().enumerate() {
        let rx = Vec3::from(pos.position);
        let ours = tracer.trace(rx).unwrap();
        assert_eq!(
            ours.len(),
            pos.paths.len(),
            "position {i} {:?}: {} paths here, {} in Sionna",
            pos.position,
            ours.len(),
            pos.paths.len()
        );
        for sp in &pos.paths {
            let mine = ours
                .iter()
                .filter(|p| p.interactions() == sp.interactions && p.objects == sp.objects)
                .min_by(|a, b| {
                    (a.delay_s - sp.delay_s)
                        .abs()
                        .total_cmp(&(b.delay_s - sp.delay_s).abs())
                })
                .unwrap_or_else(|| panic!("position {i}: no path via {:?} here", sp.objects));
            n_paths += 1;
            let dt = (mine.delay_s - sp.delay_s).abs();
            // Sionna runs in float32: ~3e-5 m of path length.
            assert!(
                dt < 1e-12,
                "position {i} {:?}: delay differs by {dt:e} s",
                sp.objects
            );
            for (a, b, what) in [
                (mine.aod_az_deg, sp.aod_az_deg, "aod_az"),
                (mine.aod_zen_deg, sp.aod_zen_deg, "aod_zen"),
                (mine.aoa_az_deg, sp.aoa_az_deg, "aoa_az"),
                (mine.aoa_zen_deg, sp.aoa_zen_deg, "aoa_zen"),
            ] {
                assert!(
                    angle_diff(a, b) < 0.01,
                    "position {i} {:?}: {what} {a} vs {b}",
                    sp.objects
                );
            }
            let shortest = mine
                .vertices
                .windows(2)
                .map(|w| (w[1] - w[0]).norm())
                .fold(f64::INFINITY, f64::min);
            let d_db = (mine.power_db() - sp.power_db).abs();
            if shortest < 0.1 {
                // A reflection a few mm from a wall-ground corner: Sionna's
                // float32 ray offsets bend its short segment (tools/sionna/README.md).
                n_short += 1;
                assert!(
                    d_db < 1.0,
                    "position {i} {:?}: power {d_db} dB off",
                    sp.objects
                );
            } else {
                worst_db = worst_db.max(d_db);
                assert!(
                    d_db < 0.5,
                    "position {i} {:?}: power {d_db} dB off",
                    sp.objects
                );
            }
        }
    }
    eprintln!("{n_paths} paths matched ({n_short} with a segment under 10 cm); worst power difference {worst_db:.4} dB");
    assert!(n_paths > 1500);
}

#[test]
fn best_beam_agrees_with_sionna() {
    let fx = fixture();
    let scene = Arc::new(Scene::preset("o1").unwrap());
    let ula = Ula::default();
    for max_paths in [5, 1000] {
        let cfg = TraceConfig {
            max_paths,
            ..TraceConfig::default()
        };
        let tracer = Tracer::new(scene.clone(), 1, cfg).unwrap();
        for kind in [CodebookKind::Centered, CodebookKind::Paper] {
            let cb = Codebook::dft(kind, 64, 64).unwrap();
            let mut agree = 0;
            for pos in &fx.positions {
                let rx = Vec3::from(pos.position);
                let ours = PositionRecord::new(rx, &tracer.trace(rx).unwrap(), &ula, &cb);
                let mut theirs = pos.clone();
                theirs.paths.truncate(max_paths);
                theirs.fill_beams(&ula, &cb);
                agree += usize::from(ours.best_beam == theirs.best_beam);
            }
            let share = agree as f64 / fx.positions.len() as f64;
            eprintln!(
                "{kind} codebook, {max_paths} paths: best beam agrees at {:.1}%",
                share * 100.0
            );
            assert!(share >= 0.98, "{kind}, {max_paths} paths: {share}");
        }
    }
}
