//! Prints the env and bare Bullet step rates of a point maze task as JSON.
//!
//! `cargo run --release -p rsa-envs-bullet --example bench_env -- [point-imaze|point-imaze-trap] [steps] [frame_skip]`

use rsa_envs_bullet::{BenchOptions, PointMazeConfig, bench_env};

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let task = args.get(1).map_or("point-imaze", String::as_str);
    let steps = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(200_000);
    let frame_skip = args.get(3).and_then(|s| s.parse().ok());
    let cfg =
        if task.ends_with("trap") { PointMazeConfig::trap_default() } else { PointMazeConfig::default() };
    let opts = BenchOptions { steps, frame_skip, ..BenchOptions::default() };
    match bench_env(task, &cfg, &opts) {
        Ok(r) if std::env::var_os("JSON").is_some() => {
            println!("{}", serde_json::to_string_pretty(&r).unwrap_or_default())
        }
        Ok(r) => println!("{r}"),
        Err(e) => {
            eprintln!("bench failed: {e}");
            std::process::exit(1);
        }
    }
}
