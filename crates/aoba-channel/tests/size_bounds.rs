//! Regression tests of the size bounds checked before work or memory is
//! spent: files read with a cap (a scene or positions file that is a link to
//! `/dev/zero`, a scene TOML of far more buildings than the limit), `.npz`
//! members read only to the length their npy header promises, and the
//! tracer's building limit at each reflection order.

mod alloc_track;
mod common;

use aoba_channel::limits::{
    max_buildings_for_order, MAX_BUILDINGS, MAX_POSITIONS_FILE_BYTES, MAX_SCENE_TOML_BYTES,
};
use aoba_channel::{read_positions_csv, NpzFile, Scene, TraceConfig, Tracer};
use common::{npy_bytes, npz_bytes, scratch};
use std::sync::Arc;

/// A box scene of `n` buildings of 20 m x 20 m on a grid, one base station.
fn grid_scene(n: usize) -> String {
    let side = (n as f64).sqrt().ceil() as usize;
    let extent = side * 30 + 20;
    let mut out = format!(
        "name = \"grid\"\n[ground]\nz = 0.0\nmaterial = \"concrete\"\n\
         x = [0.0, {extent}.0]\ny = [0.0, {extent}.0]\n\
         [[materials]]\nname = \"concrete\"\na = 5.24\nb = 0.0\nc = 0.0462\nd = 0.7822\n\
         [[base_stations]]\nid = 1\nposition = [5.0, 5.0, 6.0]\n"
    );
    for i in 0..n {
        let (r, c) = (i / side, i % side);
        let (x, y) = (20 + c * 30, 20 + r * 30);
        out.push_str(&format!(
            "[[buildings]]\nname = \"b{i}\"\nx = [{x}.0, {}.0]\ny = [{y}.0, {}.0]\nheight = 10.0\n",
            x + 20,
            y + 20
        ));
    }
    out
}

#[cfg(unix)]
#[test]
fn scene_and_positions_files_linked_to_dev_zero_are_refused() {
    // Regression: both were read until memory ran out.
    let tmp = scratch("dev-zero");
    let scene = tmp.path().join("scene.toml");
    std::os::unix::fs::symlink("/dev/zero", &scene).unwrap();
    let e = Scene::from_file(&scene).unwrap_err().to_string();
    assert!(
        e.contains("scene.toml")
            && e.contains(&format!(
                "more than the limit of {MAX_SCENE_TOML_BYTES} bytes for a scene file"
            )),
        "{e}"
    );
    let positions = tmp.path().join("positions.csv");
    std::os::unix::fs::symlink("/dev/zero", &positions).unwrap();
    let e = read_positions_csv(&positions).unwrap_err().to_string();
    assert!(
        e.contains("positions.csv")
            && e.contains(&format!(
                "more than the limit of {MAX_POSITIONS_FILE_BYTES} bytes for a positions file"
            )),
        "{e}"
    );
}

#[test]
fn a_scene_of_far_too_many_buildings_is_refused_by_its_size_before_parsing() {
    // Regression: a scene TOML of 1e6 buildings peaked at 4.26 GB while it
    // was parsed, before the building limit refused it. Just enough small
    // buildings to pass the byte cap: refused by the size, unparsed.
    let one = grid_scene(1).len();
    let n = (MAX_SCENE_TOML_BYTES as usize / 90).max(10 * MAX_BUILDINGS);
    let text = grid_scene(n);
    assert!(
        text.len() as u64 > MAX_SCENE_TOML_BYTES,
        "{} {one}",
        text.len()
    );
    let tmp = scratch("many-buildings");
    let path = tmp.path().join("many.toml");
    std::fs::write(&path, &text).unwrap();
    let (e, largest) = alloc_track::largest_allocation(|| Scene::from_file(&path));
    let e = e.unwrap_err().to_string();
    assert!(
        e.contains("many.toml") && e.contains("bytes for a scene file"),
        "{e}"
    );
    assert!(largest < 1 << 20, "allocated {largest} bytes at once");
    // A scene at the building limit fits the cap.
    assert!((grid_scene(MAX_BUILDINGS).len() as u64) < MAX_SCENE_TOML_BYTES);
}

#[test]
fn an_npz_member_inflating_beyond_its_header_is_cut_off() {
    // Regression: a member whose deflate stream inflates 1000:1 (within the
    // zip ratio) was read whole, 4.9 GB for a 5 MB file. Here the header
    // promises 2 doubles, the stream holds 8 MiB.
    let member = npy_bytes("<f8", "(2,)", &vec![0u8; 8 << 20]);
    let tmp = scratch("npz-inflate");
    let path = tmp.path().join("bomb.npz");
    std::fs::write(&path, npz_bytes(&[("a.npy", &member)], true)).unwrap();
    assert!(std::fs::metadata(&path).unwrap().len() < 64 << 10);
    let mut z = NpzFile::open(&path).unwrap();
    let (e, largest) = alloc_track::largest_allocation(|| z.read::<f64>("a"));
    let e = e.unwrap_err().to_string();
    assert!(
        e.contains("bomb.npz (member `a`)")
            && e.contains("its npy header's shape and dtype make 144"),
        "{e}"
    );
    assert!(largest < 1 << 20, "allocated {largest} bytes at once");
    // The same member at its promised length reads.
    let good = npy_bytes("<f8", "(2,)", &[0u8; 16]);
    std::fs::write(&path, npz_bytes(&[("a.npy", &good)], true)).unwrap();
    let a = NpzFile::open(&path).unwrap().read::<f64>("a").unwrap();
    assert_eq!(a.shape(), &[2]);
}

#[test]
fn an_npz_member_of_a_huge_promised_shape_is_refused_before_reading() {
    let member = npy_bytes("<f8", "(4000000000, 2)", &[0u8; 16]);
    let tmp = scratch("npz-huge");
    let path = tmp.path().join("huge.npz");
    std::fs::write(&path, npz_bytes(&[("a.npy", &member)], false)).unwrap();
    let mut z = NpzFile::open(&path).unwrap();
    let e = z.read::<f64>("a").unwrap_err().to_string();
    assert!(e.contains("more than the limit of"), "{e}");
}

#[test]
fn the_building_limit_of_the_tracer_falls_with_the_reflection_order() {
    // Regression: a scene of the allowed 10,000 buildings ran over 120 s at
    // order 2 with no output.
    let n = max_buildings_for_order(2) + 1;
    let scene = Arc::new(Scene::from_toml_str(&grid_scene(n), "grid.toml").unwrap());
    let order = |max_order| TraceConfig {
        max_order,
        ..TraceConfig::default()
    };
    let e = Tracer::new(scene.clone(), 1, order(2))
        .err()
        .unwrap()
        .to_string();
    assert!(
        e.contains(&format!(
            "{n} buildings, more than the {} the tracer takes at reflection order 2",
            max_buildings_for_order(2)
        )) && e.contains("--max-order"),
        "{e}"
    );
    assert!(Tracer::new(scene, 1, order(1)).is_ok());
    let o1 = Arc::new(Scene::preset("o1").unwrap());
    assert!(Tracer::new(o1, 1, order(6)).is_ok());
}
