//! Times `AutoArima::default().fit` + a 99-step forecast on beam-index
//! series (length 10 by default): median and 90th percentile over many calls.
//!
//! `cargo run --release --example bench -- [LENGTH] [N_SERIES]`

use aoba_arima::AutoArima;
use std::time::Instant;

/// Small deterministic generator (xorshift64*), so the bench needs no deps.
struct Rng(u64);
impl Rng {
    fn next(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        (self.0.wrapping_mul(0x2545_f491_4f6c_dd1d) >> 11) as f64 / (1u64 << 53) as f64
    }
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let len: usize = args.get(1).and_then(|s| s.parse().ok()).unwrap_or(10);
    let count: usize = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(300);
    let mut rng = Rng(0x9e37_79b9_7f4a_7c15);
    let series: Vec<Vec<f64>> = (0..count)
        .map(|i| {
            let mut b = (rng.next() * 50.0).floor() + 5.0;
            (0..len)
                .map(|_| {
                    // beam tracks: mostly slow drifts with repeats, some jitter
                    let u = rng.next();
                    if i % 3 == 0 {
                        if u < 0.4 {
                            b += 1.0
                        } else if u > 0.9 {
                            b -= 1.0
                        }
                    } else if u < 0.25 {
                        b += 1.0
                    } else if u > 0.75 {
                        b -= 1.0
                    }
                    b.clamp(0.0, 63.0)
                })
                .collect()
        })
        .collect();
    let auto = AutoArima::default();
    let mut times = Vec::with_capacity(count);
    let mut fits = 0usize;
    for y in &series {
        let t0 = Instant::now();
        if let Ok(fit) = auto.fit(y) {
            fits += fit.candidates().len();
            std::hint::black_box(fit.forecast(99));
        }
        times.push(t0.elapsed().as_secs_f64());
    }
    times.sort_by(|a, b| a.partial_cmp(b).unwrap());
    let q = |p: f64| times[((times.len() - 1) as f64 * p).round() as usize] * 1e3;
    println!(
        "length {len}, {count} series: median {:.2} ms, p90 {:.2} ms, max {:.2} ms per auto_arima+forecast; {:.1} candidate fits per call",
        q(0.5),
        q(0.9),
        q(1.0),
        fits as f64 / count as f64
    );
}
