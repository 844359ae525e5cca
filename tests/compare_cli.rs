//! `rsa compare` end to end: two algorithms x two seeds on the toy room write every run
//! directory, `summary.csv`, `summary.md` and the Fig. 4-style `summary.png`.

use std::process::Command;

const CONFIG: &str = r#"
[compare]
# Not alphabetical: re-aggregation must keep this order (from the saved compare.toml).
algorithms = ["r3l-mg", "lnt-mg"]
seeds = [3, 4]
[compare.params.lnt-mg]
t_forward = 20
t_reset = 20
[compare.params.r3l-mg]
t_forward = 20
t_perturb = 10
[train]
steps = 400
eval_every = 100
[eval]
episodes = 4
horizon = 20
[task]
kind = "toy-room"
traps = [{ x0 = 0.75, y0 = 0.0, x1 = 1.0, y1 = 0.25 }]
[forward_policy]
kind = "uniform"
[reset_policy]
kind = "uniform"
[explorer]
kind = "count"
"#;

#[test]
fn compare_writes_runs_and_aggregates() {
    let dir = std::env::temp_dir().join(format!("rsa_compare_cli_{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let cfg = dir.join("compare.toml");
    std::fs::write(&cfg, CONFIG).unwrap();
    let out = dir.join("out");
    let o = Command::new(env!("CARGO_BIN_EXE_rsa"))
        .args(["compare", "--config"])
        .arg(&cfg)
        .arg("--out")
        .arg(&out)
        .args(["--jobs", "2", "--set", "train.eval_every=100"])
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{stderr}");
    // The sweep's compare.toml is the resolved file: it names the --set and parses back.
    let saved = std::fs::read_to_string(out.join("compare.toml")).unwrap();
    assert!(saved.contains("--set 'train.eval_every=100'"), "{saved}");
    let t: toml::Table = saved.parse().expect("TOML");
    assert_eq!(t["compare"]["algorithms"].as_array().map(Vec::len), Some(2), "{saved}");
    assert_eq!(t["compare"]["jobs"].as_integer(), Some(2), "--jobs is resolved into it: {saved}");
    for a in ["lnt-mg", "r3l-mg"] {
        for s in [3, 4] {
            let m =
                std::fs::read_to_string(out.join(a).join(format!("seed_{s}")).join("metrics.csv")).unwrap();
            assert_eq!(m.lines().count(), 1 + 4, "header + 4 evaluations");
        }
    }
    let csv = std::fs::read_to_string(out.join("summary.csv")).unwrap();
    assert_eq!(csv.lines().count(), 1 + 2 * 4, "{csv}");
    assert!(csv.lines().skip(1).all(|l| l.split(',').nth(2) == Some("2")), "2 runs per row:\n{csv}");
    let md = std::fs::read_to_string(out.join("summary.md")).unwrap();
    assert_eq!(md.lines().count(), 2 + 2, "{md}");
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert_eq!(stdout.trim(), md.trim(), "the table is also printed");
    let png = std::fs::read(out.join("summary.png"));
    match png {
        Ok(bytes) => assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n"),
        // Without any TTF font on the machine the figure is skipped with a warning.
        Err(_) => assert!(stderr.contains("no figure"), "{stderr}"),
    }
    // Re-aggregation alone reproduces the same table, rows in the file's order.
    assert!(md.find("| r3l-mg") < md.find("| lnt-mg"), "{md}");
    let o2 =
        Command::new(env!("CARGO_BIN_EXE_rsa")).args(["compare", "--aggregate"]).arg(&out).output().unwrap();
    assert!(o2.status.success());
    assert_eq!(String::from_utf8_lossy(&o2.stdout), stdout);
    let _ = std::fs::remove_dir_all(&dir);
}
