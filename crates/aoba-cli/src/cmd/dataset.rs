//! `aoba dataset`: generate a train / val / test / long set with a progress
//! bar, write it as `.npz` (atomically) and print its summary.

use crate::args::{MotionArgs, SourceArgs};
use crate::common::{check_out_file, check_room, remove_stale_beside};
use anyhow::{bail, Result};
use aoba_channel::CodebookKind;
use aoba_dataset::write_npz;
use aoba_dataset::{DatasetGenerator, DatasetKind, DatasetSpec, Summary};
use aoba_experiments::{DatasetOptions, ProfileChoice, Setting};
use clap::Args;
use indicatif::{ProgressBar, ProgressStyle};
use std::path::PathBuf;

/// Arguments of `aoba dataset`.
#[derive(Args)]
pub struct DatasetArgs {
    #[command(flatten)]
    source: SourceArgs,
    #[command(flatten)]
    motion: MotionArgs,
    /// Kind of set.
    #[arg(long, default_value = "train")]
    kind: DatasetKind,
    /// Speed(s) in m/s (0..=1000), comma separated; trajectory i uses speed i mod count.
    #[arg(
        long,
        value_delimiter = ',',
        default_value = "10",
        allow_hyphen_values = true
    )]
    speed: Vec<f64>,
    /// Number of trajectories [default: the paper's for the kind].
    #[arg(long)]
    trajectories: Option<usize>,
    /// Periods per trajectory [default: 10, or 40 for `long`].
    #[arg(long)]
    periods: Option<usize>,
    /// Seed of every random draw.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Speed profile: `authors` (acceleration drawn once, uniform in (0, 0.2 v),
    /// the authors'), `constant` (constant speed) or `random` (acceleration
    /// redrawn every 100 ms, normal with std 0.2 v m/s^2).
    #[arg(long, default_value = "authors")]
    profile: ProfileChoice,
    /// Snap positions to the user grid (O1's 0.2 m, as the authors did; a
    /// user area's cell centres).
    #[arg(long)]
    snap: bool,
    /// Fixed SNR on the best beam (dB) instead of the link budget.
    #[arg(long, allow_hyphen_values = true)]
    snr: Option<f64>,
    /// No pilot noise.
    #[arg(long, conflicts_with = "snr")]
    noiseless: bool,
    /// Transmit power (dBm) of the link budget.
    #[arg(long, default_value_t = 30.0, allow_hyphen_values = true)]
    tx_power_dbm: f64,
    /// Codebook form: `centered` (phase-centred DFT) or `paper`
    /// (`f_q[m] = e^{j 2 pi m q / Q}`).
    #[arg(long, default_value = "centered")]
    codebook: CodebookKind,
    /// Output file.
    #[arg(long)]
    out: PathBuf,
    /// Compress the npz (deflate).
    #[arg(long)]
    compress: bool,
}

/// Build the spec from the arguments.
fn spec_of(a: &DatasetArgs) -> DatasetSpec {
    DatasetOptions {
        kind: a.kind,
        speeds_mps: a.speed.clone(),
        trajectories: a.trajectories,
        periods: a.periods,
        seed: a.seed,
        profile: a.profile,
        snap: a.snap,
        snr_db: a.snr,
        noiseless: a.noiseless,
        tx_power_dbm: a.tx_power_dbm,
        codebook: a.codebook,
    }
    .spec()
}

/// Refuses, before the generation, an `--out` whose file system lacks the room
/// for the file: the members' bytes as `write_npz` writes them uncompressed
/// ([`aoba_dataset::npz_bytes_estimate`]; `--compress` is held to the same
/// bound, as deflate's gain on these arrays is not known before they are made).
fn check_npz_room(a: &DatasetArgs, spec: &DatasetSpec) -> Result<()> {
    let what = format!(
        "the {} set of {} trajectories x {} periods x {} instants x {} beams",
        a.kind,
        spec.trajectories,
        spec.periods,
        spec.instants_per_period(),
        spec.beams
    );
    check_room(
        "--out",
        &a.out,
        aoba_dataset::npz_bytes_estimate(spec),
        &what,
        "generate fewer trajectories (--trajectories) or periods (--periods)",
    )
}

/// Run `aoba dataset`.
pub fn run(a: DatasetArgs) -> Result<()> {
    if a.out.extension().and_then(|e| e.to_str()) != Some("npz") {
        bail!("--out {}: the file name must end in .npz", a.out.display());
    }
    check_out_file("--out", &a.out, "test.npz")?;
    let mut spec = spec_of(&a);
    let motion = a.motion.motion()?;
    motion.apply(&mut spec);
    // Settings first: building the source (the tracer) takes a while.
    spec.validate()?;
    check_npz_room(&a, &spec)?;
    let Setting { source, users, .. } = a.source.setting(motion)?;
    let n = spec.trajectories;
    let gen = DatasetGenerator::new(spec, source.clone(), users)?;
    let bar = ProgressBar::new(n as u64);
    bar.set_style(
        ProgressStyle::with_template(
            "{spinner} {msg} [{bar:30}] {pos}/{len} trajectories, {elapsed} elapsed, eta {eta}",
        )
        .expect("valid template")
        .progress_chars("=> "),
    );
    bar.set_message(format!("{} set", a.kind));
    let t0 = std::time::Instant::now();
    let d = gen.generate(&|done| bar.set_position(done as u64))?;
    bar.finish_and_clear();
    for w in source.warnings() {
        eprintln!("warning: {w}");
    }
    let secs = t0.elapsed().as_secs_f64();
    remove_stale_beside(&a.out);
    write_npz(&d, &a.out, a.compress)?;
    println!(
        "wrote {} ({} {} trajectories, {} periods x {} instants, {} beams) in {:.1} s ({:.0} trajectories/s)",
        a.out.display(),
        n,
        a.kind,
        d.spec.periods,
        d.spec.instants_per_period(),
        d.spec.beams,
        secs,
        n as f64 / secs
    );
    println!("{}", Summary::of(&d));
    Ok(())
}
