//! Analytic checks of the ray tracer on hand-made scenes: one wall, the
//! ground bounce, a blocked line of sight, a specular point in a gap between
//! buildings, and reciprocity.

use aoba_channel::SPEED_OF_LIGHT;
use aoba_channel::{Scene, TraceConfig, Tracer, Vec3};
use std::sync::Arc;

fn scene(buildings: &str) -> Arc<Scene> {
    let text = format!(
        r#"
name = "test"
[ground]
x = [-500.0, 500.0]
y = [-500.0, 500.0]
[[base_stations]]
id = 1
position = [0.0, 0.0, 6.0]
{buildings}
"#
    );
    Arc::new(Scene::from_toml_str(&text, "test").unwrap())
}

fn all_paths(s: &Arc<Scene>, tx: Vec3, rx: Vec3, order: usize) -> Vec<aoba_channel::Path> {
    let cfg = TraceConfig {
        max_order: order,
        max_paths: 1000,
        ..TraceConfig::default()
    };
    Tracer::from_source(s.clone(), tx, cfg).trace_all(rx)
}

const WALL: &str = r#"
[[buildings]]
name = "W"
x = [10.0, 20.0]
y = [-50.0, 50.0]
height = 30.0
"#;

#[test]
fn ground_bounce_delay_and_angles() {
    let s = scene("");
    let tx = Vec3::new(0.0, 0.0, 6.0);
    let rx = Vec3::new(40.0, 30.0, 2.0);
    let paths = all_paths(&s, tx, rx, 3);
    assert_eq!(paths.len(), 2, "LoS and one ground bounce");
    let los = paths.iter().find(|p| p.order == 0).unwrap();
    assert!((los.delay_s - (rx - tx).norm() / SPEED_OF_LIGHT).abs() < 1e-15);
    let g = paths.iter().find(|p| p.order == 1).unwrap();
    assert_eq!(g.objects, vec!["ground".to_string()]);
    let image = Vec3::new(0.0, 0.0, -6.0);
    assert!((g.length_m - (rx - image).norm()).abs() < 1e-9);
    // Specular point at 6/(6+2) of the way in the horizontal plane.
    let sp = g.vertices[1];
    assert!(sp.z.abs() < 1e-9);
    assert!((sp.x - 30.0).abs() < 1e-9 && (sp.y - 22.5).abs() < 1e-9);
    let depression = (8.0f64 / 50.0).atan().to_degrees();
    assert!((g.aod_zen_deg - (90.0 + depression)).abs() < 1e-9);
    assert!((g.aoa_zen_deg - (90.0 + depression)).abs() < 1e-9);
    assert!((g.aod_az_deg - 36.869_897_645_844_02).abs() < 1e-9);
    assert!((g.aoa_az_deg - (36.869_897_645_844_02 - 180.0)).abs() < 1e-9);
    // Free-space amplitude of LoS: lambda / (4 pi d), phase -2 pi d / lambda.
    let lambda = SPEED_OF_LIGHT / 28e9;
    let d = (rx - tx).norm();
    let want = num_complex::Complex64::from_polar(
        lambda / (4.0 * std::f64::consts::PI * d),
        -2.0 * std::f64::consts::PI * d / lambda,
    );
    assert!((los.gain - want).norm() < 1e-12 * want.norm().max(1.0));
    // The ground reflection is weaker than LoS but not by more than ~20 dB.
    assert!(g.power_db() < los.power_db() && g.power_db() > los.power_db() - 20.0);
}

#[test]
fn one_wall_specular_point_and_delay() {
    let s = scene(WALL);
    let tx = Vec3::new(0.0, 0.0, 6.0);
    let rx = Vec3::new(0.0, 20.0, 2.0);
    let paths = all_paths(&s, tx, rx, 1);
    let wall: Vec<_> = paths.iter().filter(|p| p.objects == ["W"]).collect();
    assert_eq!(wall.len(), 1);
    let p = wall[0];
    // Image of tx in x = 10 is (20, 0, 6).
    let image = Vec3::new(20.0, 0.0, 6.0);
    assert!((p.delay_s - (rx - image).norm() / SPEED_OF_LIGHT).abs() < 1e-15);
    let sp = p.vertices[1];
    assert!((sp.x - 10.0).abs() < 1e-9 && (sp.y - 10.0).abs() < 1e-9 && (sp.z - 4.0).abs() < 1e-9);
    assert!((p.aod_az_deg - 45.0).abs() < 1e-9);
    assert!((p.aoa_az_deg - (-45.0)).abs() < 1e-9);
    // Order 2 adds one wall+ground path: the two reflections commute, and
    // the unfolded line crosses the ground on exactly one of its segments.
    let paths2 = all_paths(&s, tx, rx, 2);
    let wg: Vec<_> = paths2.iter().filter(|p| p.order == 2).collect();
    assert_eq!(wg.len(), 1, "{wg:?}");
    let image2 = Vec3::new(20.0, 0.0, -6.0);
    for p in wg {
        assert!((p.length_m - (rx - image2).norm()).abs() < 1e-9);
    }
}

#[test]
fn blocked_line_of_sight() {
    let s = scene(WALL);
    let tx = Vec3::new(0.0, 0.0, 6.0);
    let rx = Vec3::new(30.0, 0.0, 2.0);
    let paths = all_paths(&s, tx, rx, 3);
    assert!(
        paths.iter().all(|p| p.order > 0),
        "LoS goes through the building"
    );
    // Over the roof it is visible again.
    let rx_high = Vec3::new(30.0, 0.0, 40.0);
    let tx_high = Vec3::new(0.0, 0.0, 40.0);
    let paths = all_paths(&s, tx_high, rx_high, 1);
    assert!(paths.iter().any(|p| p.order == 0));
    assert!(
        paths
            .iter()
            .any(|p| p.objects == ["W"]
                && (p.vertices[1] - Vec3::new(15.0, 0.0, 30.0)).norm() < 1e-9),
        "roof bounce"
    );
}

#[test]
fn specular_point_in_a_gap_gives_no_path() {
    // Two walls along x = 10 with a gap for y in (5, 15).
    let s = scene(
        r#"
[[buildings]]
name = "A"
x = [10.0, 20.0]
y = [-50.0, 5.0]
height = 30.0
[[buildings]]
name = "B"
x = [10.0, 20.0]
y = [15.0, 60.0]
height = 30.0
"#,
    );
    let tx = Vec3::new(0.0, 0.0, 6.0);
    // Specular point would be at y = 10: in the gap.
    let rx = Vec3::new(0.0, 20.0, 6.0);
    let paths = all_paths(&s, tx, rx, 1);
    assert!(
        paths
            .iter()
            .all(|p| p.objects.is_empty() || p.objects == ["ground"]),
        "{paths:?}"
    );
    // Moving the receiver so the point falls on B gives the wall path back.
    let rx2 = Vec3::new(0.0, 40.0, 6.0);
    let paths = all_paths(&s, tx, rx2, 1);
    assert!(paths.iter().any(|p| p.objects == ["B"]));
}

#[test]
fn reciprocity_of_delays() {
    let s = Arc::new(Scene::preset("o1").unwrap());
    let a = Vec3::new(235.5, 389.5, 6.0);
    for b in [
        Vec3::new(250.0, 420.0, 2.0),
        Vec3::new(270.0, 330.0, 2.0),
        Vec3::new(245.0, 460.0, 2.0),
    ] {
        let fwd = all_paths(&s, a, b, 3);
        let back = all_paths(&s, b, a, 3);
        assert!(!fwd.is_empty());
        let mut d1: Vec<f64> = fwd.iter().map(|p| p.delay_s).collect();
        let mut d2: Vec<f64> = back.iter().map(|p| p.delay_s).collect();
        d1.sort_by(f64::total_cmp);
        d2.sort_by(f64::total_cmp);
        assert_eq!(d1.len(), d2.len());
        for (x, y) in d1.iter().zip(&d2) {
            assert!((x - y).abs() < 1e-15);
        }
        // Powers are reciprocal too (same polarisation at both ends).
        let mut p1: Vec<f64> = fwd.iter().map(|p| p.power_db()).collect();
        let mut p2: Vec<f64> = back.iter().map(|p| p.power_db()).collect();
        p1.sort_by(f64::total_cmp);
        p2.sort_by(f64::total_cmp);
        for (x, y) in p1.iter().zip(&p2) {
            assert!((x - y).abs() < 1e-6);
        }
    }
}

#[test]
fn o1_tree_and_trace_are_sane() {
    let s = Arc::new(Scene::preset("o1").unwrap());
    let t = Tracer::new(s, 1, TraceConfig::default()).unwrap();
    let t0 = std::time::Instant::now();
    let mut n = 0;
    let mut total = 0;
    for i in 0..200 {
        let rx = Vec3::new(
            240.0 + (i % 20) as f64 * 1.7,
            315.0 + (i / 20) as f64 * 15.0,
            2.0,
        );
        let p = t.trace(rx).unwrap();
        total += p.len();
        n += 1;
        assert!(p.len() <= 5);
        assert!(p.windows(2).all(|w| w[0].power_db() >= w[1].power_db()));
    }
    eprintln!(
        "tree {} nodes, {} positions, mean paths {}, {:?}",
        t.tree_size(),
        n,
        total as f64 / n as f64,
        t0.elapsed()
    );
}
