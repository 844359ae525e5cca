//! Throughput of the MLP SIE, MLP SF and RND updates and predictions at their default sizes, run
//! on demand (timing never asserts):
//! `cargo test --release -p rsa-models --test neural_models_bench -- --ignored --nocapture`.
//! Environment: `RSA_BENCH_UPDATES` (timed updates per model, default 1000). Public API only, so
//! the same file times any implementation behind it. One JSON line per model.

/// Named `neural` so that `cargo test -p rsa-models neural` selects these tests.
mod neural {
    use std::time::Instant;

    use rsa_core::{Explorer, PairBatch, ReachabilityEstimator, SfBatch, SuccessorFeatures};
    use rsa_models::neural::{MlpSfConfig, MlpSieConfig, RndConfig};

    /// Process CPU time (user + system) in seconds, from `/proc/self/stat` (Linux), else `None`.
    fn cpu_seconds() -> Option<f64> {
        let stat = std::fs::read_to_string("/proc/self/stat").ok()?;
        let f: Vec<&str> = stat.rsplit_once(')')?.1.split_whitespace().collect();
        Some((f.get(11)?.parse::<f64>().ok()? + f.get(12)?.parse::<f64>().ok()?) / 100.0)
    }

    /// Calls per wall second and per CPU second of `count` calls of `f`.
    fn rate(count: usize, f: &mut dyn FnMut()) -> (f64, Option<f64>) {
        let (c0, t) = (cpu_seconds(), Instant::now());
        for _ in 0..count {
            f();
        }
        let wall = t.elapsed().as_secs_f64();
        let cpu = c0.zip(cpu_seconds()).map(|(a, b)| b - a).filter(|c| *c > 0.0);
        (count as f64 / wall, cpu.map(|c| count as f64 / c))
    }

    fn report(model: &str, update: (f64, Option<f64>), predict: (f64, Option<f64>), rows: usize) {
        let j = serde_json::json!({
            "model": model,
            "batch": rows,
            "updates_per_sec": update.0,
            "updates_per_cpu_sec": update.1,
            "predict_calls_per_sec": predict.0,
            "predict_calls_per_cpu_sec": predict.1,
        });
        println!("{j}");
    }

    fn uniform(rng: &mut rsa_core::Rng, n: usize) -> Vec<f32> {
        (0..n).map(|_| rsa_core::uniform(rng, -1.0, 1.0)).collect()
    }

    #[test]
    #[ignore = "benchmark: run explicitly"]
    fn bench_mlp_sie_sf_rnd_updates_per_second() {
        let updates = std::env::var("RSA_BENCH_UPDATES").ok().and_then(|v| v.parse().ok()).unwrap_or(1000);
        let (sd, gd, ad, n) = (4, 2, 2, 256);
        let mut rng = rsa_core::stream(0, "bench/models");
        let (s, s2, g, a, a2) = (
            uniform(&mut rng, n * sd),
            uniform(&mut rng, n * sd),
            uniform(&mut rng, n * gd),
            uniform(&mut rng, n * ad),
            uniform(&mut rng, n * ad),
        );
        let labels: Vec<f32> = (0..n).map(|i| if i % 3 == 0 { 1.0 } else { 0.0 }).collect();
        let phi: Vec<f32> = (0..n).map(|i| (i % 7) as f32 * 0.1).collect();
        let dones: Vec<f32> = (0..n).map(|i| if i % 50 == 0 { 1.0 } else { 0.0 }).collect();
        let mut out = vec![0.0; n];
        let warmup = 20;

        let cfg = MlpSieConfig::default();
        let mut sie = cfg.init(sd, gd, 0).expect("sie");
        let batch = PairBatch { n, states: &s, goals: &g, labels: &labels };
        let mut fit = || {
            sie.fit(batch).expect("fit");
        };
        rate(warmup, &mut fit);
        let up = rate(updates, &mut fit);
        let pr = rate(updates, &mut || sie.predict(&s, &g, &mut out));
        report("mlp_sie", up, pr, n);

        let mut sf = MlpSfConfig::default().init(sd, ad, 0).expect("sf");
        let b = SfBatch {
            n,
            states: &s,
            actions: &a,
            phi: &phi,
            next_states: &s2,
            next_actions: &a2,
            dones: &dones,
        };
        let mut upd = || {
            sf.update(b).expect("update");
        };
        rate(warmup, &mut upd);
        let up = rate(updates, &mut upd);
        let pr = rate(updates, &mut || sf.predict(&s, &a, &mut out));
        report("mlp_sf", up, pr, n);

        let mut rnd = RndConfig::default().init(sd, 0).expect("rnd");
        let mut upd = || {
            rnd.update(&s).expect("update");
        };
        rate(warmup, &mut upd);
        let up = rate(updates, &mut upd);
        let pr = rate(updates, &mut || rnd.bonus(&s, &mut out));
        report("rnd", up, pr, n);
    }
}
