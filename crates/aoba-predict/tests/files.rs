//! Model files: save -> load gives identical outputs; a config mismatch names the field;
//! damaged weights (a flipped byte, a cut) and folders without a checksum are refused
//! naming the file.

mod common;

use aoba_predict::*;
use aoba_predict::{config_diff, CONFIG_FILE, WEIGHTS_FILE};
use common::synthetic;

fn tmpdir(tag: &str) -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!("aoba-files-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

/// Trains one short epoch so BatchNorm running statistics are not at their initial values.
fn trained<C: Trainable>(cfg: &C) -> Network<C> {
    let data = synthetic(64, 2, 3, 1);
    let mut t = Trainer::<C>::new(
        cfg,
        TrainConfig {
            epochs: 1,
            lr: 1e-3,
            seed: 3,
            ..Default::default()
        },
    );
    t.fit(&mut data.source(32), None, &mut ()).unwrap();
    t.into_network()
}

#[test]
fn save_load_identical_outputs_both_models() {
    let ode_cfg = OdeLstmConfig::tracking();
    let m = trained(&ode_cfg);
    let dir = tmpdir("ode");
    save_network(&m, &dir).unwrap();
    assert!(dir.join(CONFIG_FILE).exists() && dir.join(WEIGHTS_FILE).exists());
    let loaded = load_network(&dir, &ode_cfg).unwrap();
    assert!(loaded == m, "the same weights and running statistics");
    let any = load_network_any::<OdeLstmConfig>(&dir).unwrap();
    assert_eq!(any.config(), &ode_cfg);
    assert!(any == m);
    std::fs::remove_dir_all(&dir).unwrap();

    let lstm_cfg = LstmBaselineConfig::tracking();
    let m = trained(&lstm_cfg);
    let dir = tmpdir("lstm");
    save_network(&m, &dir).unwrap();
    let loaded = load_network(&dir, &lstm_cfg).unwrap();
    assert!(loaded == m);
    // Wrong kind.
    let err = load_network(&dir, &ode_cfg).unwrap_err();
    assert!(matches!(err, ModelFileError::KindMismatch { .. }), "{err}");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn config_mismatch_names_the_fields() {
    let cfg = OdeLstmConfig::tracking();
    let m = Network::init(&cfg, 1).unwrap();
    let dir = tmpdir("mismatch");
    save_network(&m, &dir).unwrap();

    let mut other = cfg.clone();
    other.extractor.num_beams = 64;
    other.solver = OdeSolver::Rk4;
    other.extractor.conv_channels[1] = 128;
    let err = load_network(&dir, &other).unwrap_err();
    let ModelFileError::ConfigMismatch(diffs) = &err else {
        panic!("{err}")
    };
    let paths: Vec<&str> = diffs.iter().map(|d| d.path.as_str()).collect();
    assert_eq!(
        paths,
        [
            "extractor.conv_channels[1]",
            "extractor.num_beams",
            "solver"
        ]
    );
    let msg = err.to_string();
    assert!(
        msg.contains("`extractor.num_beams`: expected 64, found 11"),
        "{msg}"
    );
    assert!(
        msg.contains("`solver`: expected \"rk4\", found \"euler\""),
        "{msg}"
    );

    assert!(config_diff(&cfg, &cfg).is_empty());
    let mut shorter = cfg.clone();
    shorter.extractor.conv_channels.pop();
    let d = config_diff(&cfg, &shorter);
    assert_eq!(d.len(), 1);
    assert_eq!(d[0].path, "extractor.conv_channels");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn corrupt_weights_are_an_error_not_a_panic() {
    let cfg = OdeLstmConfig::tracking();
    let dir = tmpdir("corrupt");
    save_network(&Network::init(&cfg, 1).unwrap(), &dir).unwrap();
    std::fs::write(dir.join(WEIGHTS_FILE), b"garbage").unwrap();
    let err = load_network(&dir, &cfg).unwrap_err();
    assert!(matches!(err, ModelFileError::Truncated { .. }), "{err}");
    assert!(err.to_string().contains(WEIGHTS_FILE), "{err}");
    // Weights of another size: decoding works, applying must fail, naming the tensor.
    save_network(&Network::init(&OdeLstmConfig::scanning(), 1).unwrap(), &dir).unwrap();
    let mut cfg_file: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.join(CONFIG_FILE)).unwrap()).unwrap();
    cfg_file["config"] = serde_json::to_value(&cfg).unwrap();
    std::fs::write(
        dir.join(CONFIG_FILE),
        serde_json::to_vec(&cfg_file).unwrap(),
    )
    .unwrap();
    let err = load_network(&dir, &cfg).unwrap_err();
    assert!(matches!(err, ModelFileError::Record(_)), "{err}");
    let msg = err.to_string();
    assert!(
        msg.contains(WEIGHTS_FILE) && msg.contains("has shape"),
        "{msg}"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_flipped_byte_in_the_weights_is_a_checksum_error_naming_them() {
    let cfg = OdeLstmConfig::tracking();
    let dir = tmpdir("flip");
    save_network(&Network::init(&cfg, 1).unwrap(), &dir).unwrap();
    let path = dir.join(WEIGHTS_FILE);
    let mut bytes = std::fs::read(&path).unwrap();
    // A byte inside the tensor data: burnpack itself would read it without complaint.
    let i = bytes.len() - 100;
    bytes[i] ^= 0x01;
    std::fs::write(&path, &bytes).unwrap();
    let err = load_network(&dir, &cfg).unwrap_err();
    assert!(matches!(err, ModelFileError::Checksum { .. }), "{err}");
    let msg = err.to_string();
    assert!(msg.contains(&path.display().to_string()), "{msg}");
    assert!(msg.contains("retrain"), "{msg}");
    // Cut short: the size is checked first.
    std::fs::write(&path, &bytes[..bytes.len() / 2]).unwrap();
    let err = load_network_any::<OdeLstmConfig>(&dir).unwrap_err();
    assert!(matches!(err, ModelFileError::Truncated { .. }), "{err}");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn folders_without_a_checksum_and_invalid_configs_are_refused_naming_the_file() {
    let cfg = OdeLstmConfig::tracking();
    let dir = tmpdir("old");
    save_network(&Network::init(&cfg, 1).unwrap(), &dir).unwrap();
    let edit = |f: &dyn Fn(&mut serde_json::Value)| {
        let mut v: serde_json::Value =
            serde_json::from_slice(&std::fs::read(dir.join(CONFIG_FILE)).unwrap()).unwrap();
        f(&mut v);
        std::fs::write(dir.join(CONFIG_FILE), serde_json::to_vec(&v).unwrap()).unwrap();
    };
    // Format 1 (an older aoba): no checksum, so not trusted.
    edit(&|v| {
        v["format_version"] = 1.into();
        v.as_object_mut().unwrap().remove("weights");
    });
    let err = load_network_any::<OdeLstmConfig>(&dir).unwrap_err();
    assert!(matches!(err, ModelFileError::Version(1)), "{err}");
    assert!(err.to_string().contains("retrain"), "{err}");
    // A stored configuration out of range names config.json and the field.
    edit(&|v| {
        v["format_version"] = 2.into();
        v["config"]["extractor"]["bn_epsilon"] = (-1.0).into();
    });
    let err = load_network_any::<OdeLstmConfig>(&dir).unwrap_err();
    let msg = err.to_string();
    assert!(
        msg.contains(CONFIG_FILE) && msg.contains("bn_epsilon"),
        "{msg}"
    );
    edit(&|v| {
        v["config"]["extractor"]["bn_epsilon"] = 1e-5.into();
        v["config"]["hidden_size"] = 0.into();
    });
    let err = load_network_any::<OdeLstmConfig>(&dir).unwrap_err();
    assert!(err.to_string().contains("hidden_size"), "{err}");
    std::fs::remove_dir_all(&dir).unwrap();
}
