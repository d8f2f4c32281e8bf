//! `aoba evaluate`: one method (a trained model folder or a classical baseline)
//! on one data set under a chosen protocol (candidate strategy, switching rule,
//! complex pilots or RSRP reports). Writes the industry KPIs (Top-K, Top-1 within
//! 1 dB, beam-power difference, DBA, RS overhead reduction) as JSON and CSV, and
//! the beam-power-difference CDF as a figure and its CSV.

use crate::args::MethodArgs;
use crate::common::{check_out_dir, lock_output};
use anyhow::{bail, Result};
use aoba_dataset::read_npz;
use aoba_dataset::Dataset;
use aoba_experiments::{evaluate_method, model_method, write_kpi_files, KpiFile};
use aoba_experiments::{ProtocolOptions, ReportChoice, SwitchingChoice};
use aoba_protocol::{AlignerConfig, CandidateStrategy, CentreRule};
use clap::Args;
use std::path::{Path, PathBuf};

/// Arguments of `aoba evaluate`.
#[derive(Args)]
pub struct EvaluateArgs {
    #[command(flatten)]
    method: MethodArgs,
    /// Candidate strategy when tracking: `even` (c-5 .. c+5), `uneven` (J0 = 2
    /// beams behind, 8 ahead; the paper's) or `interleaved` (steps of 2 ahead).
    /// Default: the model's, or uneven.
    #[arg(long)]
    strategy: Option<CandidateStrategy>,
    /// Candidate beams S when tracking (default: the model's, or 11).
    #[arg(long)]
    tracking_beams: Option<usize>,
    /// Centre of the tracking windows: `lead` (the last stage's strongest beam,
    /// led ahead when the beam moves faster than the window reaches), `measured`
    /// (that beam, the paper's) or `predicted` (the last predicted beam).
    /// Default: the model's, or lead.
    #[arg(long)]
    centre: Option<CentreRule>,
    /// Beams measured within this many dB of the strongest stay in the tracking
    /// window (0: only the strongest, the paper's window). Default: the model's, or 3.
    #[arg(long)]
    keep_paths_db: Option<f64>,
    /// Switching rule: `track-only` (only the first period scans, then tracking),
    /// `scan-every-t` (a full scan every period), `periodic` (a full scan every
    /// --every periods), `adaptive` (scan when the measured gain drops below the
    /// threshold) or `triggered` (scan on a measured power drop (--drop-db), the
    /// window edge (--edge) or after --max-track tracking periods).
    /// Default: the model's, or periodic.
    #[arg(long)]
    switching: Option<SwitchingChoice>,
    /// Periodic rule: a full scan every N periods [default: 4]. Applies to the
    /// periodic rule only (`--switching periodic`, or the method's own): an
    /// error under any other rule.
    #[arg(long, value_name = "N")]
    every: Option<usize>,
    /// Triggered rule: scan after a measured power drop of this many dB, in
    /// (0, 60] [default: 6]. Applies to the triggered rule only.
    #[arg(long, value_name = "DB", allow_negative_numbers = true)]
    drop_db: Option<f64>,
    /// Triggered rule: also scan when the strongest pilot sits on the window's
    /// edge [default: true]. Applies to the triggered rule only.
    #[arg(long, action = clap::ArgAction::Set)]
    edge: Option<bool>,
    /// Triggered rule: scan at the latest after this many tracking periods (0:
    /// never) [default: 7]. Applies to the triggered rule only.
    #[arg(long, value_name = "N")]
    max_track: Option<usize>,
    /// What the base station receives per probed beam: `complex` pilots, or 7-bit
    /// L1-RSRP reports over [-140, -44] dBm, `rsrp` (needs a link-budget data set).
    #[arg(long, default_value = "complex")]
    report: ReportChoice,
    /// Ablation (genie): centre and direction of the candidate windows from the true
    /// best beams, as the authors' code did. The output is labelled genie.
    #[arg(long)]
    genie_candidates: bool,
    /// Seed of the received-power measurement noise (switching rules read it).
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Output folder: kpis.json, kpis_per_tau.csv, bpd_cdf.csv, bpd_cdf.png/.svg.
    #[arg(long, default_value = "evaluation")]
    out: PathBuf,
}

/// Run `aoba evaluate`.
pub fn run(a: EvaluateArgs) -> Result<()> {
    check_out_dir("--out", &a.out)?;
    let set = read_npz(&a.method.dataset)?;
    if set.samples.is_empty() {
        bail!(
            "{}: the data set has no trajectories",
            a.method.dataset.display()
        );
    }
    let method = match (&a.method.model, a.method.baseline) {
        (Some(dir), _) => {
            let mut m = model_method(dir, &set, &a.method.dataset)?;
            apply_protocol(&a, &set, &mut m.aligner)?;
            m
        }
        (None, Some(b)) => {
            let mut aligner = b.default_aligner();
            apply_protocol(&a, &set, &mut aligner)?;
            b.method(&set.spec, aligner)?
        }
        (None, None) => bail!("pass --model DIR or --baseline NAME"),
    };
    method.check(set.spec.beams)?;
    let evaluation = evaluate_method(&method, &set, &a.method.dataset, a.seed)?;
    let _lock = lock_output(&a.out, 0)?;
    write_kpi_files(&a.out, &evaluation, &set)?;
    print_summary(&evaluation.file, &a.out);
    Ok(())
}

fn print_summary(f: &KpiFile, out: &Path) {
    let k = &f.kpis;
    println!(
        "{} on {} ({} trajectories, {} pilots{})",
        f.method,
        f.dataset,
        f.trajectories,
        f.protocol.report.label(),
        if f.genie { ", genie" } else { "" }
    );
    println!(
        "  normalised gain {:.3}   overhead {:.3} (RS reduction {:.1}%)",
        f.normalized_gain,
        f.overhead,
        100.0 * k.overhead_reduction
    );
    println!(
        "  Top-1 {:.3}  Top-2 {:.3}  Top-3 {:.3}  Top-4 {:.3}  Top-5 {:.3}   Top-1 within 1 dB {:.3}",
        k.top_k_accuracy[0],
        k.top_k_accuracy[1],
        k.top_k_accuracy[2],
        k.top_k_accuracy[3],
        k.top_k_accuracy[4],
        k.top1_within_1db
    );
    println!(
        "  beam-power difference: mean {:.2} dB, p90 {:.2} dB, p95 {:.2} dB   DBA {:.3}",
        k.bpd_mean_db, k.bpd_p90_db, k.bpd_p95_db, k.dba
    );
    println!(
        "  wrote {}/kpis.json, kpis_per_tau.csv, bpd_cdf.csv, bpd_cdf.png",
        out.display()
    );
}

/// The protocol options of the command line applied over the method's own.
fn apply_protocol(a: &EvaluateArgs, set: &Dataset, cfg: &mut AlignerConfig) -> Result<()> {
    ProtocolOptions {
        strategy: a.strategy,
        tracking_beams: a.tracking_beams,
        centre: a.centre,
        keep_paths_db: a.keep_paths_db,
        switching: a.switching,
        every: a.every,
        drop_db: a.drop_db,
        edge: a.edge,
        max_track: a.max_track,
        report: a.report,
        genie_candidates: a.genie_candidates,
    }
    .apply(set, &a.method.dataset, cfg)
}
