//! Training core: learning a task that needs time, reproducibility, resume after a kill,
//! checkpoint mismatch (model, training settings, the caller's context), damaged
//! checkpoints, and non-finite-loss errors.

mod common;

use aoba_predict::*;
use common::{small_lstm, small_ode, synthetic, FailAt};

fn fast_train(epochs: usize, seed: u64) -> TrainConfig {
    TrainConfig {
        epochs,
        lr: 1e-2,
        seed,
        ..TrainConfig::default()
    }
}

const EPOCHS: usize = 30;

fn losses(h: &[EpochStats]) -> Vec<(f64, f64)> {
    h.iter()
        .map(|e| (e.train.loss, e.valid.map(|v| v.loss).unwrap_or(f64::NAN)))
        .collect()
}

#[test]
fn ode_lstm_learns_a_task_that_needs_time_and_lstm_cannot() {
    let data = synthetic(320, 2, 4, 1);
    let val = synthetic(160, 2, 4, 2);
    let start = std::time::Instant::now();
    let mut trainer = Trainer::<OdeLstmConfig>::new(&small_ode(), fast_train(EPOCHS, 7));
    trainer
        .fit(&mut data.source(32), Some(&mut val.source(80)), &mut ())
        .unwrap();
    let h = trainer.history();
    let first = h[0].train.loss;
    let last = h.last().unwrap();
    let acc = last.valid.unwrap().accuracy;
    eprintln!(
        "ode-lstm: {:.1}s, train loss {first:.3} -> {:.3}, valid acc {acc:.3}",
        start.elapsed().as_secs_f64(),
        last.train.loss
    );
    assert!(
        last.train.loss < 0.25 * first,
        "loss {first} -> {}",
        last.train.loss
    );
    assert!(acc > 0.90, "validation accuracy {acc}");

    // The time-blind baseline, same budget: half of every period's instants change label
    // at tau = 0.5, so it stays well below.
    let mut base = Trainer::<LstmBaselineConfig>::new(&small_lstm(), fast_train(EPOCHS, 7));
    base.fit(&mut data.source(32), Some(&mut val.source(80)), &mut ())
        .unwrap();
    let base_acc = base.history().last().unwrap().valid.unwrap().accuracy;
    eprintln!("lstm baseline valid acc {base_acc:.3}");
    assert!(
        base_acc < 0.8 && base_acc + 0.1 < acc,
        "baseline {base_acc} vs ode-lstm {acc}"
    );
}

#[test]
fn same_seed_same_loss_curve_other_seed_differs() {
    let data = synthetic(96, 2, 3, 3);
    let val = synthetic(32, 2, 3, 4);
    let run = |seed| {
        let mut t = Trainer::<OdeLstmConfig>::new(&small_ode(), fast_train(3, seed));
        t.fit(&mut data.source(16), Some(&mut val.source(32)), &mut ())
            .unwrap();
        losses(t.history())
    };
    let a = run(5);
    let b = run(5);
    let c = run(6);
    assert_eq!(a, b, "same seed must reproduce the curve exactly");
    assert_ne!(a, c);
}

#[test]
fn resume_after_a_kill_reproduces_the_uninterrupted_run() {
    let data = synthetic(96, 2, 3, 5);
    let val = synthetic(32, 2, 3, 6);
    let dir = std::env::temp_dir().join(format!("aoba-resume-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let ck_a = dir.join("a.ckpt");
    let ck_b = dir.join("b.ckpt");
    let _ = std::fs::remove_file(&ck_a);
    let _ = std::fs::remove_file(&ck_b);

    // Uninterrupted, 4 epochs.
    let mut a =
        Trainer::<OdeLstmConfig>::resume_or_new(&small_ode(), fast_train(4, 9), &ck_a).unwrap();
    a.fit(&mut data.source(16), Some(&mut val.source(32)), &mut ())
        .unwrap();

    // Killed in epoch 2 (0-based) at batch 3: epochs 0 and 1 are checkpointed.
    let mut b =
        Trainer::<OdeLstmConfig>::resume_or_new(&small_ode(), fast_train(4, 9), &ck_b).unwrap();
    let err = b
        .fit(
            &mut FailAt::new(data.source(16), 2, 3),
            Some(&mut val.source(32)),
            &mut (),
        )
        .unwrap_err();
    assert!(
        matches!(
            err,
            TrainError::Source {
                epoch: 2,
                batch: 3,
                ..
            }
        ),
        "{err}"
    );
    drop(b);

    // A new process would do this: resume from the file and continue.
    let mut b =
        Trainer::<OdeLstmConfig>::resume_or_new(&small_ode(), fast_train(4, 9), &ck_b).unwrap();
    assert_eq!(b.state().epochs_done, 2);
    b.fit(&mut data.source(16), Some(&mut val.source(32)), &mut ())
        .unwrap();
    assert_eq!(losses(a.history()), losses(b.history()));
    assert_eq!(a.state().lr, b.state().lr);
    assert_eq!(a.state().rng, b.state().rng);

    // No temporary files are left behind.
    let names: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert!(names.iter().all(|n| !n.contains(".tmp")), "{names:?}");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn checkpoint_of_another_config_or_seed_is_refused_naming_the_field() {
    let data = synthetic(32, 2, 3, 7);
    let path = std::env::temp_dir().join(format!("aoba-mismatch-{}.ckpt", std::process::id()));
    let _ = std::fs::remove_file(&path);
    let mut t =
        Trainer::<OdeLstmConfig>::resume_or_new(&small_ode(), fast_train(1, 1), &path).unwrap();
    t.fit(&mut data.source(16), None, &mut ()).unwrap();

    let mut other = small_ode();
    other.hidden_size = 24;
    let err = Trainer::<OdeLstmConfig>::resume_or_new(&other, fast_train(2, 1), &path)
        .err()
        .unwrap();
    let msg = err.to_string();
    assert!(
        msg.contains("`hidden_size`") && msg.contains("expected 24, found 16"),
        "{msg}"
    );

    let err = Trainer::<OdeLstmConfig>::resume_or_new(&small_ode(), fast_train(2, 2), &path)
        .err()
        .unwrap();
    assert!(err.to_string().contains("`seed`"), "{err}");

    // The baseline cannot resume an ODE-LSTM checkpoint.
    let err = Trainer::<LstmBaselineConfig>::resume_or_new(&small_lstm(), fast_train(2, 1), &path)
        .err()
        .unwrap();
    assert!(err.to_string().contains("kind"), "{err}");
    std::fs::remove_file(&path).unwrap();
}

#[test]
fn resume_with_other_training_settings_or_context_names_the_field() {
    let data = synthetic(32, 2, 3, 7);
    let path = std::env::temp_dir().join(format!("aoba-resume-ctx-{}.ckpt", std::process::id()));
    let _ = std::fs::remove_file(&path);
    let ctx = serde_json::json!({"batch_size": 16, "train_set": {"speeds_mps": [10.0]}});
    let mut t = Trainer::<OdeLstmConfig>::resume_or_new_in(
        &small_ode(),
        fast_train(1, 1),
        ctx.clone(),
        &path,
    )
    .unwrap();
    t.fit(&mut data.source(16), None, &mut ()).unwrap();
    let resume = |config: TrainConfig, ctx: &serde_json::Value| {
        Trainer::<OdeLstmConfig>::resume_or_new_in(&small_ode(), config, ctx.clone(), &path)
    };
    // More epochs: allowed, and the run continues where it stopped.
    let t = resume(fast_train(3, 1), &ctx).unwrap();
    assert_eq!(t.state().epochs_done, 1);
    // Another learning rate.
    let err = resume(
        TrainConfig {
            lr: 2e-2,
            ..fast_train(3, 1)
        },
        &ctx,
    )
    .err()
    .unwrap();
    assert!(matches!(err, TrainError::ResumeMismatch { .. }), "{err}");
    let msg = err.to_string();
    assert!(msg.contains("`lr`: expected 0.02, found 0.01"), "{msg}");
    assert!(msg.contains(&path.display().to_string()), "{msg}");
    // Early stopping switched on.
    let err = resume(
        TrainConfig {
            early_stop: Some(EarlyStopConfig::new(2)),
            ..fast_train(3, 1)
        },
        &ctx,
    )
    .err()
    .unwrap();
    assert!(err.to_string().contains("`early_stop`"), "{err}");
    // Another context: a field of the data set.
    let other = serde_json::json!({"batch_size": 16, "train_set": {"speeds_mps": [20.0]}});
    let err = resume(fast_train(3, 1), &other).err().unwrap();
    assert!(
        err.to_string()
            .contains("`train_set.speeds_mps[0]`: expected 20.0, found 10.0"),
        "{err}"
    );
    std::fs::remove_file(&path).unwrap();
}

#[test]
fn a_damaged_checkpoint_is_a_typed_error_naming_the_file() {
    let data = synthetic(32, 2, 3, 7);
    let path = std::env::temp_dir().join(format!("aoba-damaged-{}.ckpt", std::process::id()));
    let _ = std::fs::remove_file(&path);
    let mut t =
        Trainer::<OdeLstmConfig>::resume_or_new(&small_ode(), fast_train(1, 1), &path).unwrap();
    t.fit(&mut data.source(16), None, &mut ()).unwrap();
    let good = std::fs::read(&path).unwrap();
    let load = || Trainer::<OdeLstmConfig>::load_checkpoint(&small_ode(), fast_train(2, 1), &path);
    // A flipped byte in the weights, then in the metadata, then a cut.
    for i in [good.len() / 2, 20] {
        let mut bad = good.clone();
        bad[i] ^= 0x04;
        std::fs::write(&path, &bad).unwrap();
        let err = load().err().unwrap();
        assert!(
            matches!(
                err,
                TrainError::Checkpoint(CheckpointError::Checksum { .. })
            ),
            "byte {i}: {err}"
        );
        assert!(
            err.to_string().contains(&path.display().to_string()),
            "{err}"
        );
    }
    std::fs::write(&path, &good[..good.len() - 3]).unwrap();
    let err = load().err().unwrap();
    assert!(
        matches!(
            err,
            TrainError::Checkpoint(CheckpointError::Truncated { .. })
        ),
        "{err}"
    );
    assert!(check_checkpoint_file(&path).is_err());
    std::fs::write(&path, &good).unwrap();
    assert!(check_checkpoint_file(&path).is_ok());
    assert!(load().is_ok());
    std::fs::remove_file(&path).unwrap();
}

#[test]
fn a_loss_that_diverges_mid_training_stops_the_run_naming_epoch_and_batch() {
    // Finite data, an absurd learning rate: the first step is fine, a later one blows up.
    let data = synthetic(64, 2, 3, 8);
    let config = TrainConfig {
        lr: 1e30,
        grad_clip: GradClip::None,
        ..fast_train(3, 1)
    };
    let mut t = Trainer::<OdeLstmConfig>::new(&small_ode(), config);
    let err = t
        .fit(&mut data.source(16).with_shuffle(false), None, &mut ())
        .unwrap_err();
    let TrainError::NonFiniteLoss { epoch, batch, .. } = err else {
        panic!("{err}")
    };
    assert!(epoch > 0 || batch > 0, "diverged at the very first batch");
    assert!(err
        .to_string()
        .contains(&format!("epoch {epoch}, batch {batch}")));
    assert_eq!(
        t.state().epochs_done,
        epoch,
        "the failed epoch is not committed"
    );
}

#[test]
fn non_finite_loss_is_a_clear_error() {
    let mut data = synthetic(32, 2, 3, 8);
    data.pilots[5] = f32::NAN;
    let mut t = Trainer::<OdeLstmConfig>::new(&small_ode(), fast_train(1, 1));
    let err = t
        .fit(&mut data.source(32).with_shuffle(false), None, &mut ())
        .unwrap_err();
    assert!(
        matches!(
            err,
            TrainError::NonFiniteLoss {
                epoch: 0,
                batch: 0,
                ..
            }
        ),
        "{err}"
    );
    assert!(
        err.to_string().contains("non-finite training loss"),
        "{err}"
    );
    assert_eq!(t.state().epochs_done, 0);
}

#[test]
fn plateau_schedule_halves_after_patience_and_respects_min() {
    let cfg = PlateauConfig::default();
    let mut s = PlateauState::default();
    let mut lr = 1e-6;
    let metrics = [1.0, 0.9, 0.9, 0.9, 0.9, 0.95, 0.95, 0.96];
    let mut lrs = Vec::new();
    for m in metrics {
        lr = s.step(&cfg, m, lr);
        lrs.push(lr);
    }
    // improvements at 1.0, 0.9; bad epochs 1, 2, 3 -> halve after the third (patience 2).
    assert_eq!(lrs[..4], [1e-6, 1e-6, 1e-6, 1e-6]);
    assert_eq!(lrs[4], 5e-7);
    assert_eq!(lrs[7], 2.5e-7);
    let mut lr = 1.5e-7;
    let mut s = PlateauState::default();
    for _ in 0..10 {
        lr = s.step(&cfg, 1.0, lr);
    }
    assert_eq!(lr, 1e-7);
}

/// Records what a [`TrainObserver`] is told.
#[derive(Default)]
struct Recorder {
    batches: Vec<BatchProgress>,
    epochs: Vec<EpochStats>,
}

impl TrainObserver for Recorder {
    fn on_batch(&mut self, p: &BatchProgress) {
        self.batches.push(*p);
    }
    fn on_epoch(&mut self, e: &EpochStats) {
        self.epochs.push(e.clone());
    }
}

fn early_config(patience: usize) -> TrainConfig {
    TrainConfig {
        early_stop: Some(EarlyStopConfig::new(patience)),
        ..fast_train(40, 3)
    }
}

/// Validation loss of `model` on `val` (validation mode).
fn val_loss<C: ModelSpec>(net: &Network<C>, val: &common::Synthetic) -> f64 {
    evaluate_network(
        net,
        &mut val.source(64).with_shuffle(false),
        0,
        &mut SeedRng::new(0),
    )
    .unwrap()
    .loss
}

/// The epoch early stopping must keep: the first whose loss beats the best so far by the
/// relative threshold, replayed independently of the trainer.
fn expected_best(h: &[EpochStats]) -> usize {
    let mut best = 0;
    for (i, e) in h.iter().enumerate() {
        if e.valid.unwrap().loss < h[best].valid.unwrap().loss * (1.0 - 1e-4) {
            best = i;
        }
    }
    best
}

#[test]
fn early_stopping_ends_the_run_at_patience_and_returns_the_best_epoch() {
    let data = synthetic(96, 2, 3, 11);
    let val = synthetic(64, 2, 3, 12).with_random_labels(13);
    let mut t = Trainer::<OdeLstmConfig>::new(&small_ode(), early_config(3));
    let mut rec = Recorder::default();
    t.fit(&mut data.source(16), Some(&mut val.source(32)), &mut rec)
        .unwrap();
    let h = t.history().to_vec();
    let best = expected_best(&h);
    eprintln!(
        "val losses {:?}, best {best}",
        h.iter().map(|e| e.valid.unwrap().loss).collect::<Vec<_>>()
    );
    assert!(
        h.len() < 40,
        "random validation labels must stop the run early"
    );
    assert_eq!(
        h.len() - 1,
        best + 3,
        "stops `patience` epochs after the best"
    );
    assert_eq!(t.state().early_stop.stopped_after, Some(h.len() - 1));
    assert_eq!(t.state().early_stop.best_epoch, Some(best));
    assert_eq!(t.returned_epoch(), Some(best));
    assert!(t.finished());

    // Every batch and epoch was reported, in order, with the pass size.
    assert_eq!(rec.epochs, h);
    assert_eq!(rec.batches.len(), 6 * h.len());
    for (i, p) in rec.batches.iter().enumerate() {
        assert_eq!((p.epoch, p.batches_done), (i / 6, i % 6 + 1));
        assert_eq!(p.batches_per_pass, Some(6));
        assert_eq!(p.samples, 16 * (i % 6 + 1));
    }
    let last_of_first = rec.batches[5];
    assert!((last_of_first.loss - h[0].train.loss).abs() < 1e-9);
    assert!((last_of_first.accuracy - h[0].train.accuracy).abs() < 1e-12);

    // The returned weights are the best epoch's, not the last one's.
    let last_loss = val_loss(t.network(), &val);
    let kept = t.into_network();
    let kept_loss = val_loss(&kept, &val);
    let want = h[best].valid.unwrap().loss;
    assert!(
        (kept_loss - want).abs() < 1e-5 * want,
        "kept {kept_loss}, best epoch {want}"
    );
    assert!(
        last_loss > kept_loss,
        "last {last_loss} vs kept {kept_loss}"
    );
}

#[test]
fn early_stopped_run_resumed_after_a_kill_stops_and_restores_identically() {
    let data = synthetic(96, 2, 3, 11);
    let val = synthetic(64, 2, 3, 12).with_random_labels(13);
    let dir = std::env::temp_dir().join(format!("aoba-early-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let (ck_a, ck_b) = (dir.join("a.ckpt"), dir.join("b.ckpt"));
    let _ = std::fs::remove_file(&ck_a);
    let _ = std::fs::remove_file(&ck_b);
    let new = |path| {
        Trainer::<OdeLstmConfig>::resume_or_new(&small_ode(), early_config(3), path).unwrap()
    };
    let mut a = new(&ck_a);
    a.fit(&mut data.source(16), Some(&mut val.source(32)), &mut ())
        .unwrap();
    let best = a.returned_epoch().unwrap();
    let stop = a.history().len() - 1;
    assert!(stop > best);

    // Killed one epoch before the stop: the checkpoint holds best weights that are not the
    // current ones.
    let mut b = new(&ck_b);
    assert!(b
        .fit(
            &mut FailAt::new(data.source(16), stop, 1),
            Some(&mut val.source(32)),
            &mut ()
        )
        .is_err());
    drop(b);
    let mut b = new(&ck_b);
    assert_eq!(b.state().epochs_done, stop);
    b.fit(&mut data.source(16), Some(&mut val.source(32)), &mut ())
        .unwrap();
    assert_eq!(losses(a.history()), losses(b.history()));
    assert_eq!(b.returned_epoch(), Some(best));
    assert!(
        a.into_network() == b.into_network(),
        "the same kept weights"
    );

    // A finished run resumed does nothing more.
    let mut c = new(&ck_b);
    assert!(c.finished());
    c.fit(&mut data.source(16), Some(&mut val.source(32)), &mut ())
        .unwrap();
    assert_eq!(c.history().len(), stop + 1);
    std::fs::remove_dir_all(&dir).unwrap();
}
