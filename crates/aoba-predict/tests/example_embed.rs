//! The embedding example (`examples/embed.rs`) works as documented: a tiny
//! model trained into a fresh folder loads back, runs a user stage by stage
//! under its protocol, scans first, tracks on its candidate sets in between,
//! and gives a beam of the codebook for every query instant.

#[allow(dead_code)]
#[path = "../examples/embed.rs"]
mod embed;

#[test]
fn the_embedding_example_aligns_a_user_with_a_fresh_model() {
    let dir = std::env::temp_dir().join(format!("aoba-example-embed-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    embed::train_tiny_model(&dir).unwrap();
    let user = embed::simulated_user(7).unwrap();
    let run = embed::align(&dir, &user, false).unwrap();
    std::fs::remove_dir_all(&dir).unwrap();

    assert!(!run.used_genie, "the example is realisable");
    assert_eq!(run.periods.len(), user.periods);
    let q = user.beams;
    for (n, p) in run.periods.iter().enumerate() {
        assert_eq!(p.beams.len(), user.instants - 1, "period {n}");
        assert!(p.beams.iter().all(|&b| b < q), "period {n}: {:?}", p.beams);
        // The training protocol: a scan every 4 periods, tracking on S = 11 beams between.
        let (mode, probed) = if n % 4 == 0 {
            (aoba_protocol::Mode::Scan, q)
        } else {
            (aoba_protocol::Mode::Track, 11)
        };
        assert_eq!((p.mode, p.probed.len()), (mode, probed), "period {n}");
    }
}
