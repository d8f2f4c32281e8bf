//! Regression tests of issue 13 for the bridge: a model that fails or
//! returns NaN stops the run with an error naming its folder (it used to hold
//! the strongest beam and look fine), a codebook too small for the model is an
//! error, and `protocol.json` is validated on load, naming field, value and
//! allowed range.

use aoba_predict::bridge::{
    ModelKind, ModelRecipe, PilotView, Preset, ProtocolFile, ProtocolPredictor, PROTOCOL_FILE,
};
use aoba_predict::{ModelFileError, PredictError, Prediction, UserPredictor};
use aoba_protocol::{AlignError, AlignerConfig, BeamAligner, CandidateStrategy, Environment};
use num_complex::Complex32;
use std::path::Path;

/// A few periods of pilots peaking at beam 20 of `beams`, one query instant each.
struct Flat {
    beams: usize,
}

impl Environment for Flat {
    fn periods(&self) -> usize {
        4
    }
    fn beams(&self) -> usize {
        self.beams
    }
    fn query_taus(&self, _: usize) -> Vec<f64> {
        vec![0.5]
    }
    fn pilots(&mut self, _: usize, probed: &[usize]) -> Vec<Complex32> {
        probed
            .iter()
            .map(|&b| Complex32::new(if b == 20 { 1.0 } else { 0.1 }, 0.0))
            .collect()
    }
    fn noise_variance(&self, _: usize) -> f64 {
        1e-3
    }
    fn data_power(&mut self, _: usize, _: usize, _: usize) -> f64 {
        1.0
    }
}

/// An engine that answers NaN (or fails) from period `from` on.
struct Broken {
    beams: usize,
    nan: bool,
}

impl UserPredictor for Broken {
    fn num_beams(&self) -> usize {
        self.beams
    }
    fn predict(&self, _: &[f32], _: usize, offsets: &[f32]) -> Result<Prediction, PredictError> {
        if !self.nan {
            return Err(PredictError::Engine("engine exploded".into()));
        }
        let probs = vec![f32::NAN; offsets.len() * self.beams];
        Ok(Prediction::from_probabilities(offsets, probs, self.beams))
    }
}

fn run(engine: Broken, view: PilotView, q: usize) -> Result<(), AlignError> {
    let mut p =
        ProtocolPredictor::new(engine, view, 10, "broken").from_folder(Path::new("models/m1"));
    BeamAligner::new(AlignerConfig::default(), &mut p)
        .run(&mut Flat { beams: q }, None)
        .map(|_| ())
}

#[test]
fn a_model_with_nan_output_or_an_engine_error_stops_the_run_naming_its_folder() {
    let view = PilotView::tracking(11, CandidateStrategy::Uneven { j0: 2 });
    for (nan, needle) in [
        (true, "non-finite probabilities"),
        (false, "engine exploded"),
    ] {
        let err = run(Broken { beams: 11, nan }, view, 64).unwrap_err();
        assert!(
            matches!(err, AlignError::PredictorFailed { period: 0, .. }),
            "{err}"
        );
        let msg = err.to_string();
        assert!(msg.contains("models/m1") && msg.contains(needle), "{msg}");
    }
}

#[test]
fn a_codebook_too_small_for_the_model_is_an_error_not_a_hold() {
    let track = PilotView::tracking(11, CandidateStrategy::Even);
    for q in [1, 5] {
        let err = run(
            Broken {
                beams: 11,
                nan: true,
            },
            track,
            q,
        )
        .unwrap_err();
        assert!(err.to_string().contains(&format!("Q = {q}")), "{err}");
    }
    let scan = PilotView::scanning(64);
    let err = run(
        Broken {
            beams: 64,
            nan: true,
        },
        scan,
        32,
    )
    .unwrap_err();
    assert!(err.to_string().contains("Q = 32"), "{err}");
}

fn folder(tag: &str) -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!("aoba-protocol-file-{}-{tag}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Reads back the protocol file of a tracking model after `edit`.
fn read_edited(tag: &str, edit: impl Fn(&mut serde_json::Value)) -> Result<(), ModelFileError> {
    let dir = folder(tag);
    let recipe = ModelRecipe::new(ModelKind::Track, Preset::Refined);
    ProtocolFile::of(&recipe, &[10.0]).write(&dir).unwrap();
    let path = dir.join(PROTOCOL_FILE);
    let mut v: serde_json::Value = serde_json::from_slice(&std::fs::read(&path).unwrap()).unwrap();
    edit(&mut v);
    std::fs::write(&path, serde_json::to_vec(&v).unwrap()).unwrap();
    let result = ProtocolFile::read(&dir).map(|_| ());
    std::fs::remove_dir_all(&dir).unwrap();
    result
}

#[test]
fn protocol_files_out_of_range_name_field_value_and_range() {
    read_edited("ok", |_| {}).unwrap();
    type Edit = fn(&mut serde_json::Value);
    let cases: [(&str, Edit, &str); 5] = [
        (
            "every",
            |v| v["aligner"]["switching"] = serde_json::json!({"kind": "periodic", "every": 0}),
            "`aligner.switching.every` = 0: allowed >= 1",
        ),
        (
            "tracking",
            |v| v["aligner"]["tracking_beams"] = 0.into(),
            "`aligner.tracking_beams` = 0: allowed >= 1",
        ),
        (
            "mismatch",
            |v| v["aligner"]["tracking_beams"] = 7.into(),
            "`aligner.tracking_beams` = 7: allowed 11",
        ),
        (
            "j0",
            |v| v["view"]["strategy"]["j0"] = 11.into(),
            "`view.strategy.j0` = 11: allowed 1..=10",
        ),
        (
            "beams",
            |v| v["view"]["beams"] = 0.into(),
            "`view.beams` = 0: allowed >= 1",
        ),
    ];
    for (tag, edit, needle) in cases {
        let err = read_edited(tag, edit).unwrap_err();
        assert!(
            matches!(err, ModelFileError::Invalid { .. }),
            "{tag}: {err}"
        );
        let msg = err.to_string();
        assert!(msg.contains(needle), "{tag}: {msg}");
        assert!(msg.contains(PROTOCOL_FILE), "{tag}: {msg}");
    }
}
