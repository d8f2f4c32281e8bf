//! Single-user inference agrees with the batched model and returns proper probabilities.

mod common;

use aoba_predict::*;
use common::{synthetic, BEAMS};

fn check_matches_batched<M: BeamModel>(model: M) {
    let device = cpu_device();
    let data = synthetic(3, 3, 4, 2);
    let (x, o, _) = data.batch().to_tensors(&device);
    let full = model
        .valid()
        .forward_queries(x, o)
        .into_data()
        .try_into_vec::<f32>()
        .unwrap();
    // User 1, period 2: [1, 2, :, :] of [3, 3, 4, 11].
    let batched_last = &full[((3 + 2) * 4) * BEAMS..((3 + 3) * 4) * BEAMS];
    let ps = 2 * 3 * BEAMS;
    let pilots = &data.pilots[ps..2 * ps];
    let offs = &data.offsets[(3 + 2) * 4..(3 + 3) * 4];
    let pred = SingleUserPredictor::new(model, &device)
        .predict(pilots, 3, offs)
        .unwrap();
    assert_eq!(pred.beams.len(), 4);
    for (q, row) in pred.probabilities.iter().enumerate() {
        let s: f32 = row.iter().sum();
        assert!((s - 1.0).abs() < 1e-5);
        let logits = &batched_last[q * BEAMS..(q + 1) * BEAMS];
        let arg = (0..BEAMS)
            .max_by(|&a, &b| logits[a].partial_cmp(&logits[b]).unwrap())
            .unwrap();
        assert_eq!(pred.beams[q], arg);
        // softmax of the batched logits equals the returned probabilities
        let m = logits.iter().cloned().fold(f32::NEG_INFINITY, f32::max);
        let z: f32 = logits.iter().map(|l| (l - m).exp()).sum();
        for b in 0..BEAMS {
            assert!((row[b] - (logits[b] - m).exp() / z).abs() < 1e-5);
        }
    }
}

#[test]
fn single_user_matches_batched_last_period() {
    let device = cpu_device();
    check_matches_batched(init_seeded(&OdeLstmConfig::tracking(), &device, 1));
    check_matches_batched(init_seeded(&LstmBaselineConfig::tracking(), &device, 1));
}

#[test]
fn arbitrary_instants_and_global_mapping() {
    let device = cpu_device();
    let p = SingleUserPredictor::new(init_seeded(&OdeLstmConfig::tracking(), &device, 2), &device);
    let data = synthetic(1, 3, 1, 4);
    let offsets: Vec<f32> = (1..=99).map(|i| i as f32 / 100.0).collect();
    let pred = p.predict(&data.pilots, 3, &offsets).unwrap();
    assert_eq!(pred.beams.len(), 99);
    let cands: Vec<usize> = (20..31).collect();
    let global = pred.global_beams(&cands).unwrap();
    assert!(global.iter().zip(&pred.beams).all(|(g, b)| *g == 20 + b));
    assert!(p.predict(&data.pilots[1..], 3, &offsets).is_err());
    assert!(p.predict(&data.pilots, 3, &[]).is_err());
}
