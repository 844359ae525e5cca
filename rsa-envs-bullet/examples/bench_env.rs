//! Prints the env and bare Bullet step rates of a point maze, ant or hand task.
//!
//! `cargo run --release -p rsa-envs-bullet --example bench_env -- [point-imaze|point-imaze-trap|ant-open|ant-open-trap|hand-reach|hand-manipulate] [steps] [frame_skip] [cell_size]`
//! (`JSON=1` prints JSON; `cell_size` applies to the ant tasks only; the hand's frame skip is
//! `hand.substeps`.)

use rsa_envs_bullet::{
    AntConfig, BenchOptions, HAND_MANIPULATE, HAND_REACH, HandManipulateConfig, HandReachConfig,
    PointMazeConfig, bench_ant_env, bench_env, bench_hand_manipulate, bench_hand_reach,
};

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let task = args.get(1).map_or("point-imaze", String::as_str);
    let steps = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(200_000);
    let frame_skip = args.get(3).and_then(|s| s.parse().ok());
    let cell: Option<f32> = args.get(4).and_then(|s| s.parse().ok());
    let opts = BenchOptions { steps, frame_skip, ..BenchOptions::default() };
    let report = if task == HAND_REACH {
        bench_hand_reach(task, &HandReachConfig::default(), &opts)
    } else if task == HAND_MANIPULATE {
        bench_hand_manipulate(task, &HandManipulateConfig::default(), &opts)
    } else if task.starts_with("ant") {
        let cfg = if task.ends_with("trap") { AntConfig::trap_default() } else { AntConfig::default() };
        bench_ant_env(task, &cell.map_or(cfg.clone(), |c| cfg.with_cell_size(c)), &opts)
    } else {
        let cfg =
            if task.ends_with("trap") { PointMazeConfig::trap_default() } else { PointMazeConfig::default() };
        bench_env(task, &cfg, &opts)
    };
    match report {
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
