//! The SAC learner benchmark, run on demand (timing never asserts):
//! `cargo test --release -p rsa-models --test neural_bench -- --ignored --nocapture`.
//! Environment: `RSA_BENCH_THREADS` (default 1), `RSA_BENCH_UPDATES` (default 3000).

/// Named `neural` so that `cargo test -p rsa-models neural` selects these tests.
mod neural {
    use approx::assert_abs_diff_eq;
    use rsa_models::neural::bench::{LearnerBenchConfig, bench_sac};

    #[test]
    #[ignore = "benchmark: run explicitly"]
    fn bench_sac_updates_per_second() {
        let env = |k: &str, d: usize| std::env::var(k).ok().and_then(|v| v.parse().ok()).unwrap_or(d);
        let cfg = LearnerBenchConfig {
            threads: env("RSA_BENCH_THREADS", 1),
            updates: env("RSA_BENCH_UPDATES", 3000),
            ..LearnerBenchConfig::default()
        };
        let report = bench_sac(cfg).expect("bench");
        println!("{}", serde_json::to_string(&report).expect("json"));
    }

    #[test]
    fn bench_smoke_reports_consistent_figures() {
        let cfg = LearnerBenchConfig {
            hidden: vec![16],
            batch: 8,
            warmup: 1,
            updates: 3,
            ..LearnerBenchConfig::default()
        };
        let r = bench_sac(cfg).expect("bench");
        assert_eq!(r.updates, 3);
        assert!(r.updates_per_sec > 0.0 && r.flops_per_update > 0.0 && r.peak_matmul_gflops > 0.0);
        assert_abs_diff_eq!(r.share_of_peak, r.achieved_gflops / r.peak_matmul_gflops, epsilon = 1e-9);
    }
}
