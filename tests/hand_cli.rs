//! `rsa render` and `rsa bench env` on the hand tasks, through the binary.

use std::process::Command;

fn rsa(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_rsa")).args(args).output().expect("run rsa")
}

#[test]
fn render_draws_both_hand_tasks_and_names_bad_fields() {
    let dir = std::env::temp_dir().join(format!("rsa-hand-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    for task in ["hand-reach", "hand-manipulate"] {
        let out = dir.join(format!("{task}.png"));
        let o = rsa(&["render", "--task", task, "--out", out.to_str().unwrap()]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let png = std::fs::read(&out).unwrap();
        assert_eq!(&png[1..4], b"PNG");
        assert!(png.len() > 2000, "{task}: {} bytes", png.len());
    }
    let o = rsa(&["render", "--task", "hand-manipulate", "--set", "cube_size=0.5"]);
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("cube_size"));
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn bench_env_measures_the_hand_tasks() {
    for (task, peer) in [("hand-reach", "GR HandReach-v3"), ("hand-manipulate", "GR HandManipulateBlock-v1")]
    {
        let o = rsa(&["bench", "env", "--task", task, "--steps", "20", "--repeats", "1", "--json"]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let r: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
        assert_eq!(
            (r["task"].as_str(), r["peer"]["name"].as_str(), r["frame_skip"].as_u64()),
            (Some(task), Some(peer), Some(20))
        );
        assert!(
            r["env_steps_per_sec"].as_f64().unwrap() > 0.0 && r["bare_steps_per_sec"].as_f64().unwrap() > 0.0
        );
        let ratio =
            r["env_steps_per_sec"].as_f64().unwrap() / r["peer"]["env_steps_per_sec"].as_f64().unwrap();
        assert!((r["vs_peer_env"].as_f64().unwrap() - ratio).abs() < 1e-9, "{r}");
    }
}
