//! Helpers of the integration tests: scratch folders, hand-made `.npy`
//! bytes and `.npz` files, and small DeepMIMO v4 scenario folders.
#![allow(dead_code)]

use ndarray::Array2;
use ndarray_npy::NpzWriter;
use std::io::Write;
use std::path::Path;

/// A fresh, empty scratch folder for one test, `aoba-NAME-*` under the temporary
/// directory; removed with everything in it when dropped.
pub fn scratch(name: &str) -> tempfile::TempDir {
    tempfile::Builder::new()
        .prefix(&format!("aoba-{name}-"))
        .tempdir()
        .unwrap()
}

/// The bytes of an npy v1 member with header `descr`, `shape` and `data`.
pub fn npy_bytes(descr: &str, shape: &str, data: &[u8]) -> Vec<u8> {
    let dict = format!("{{'descr': '{descr}', 'fortran_order': False, 'shape': {shape}, }}");
    let mut h = dict.into_bytes();
    while (10 + h.len() + 1) % 64 != 0 {
        h.push(b' ');
    }
    h.push(b'\n');
    let mut out = b"\x93NUMPY\x01\x00".to_vec();
    out.extend((h.len() as u16).to_le_bytes());
    out.extend(h);
    out.extend(data);
    out
}

/// Write an `.npz` holding one stored (uncompressed) member.
pub fn write_npz_member(path: &Path, member: &str, bytes: &[u8]) {
    std::fs::write(path, npz_bytes(&[(member, bytes)], false)).unwrap();
}

/// The bytes of a zip of `members` (stored, or deflated when `deflate`).
pub fn npz_bytes(members: &[(&str, &[u8])], deflate: bool) -> Vec<u8> {
    let mut z = zip::ZipWriter::new(std::io::Cursor::new(Vec::new()));
    let method = if deflate {
        zip::CompressionMethod::Deflated
    } else {
        zip::CompressionMethod::Stored
    };
    let opts = zip::write::SimpleFileOptions::default().compression_method(method);
    for (name, bytes) in members {
        z.start_file(*name, opts).unwrap();
        z.write_all(bytes).unwrap();
    }
    z.finish().unwrap().into_inner()
}

fn write_matrix(dir: &Path, name: &str, a: &Array2<f64>) {
    let f = std::fs::File::create(dir.join(format!("{name}_t001_tx000_r000.npz"))).unwrap();
    let mut w = NpzWriter::new(f);
    w.add_array(name, a).unwrap();
    w.finish().unwrap();
}

/// A DeepMIMO v4 folder with users at `users` and `paths` paths each
/// (user u, path k: power -80 - 6k - u dBW, LoS first).
pub fn write_scenario(dir: &Path, users: &[[f64; 3]], paths: usize) {
    let n = users.len();
    let flat: Vec<f64> = users.iter().flatten().copied().collect();
    write_matrix(
        dir,
        "rx_pos",
        &Array2::from_shape_vec((n, 3), flat).unwrap(),
    );
    let m = |f: &dyn Fn(usize, usize) -> f64| Array2::from_shape_fn((n, paths), |(u, k)| f(u, k));
    write_matrix(dir, "power", &m(&|u, k| -80.0 - 6.0 * k as f64 - u as f64));
    write_matrix(dir, "phase", &m(&|u, k| 30.0 * k as f64 + 7.0 * u as f64));
    write_matrix(dir, "aod_az", &m(&|_, k| -40.0 + 10.0 * k as f64));
    write_matrix(dir, "aod_el", &m(&|_, k| 90.0 + 2.0 * k as f64));
    write_matrix(dir, "delay", &m(&|_, k| 1e-6 + 1e-8 * k as f64));
    write_matrix(dir, "inter", &m(&|_, k| k as f64));
}
