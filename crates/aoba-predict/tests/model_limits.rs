//! Regression tests of the bounds checked before a model folder is loaded: a
//! `config.json` whose sizes are huge is refused (naming the file, the field and the
//! value) before anything is allocated, the weights it implies are checked against
//! `weights.bpk`'s length, and `config.json`, `weights.bpk` and `protocol.json` are
//! read with a cap (a link to `/dev/zero` is refused, not read until memory runs out).

// aoba-channel's counting allocator, shared rather than copied.
#[path = "../../aoba-channel/tests/alloc_track/mod.rs"]
mod alloc_track;

use aoba_predict::bridge::{ModelDir, ModelKind, ModelRecipe, Preset, ProtocolFile};
use aoba_predict::{
    load_network_any, save_network, LstmBaselineConfig, Network, OdeLstmConfig, CONFIG_FILE,
    MAX_CONFIG_BYTES, WEIGHTS_FILE,
};
use serde_json::Value;
use std::path::{Path, PathBuf};

/// A fresh scratch folder for one test; removed when dropped.
struct Scratch(PathBuf);

impl Scratch {
    fn new(name: &str) -> Self {
        let p = std::env::temp_dir().join(format!("aoba-limits-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&p);
        std::fs::create_dir_all(&p).unwrap();
        Self(p)
    }
}

impl Drop for Scratch {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

/// A complete model folder of the paper's tracking ODE-LSTM in `dir`.
fn model_folder(dir: &Path) {
    let recipe = ModelRecipe::new(ModelKind::Track, Preset::Paper);
    let aoba_predict::bridge::ModelConfig::OdeLstm(c) = recipe.config() else {
        panic!("a tracking recipe builds an ODE-LSTM");
    };
    save_network(&Network::init(&c, 1).unwrap(), dir).unwrap();
    ProtocolFile::of(&recipe, &[10.0]).write(dir).unwrap();
    ModelDir::load(dir).unwrap();
}

/// Sets `config.<path>` (dotted) of `dir/config.json` to `value`.
fn edit_config(dir: &Path, path: &str, value: Value) {
    let file = dir.join(CONFIG_FILE);
    let mut doc: Value = serde_json::from_slice(&std::fs::read(&file).unwrap()).unwrap();
    let mut at = &mut doc["config"];
    for key in path.split('.') {
        at = match key.parse::<usize>() {
            Ok(i) => &mut at[i],
            Err(_) => &mut at[key],
        };
    }
    *at = value;
    std::fs::write(&file, serde_json::to_vec_pretty(&doc).unwrap()).unwrap();
}

#[test]
fn huge_sizes_in_config_json_are_refused_naming_file_field_and_value() {
    // Regression: hidden_size 1e9 panicked with `capacity overflow` (a PanicException
    // in Python); 1e5, ode_hidden_size 1e8, conv_channels [1e6, 1e6], num_beams 1e9,
    // pooling.features 1e10 and padding 1e12 aborted ("memory allocation of
    // 160102400000 bytes failed").
    let cases: [(&str, Value, &str); 8] = [
        (
            "hidden_size",
            1_000_000_000u64.into(),
            "`hidden_size` = 1000000000",
        ),
        ("hidden_size", 100_000u64.into(), "`hidden_size` = 100000"),
        (
            "ode_hidden_size",
            100_000_000u64.into(),
            "`ode_hidden_size` = 100000000",
        ),
        (
            "extractor.conv_channels",
            serde_json::json!([1_000_000, 1_000_000]),
            "`conv_channels[0]` = 1000000",
        ),
        (
            "extractor.num_beams",
            1_000_000_000u64.into(),
            "`num_beams` = 1000000000",
        ),
        (
            "extractor.pooling",
            serde_json::json!({"kind": "flatten", "features": 10_000_000_000u64}),
            "`pooling.features` = 10000000000",
        ),
        (
            "extractor.padding",
            1_000_000_000_000u64.into(),
            "`padding` = 1000000000000",
        ),
        (
            "extractor.kernel",
            u64::MAX.into(),
            "`kernel` = 18446744073709551615",
        ),
    ];
    for (field, value, expected) in cases {
        let tmp = Scratch::new("huge");
        model_folder(&tmp.0);
        edit_config(&tmp.0, field, value);
        let (r, largest) = alloc_track::largest_allocation(|| ModelDir::load(&tmp.0));
        let e = r.err().unwrap().to_string();
        assert!(
            e.contains(&tmp.0.join(CONFIG_FILE).display().to_string())
                && e.contains(expected)
                && e.contains("largest accepted"),
            "{field}: {e}"
        );
        assert!(
            largest < 1 << 20,
            "{field}: allocated {largest} bytes at once"
        );
    }
}

#[test]
fn sizes_within_bounds_that_the_weights_file_cannot_hold_are_refused_before_building() {
    // Regression: hidden_size 10000 took 3.2 GB before the shape error; a size within
    // its bound but far from the weights file's is refused by the file's length.
    let tmp = Scratch::new("implied");
    model_folder(&tmp.0);
    edit_config(&tmp.0, "hidden_size", 2048u64.into());
    let (r, largest) =
        alloc_track::largest_allocation(|| load_network_any::<OdeLstmConfig>(&tmp.0));
    let e = r.err().unwrap().to_string();
    let weights = tmp.0.join(WEIGHTS_FILE).display().to_string();
    assert!(
        e.contains(&weights)
            && e.contains("but the model of config.json holds")
            && e.contains("do not belong together"),
        "{e}"
    );
    assert!(largest < 1 << 20, "allocated {largest} bytes at once");
    // Together too many weights, each size within its bound.
    edit_config(&tmp.0, "hidden_size", 4096u64.into());
    let e = load_network_any::<OdeLstmConfig>(&tmp.0)
        .err()
        .unwrap()
        .to_string();
    assert!(e.contains("more than the limit of 67108864"), "{e}");
    // The wrong kind of file for the kind of model: still an error, not a panic.
    let e = load_network_any::<LstmBaselineConfig>(&tmp.0)
        .err()
        .unwrap()
        .to_string();
    assert!(e.contains("kind mismatch"), "{e}");
}

#[cfg(unix)]
#[test]
fn model_files_linked_to_dev_zero_are_refused() {
    // Regression: each was read until memory ran out.
    for (file, what) in [
        (
            CONFIG_FILE,
            format!("limit of {MAX_CONFIG_BYTES} bytes for a model configuration"),
        ),
        (WEIGHTS_FILE, "0 bytes where".to_string()),
        (
            "protocol.json",
            format!("limit of {MAX_CONFIG_BYTES} bytes for a protocol description"),
        ),
    ] {
        let tmp = Scratch::new("zero");
        model_folder(&tmp.0);
        let path = tmp.0.join(file);
        std::fs::remove_file(&path).unwrap();
        std::os::unix::fs::symlink("/dev/zero", &path).unwrap();
        let e = ModelDir::load(&tmp.0).err().unwrap().to_string();
        assert!(
            e.contains(&path.display().to_string()) && e.contains(&what),
            "{file}: {e}"
        );
    }
}

#[test]
fn a_config_json_longer_than_the_cap_is_refused_unread() {
    let tmp = Scratch::new("long");
    model_folder(&tmp.0);
    let f = std::fs::OpenOptions::new()
        .append(true)
        .open(tmp.0.join(CONFIG_FILE))
        .unwrap();
    f.set_len(MAX_CONFIG_BYTES + 1).unwrap();
    let e = ModelDir::load(&tmp.0).err().unwrap().to_string();
    assert!(e.contains("more than the limit of"), "{e}");
}

#[test]
fn from_bytes_refuses_too_few_bytes_before_building_the_network() {
    let mut c = OdeLstmConfig::tracking();
    c.hidden_size = 2048;
    let (r, largest) = alloc_track::largest_allocation(|| Network::from_bytes(&c, vec![0u8; 1000]));
    let e = r.err().unwrap().to_string();
    assert!(
        e.contains("1000 bytes cannot hold the") && e.contains("weights of this configuration"),
        "{e}"
    );
    assert!(largest < 1 << 20, "allocated {largest} bytes at once");
}
