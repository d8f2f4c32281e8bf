//! The legend of `report.md`: what every part of a row name and every column
//! means, so the report reads without the README.

/// The report's "How to read the names" section.
pub(super) fn legend() -> String {
    let rows = [
        (
            "AOBA ODE-LSTM (track, uneven)",
            "the paper's system: the ODE-LSTM predicts the best beam at every instant from the pilots of an 11-beam \
             tracking window (uneven, J0 = 2: 2 beams behind the centre, 8 ahead), the window chosen from what was measured",
        ),
        (
            "AOBA track only, AOBA periodic, AOBA adaptive (…), AOBA triggered(…)",
            "at 4 s: that tracker under a switching rule: never scan again, a full scan every 4 periods, the paper's \
             adaptive rule, or ours (triggered)",
        ),
        (
            "(scan every T) / (track, uneven)",
            "the method sees a full scan of all 64 beams every period (overhead 100%) / the same 11-beam windows as AOBA \
             (AOBA's overhead)",
        ),
        (
            "ODE-LSTM (scan every T)",
            "the ODE-LSTM on all 64 beams: the paper's upper bound",
        ),
        (
            "LSTM, ARIMA, EKF",
            "the paper's baselines: the one-step LSTM (one beam per period, held for all its instants), auto-ARIMA on \
             the series of best-beam indices, the extended Kalman filter of the angle",
        ),
        (
            "constant-velocity drift, hold, scan every T (no prediction)",
            "ours, classical: the measured beam position carried on at its measured rate; the last measured best beam; \
             a full scan every period and its best beam held",
        ),
        (
            "paper design",
            "the ODE-LSTM as the authors built it, beside our refined design (the default)",
        ),
        (
            "paper windows",
            "windows centred on the strongest measured beam only (no lead ahead of fast motion, no strong paths kept)",
        ),
        (
            "RSRP reports",
            "the UE reports only the received power of each probed beam, quantised as in NR, not the complex pilots",
        ),
        (
            "adaptive (measured gain) / adaptive (genie gain)",
            "the paper's rule (scan when the last instant's gain falls below its mean so far) on the gain estimated from \
             the received power / on the true gain, as the authors' code did",
        ),
        (
            "triggered(drop X dB, edge, at most k tracking)",
            "ours: scan when the power on the data beam at the period's end fell X dB below the strongest pilot, when \
             the strongest pilot sat at the window's edge (edge), and after k tracking periods in a row",
        ),
        (
            "genie candidates",
            "windows centred on the true best beam (the authors' code): an ablation",
        ),
        (
            "even, uneven(J0=2), interleaved",
            "Fig. 4: AOBA's tracker trained and run with that window",
        ),
        (
            "oracle, window oracle, tracking ceiling",
            "the true best beam at every instant; the truly best beam among those a window probed (see the window \
             oracles below the KPI table)",
        ),
        (
            "*genie*",
            "the row reads ground truth no real system has",
        ),
    ];
    let columns = [
        (
            "gain",
            "the mean normalised beamforming gain |h^T f_used|^2 / max_q |h^T f_q|^2 over every instant of every trajectory",
        ),
        (
            "accuracy",
            "Top-1: the share of instants at which the beam used is the true best",
        ),
        (
            "overhead",
            "beams probed / (Q x periods), as we count it (Table II gives the paper's count too)",
        ),
        (
            "seeds",
            "a learned row is the mean over its training seeds; ± the standard deviation of the seeds' mean gains",
        ),
        (
            "SE",
            "spectral efficiency log2(1 + SNR) of the data sent on the beam used (bit/s/Hz)",
        ),
        (
            "[lo, hi]",
            "the 95% percentile-bootstrap interval over the test trajectories",
        ),
    ];
    let mut s = String::from("## How to read the names\n\n| row name | means |\n|---|---|\n");
    for (name, means) in rows {
        s += &format!("| {name} | {means} |\n");
    }
    s += "\n| column | means |\n|---|---|\n";
    for (name, means) in columns {
        s += &format!("| {name} | {means} |\n");
    }
    s += "\n";
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_legend_explains_every_part_of_the_lineups_names() {
        let l = legend();
        for part in [
            "paper design",
            "paper windows",
            "RSRP reports",
            "genie candidates",
            "measured gain",
            "genie gain",
            "triggered(",
            "scan every T",
            "track, uneven",
            "accuracy",
            "overhead",
        ] {
            assert!(l.contains(part), "the legend does not explain `{part}`");
        }
    }
}
