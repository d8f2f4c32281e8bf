//! Fuzzing a model folder's `config.json` and `protocol.json` with proptest (fixed
//! seed, bounded cases): each case sets one to four fields of a valid file to a hostile
//! value (huge, negative, fractional, null, a string, an array, an object; JSON has no
//! NaN, serde_json writes it as null) and loads the folder. The property: loading
//! returns `Ok` or an error, never panics, and never asks for more than 64 MiB in one
//! allocation (a counting allocator checks; a request over 4 GiB is refused).

// aoba-channel's counting allocator, shared rather than copied.
#[path = "../../aoba-channel/tests/alloc_track/mod.rs"]
mod alloc_track;

use aoba_predict::bridge::{ModelDir, ModelKind, ModelRecipe, Preset, ProtocolFile};
use aoba_predict::{save_network, Network, CONFIG_FILE, WEIGHTS_FILE};
use proptest::prelude::*;
use proptest::test_runner::{Config, RngSeed};
use serde_json::Value;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};

/// Most bytes one allocation of a load may take: the files are a few hundred KiB.
const MOST_AT_ONCE: usize = 64 << 20;

fn config(cases: u32) -> Config {
    Config {
        cases,
        rng_seed: RngSeed::Fixed(29),
        failure_persistence: None,
        max_shrink_iters: 128,
        ..Config::default()
    }
}

/// A fresh folder for one case under the test's scratch root.
fn case_dir(root: &Path) -> PathBuf {
    static CASE: AtomicUsize = AtomicUsize::new(0);
    let d = root.join(format!("case{}", CASE.fetch_add(1, Ordering::Relaxed)));
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// A complete model folder of `kind` (paper preset) in `dir`.
fn model_folder(dir: &Path, kind: ModelKind) {
    let recipe = ModelRecipe::new(kind, Preset::Paper);
    match recipe.config() {
        aoba_predict::bridge::ModelConfig::OdeLstm(c) => {
            save_network(&Network::init(&c, 1).unwrap(), dir).unwrap()
        }
        aoba_predict::bridge::ModelConfig::Lstm(c) => {
            save_network(&Network::init(&c, 1).unwrap(), dir).unwrap()
        }
    }
    ProtocolFile::of(&recipe, &[10.0]).write(dir).unwrap();
    ModelDir::load(dir).unwrap();
}

/// Paths (object keys and array indices) of every leaf of `v`.
fn leaves(v: &Value, at: Vec<String>, out: &mut Vec<Vec<String>>) {
    match v {
        Value::Object(m) if !m.is_empty() => {
            for (k, x) in m {
                let mut p = at.clone();
                p.push(k.clone());
                leaves(x, p, out);
            }
        }
        Value::Array(a) if !a.is_empty() => {
            for (i, x) in a.iter().enumerate() {
                let mut p = at.clone();
                p.push(i.to_string());
                leaves(x, p, out);
            }
        }
        _ => out.push(at),
    }
}

fn at_mut<'a>(v: &'a mut Value, path: &[String]) -> &'a mut Value {
    path.iter().fold(v, |v, k| match v {
        Value::Array(a) => &mut a[k.parse::<usize>().unwrap()],
        other => &mut other[k.as_str()],
    })
}

/// Hostile JSON values.
fn hostile() -> impl Strategy<Value = Value> {
    prop_oneof![
        3 => prop::sample::select(vec![
            Value::from(0u64),
            Value::from(1_000_000_000u64),
            Value::from(100_000u64),
            Value::from(1_000_000_000_000u64),
            Value::from(u64::MAX),
            Value::from(u32::MAX as u64 + 1),
            Value::from(-1i64),
            Value::from(i64::MIN),
            Value::from(1e308),
            Value::from(-0.5),
            Value::from(0.5),
            Value::from(1e-320),
            Value::Null,
            Value::from(true),
            Value::from("NaN"),
            Value::from("inf"),
            Value::from(""),
            serde_json::json!([]),
            serde_json::json!([1_000_000, 1_000_000]),
            serde_json::json!({}),
            serde_json::json!({"kind": "flatten", "features": 10_000_000_000u64}),
        ]),
        1 => any::<i64>().prop_map(Value::from),
        1 => any::<u32>().prop_map(Value::from),
        1 => any::<f64>().prop_map(|f| serde_json::Number::from_f64(f).map_or(Value::Null, Value::Number)),
    ]
}

/// Mutations: (index of a leaf, value).
fn mutations() -> impl Strategy<Value = Vec<(prop::sample::Index, Value)>> {
    prop::collection::vec((any::<prop::sample::Index>(), hostile()), 1..=4)
}

/// Applies `muts` to `file` (a JSON document) and returns the new text.
fn mutate(file: &Path, muts: &[(prop::sample::Index, Value)]) -> Vec<u8> {
    let mut doc: Value = serde_json::from_slice(&std::fs::read(file).unwrap()).unwrap();
    for (index, value) in muts {
        let mut all = Vec::new();
        leaves(&doc, Vec::new(), &mut all);
        let path = index.get(&all).clone();
        *at_mut(&mut doc, &path) = value.clone();
    }
    serde_json::to_vec_pretty(&doc).unwrap()
}

/// Loads `dir`, checking the allocation bound; returns the error text, if any.
fn load_checked(dir: &Path) -> Option<String> {
    let (r, largest) = alloc_track::largest_allocation(|| ModelDir::load(dir));
    assert!(largest <= MOST_AT_ONCE, "one allocation of {largest} bytes");
    r.err().map(|e| e.to_string())
}

fn scratch(name: &str) -> PathBuf {
    let p = std::env::temp_dir().join(format!("aoba-fuzz-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&p);
    std::fs::create_dir_all(&p).unwrap();
    p
}

/// Copies the three files of the template folder `from` into `to`.
fn copy_folder(from: &Path, to: &Path) {
    for f in [
        CONFIG_FILE,
        WEIGHTS_FILE,
        aoba_predict::bridge::PROTOCOL_FILE,
    ] {
        std::fs::copy(from.join(f), to.join(f)).unwrap();
    }
}

#[test]
fn hostile_config_json_fields_give_an_error_never_a_panic_or_a_huge_allocation() {
    let root = scratch("config");
    let templates = [ModelKind::Track, ModelKind::Lstm].map(|k| {
        let d = root.join(format!("{k:?}"));
        std::fs::create_dir_all(&d).unwrap();
        model_folder(&d, k);
        d
    });
    let errors = AtomicUsize::new(0);
    proptest!(config(96), |(which in 0usize..2, muts in mutations())| {
        let dir = case_dir(&root);
        copy_folder(&templates[which], &dir);
        let text = mutate(&dir.join(CONFIG_FILE), &muts);
        std::fs::write(dir.join(CONFIG_FILE), text).unwrap();
        if let Some(e) = load_checked(&dir) {
            prop_assert!(!e.is_empty());
            errors.fetch_add(1, Ordering::Relaxed);
        }
        std::fs::remove_dir_all(&dir).unwrap();
    });
    // Nearly every hostile value is refused (a few, such as 0 for a momentum, fit).
    assert!(errors.into_inner() > 48);
    std::fs::remove_dir_all(&root).unwrap();
}

#[test]
fn hostile_protocol_json_fields_give_an_error_never_a_panic_or_a_huge_allocation() {
    let root = scratch("protocol");
    let templates = [ModelKind::Track, ModelKind::Scan].map(|k| {
        let d = root.join(format!("{k:?}"));
        std::fs::create_dir_all(&d).unwrap();
        model_folder(&d, k);
        d
    });
    let errors = AtomicUsize::new(0);
    let protocol = aoba_predict::bridge::PROTOCOL_FILE;
    proptest!(config(96), |(which in 0usize..2, muts in mutations())| {
        let dir = case_dir(&root);
        copy_folder(&templates[which], &dir);
        let text = mutate(&dir.join(protocol), &muts);
        std::fs::write(dir.join(protocol), text).unwrap();
        let (read, largest) = alloc_track::largest_allocation(|| ProtocolFile::read(&dir));
        prop_assert!(largest <= MOST_AT_ONCE, "one allocation of {} bytes", largest);
        if let Err(e) = read {
            prop_assert!(e.to_string().contains(protocol), "{}", e);
        }
        if load_checked(&dir).is_some() {
            errors.fetch_add(1, Ordering::Relaxed);
        }
        std::fs::remove_dir_all(&dir).unwrap();
    });
    assert!(errors.into_inner() > 48);
    std::fs::remove_dir_all(&root).unwrap();
}
