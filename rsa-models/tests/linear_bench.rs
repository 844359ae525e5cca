//! The linear benchmark report: the quick variant runs in the suite (structure only, no timing
//! assertions); the full one is `cargo test --release -p rsa-models --test linear_bench -- --ignored --nocapture`.

use rsa_models::linear::bench;

#[test]
fn quick_report_is_complete() {
    let r = bench::run(true);
    let json = serde_json::to_value(&r).unwrap();
    for key in [
        "irls_fit",
        "irls_fit_cold",
        "lstd_update",
        "lstd_solve",
        "score_candidates",
        "rnd_update",
        "rnd_bonus",
    ] {
        let t = &json[key];
        assert!(t["median_ms"].as_f64().is_some_and(|v| v.is_finite() && v >= 0.0), "{key}: {t}");
        assert!(t["min_ms"].as_f64().unwrap() <= t["max_ms"].as_f64().unwrap());
    }
    assert!(r.amortised_us_per_step.is_finite());
    assert!(r.quick);
}

#[test]
#[ignore = "full-size benchmark (about a minute); run with --ignored --nocapture"]
fn full_report() {
    let r = bench::run(false);
    println!("{}", serde_json::to_string_pretty(&r).unwrap());
}
