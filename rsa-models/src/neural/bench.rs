//! `bench_sac`: SAC updates per second next to the machine's peak matmul rate, both measured in the
//! same process with the same thread budget.

use std::time::Instant;

use serde::{Deserialize, Serialize};

use super::matmul::{Op, matmul};
use super::mlp::MlpConfig;
use super::sac::SacConfig;
use super::threads::Threads;
use rsa_core::{Learner, ModelError, TransitionBatch, TransitionDims};

/// What to benchmark.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct LearnerBenchConfig {
    /// Hidden widths of actor and critics (default: `[256, 256]`).
    pub hidden: Vec<usize>,
    /// Minibatch size (default: 256).
    pub batch: usize,
    /// Threads (default: 1; 0 = rayon's global pool).
    pub threads: usize,
    /// State length (default: 4, the point maze).
    pub state_dim: usize,
    /// Goal length (default: 2).
    pub goal_dim: usize,
    /// Action length (default: 2).
    pub action_dim: usize,
    /// Untimed updates first (default: 30).
    pub warmup: usize,
    /// Timed updates (default: 3000, as the SB3 peer figure in `PEERS.md`).
    pub updates: usize,
    /// Seed (default: 0).
    pub seed: u64,
}

impl Default for LearnerBenchConfig {
    fn default() -> Self {
        Self {
            hidden: vec![256, 256],
            batch: 256,
            threads: 1,
            state_dim: 4,
            goal_dim: 2,
            action_dim: 2,
            warmup: 30,
            updates: 3000,
            seed: 0,
        }
    }
}

/// The result, serialisable as the CLI's `--json` output.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LearnerBenchReport {
    /// Algorithm (`sac`).
    pub algo: String,
    /// Hidden widths.
    pub hidden: Vec<usize>,
    /// Minibatch size.
    pub batch: usize,
    /// Threads used (`0` = global pool).
    pub threads: usize,
    /// Timed updates.
    pub updates: usize,
    /// Updates per second.
    pub updates_per_sec: f64,
    /// Milliseconds per update.
    pub ms_per_update: f64,
    /// Matmul FLOPs of one update (2 x multiply-adds).
    pub flops_per_update: f64,
    /// FLOP rate reached by the updates (GFLOP/s).
    pub achieved_gflops: f64,
    /// Best square-matmul rate of this machine in this run, same thread budget, through the faer
    /// kernel the update uses (GFLOP/s).
    pub peak_matmul_gflops: f64,
    /// Size `n` of the `n x n x n` matmul that reached the peak.
    pub peak_matmul_size: usize,
    /// `achieved_gflops / peak_matmul_gflops`.
    pub share_of_peak: f64,
    /// Updates per second of process CPU time (user + system, from `/proc/self/stat`; Linux only).
    /// Robust to other processes sharing the cores, unlike `updates_per_sec`.
    pub updates_per_cpu_sec: Option<f64>,
}

/// Process CPU time (user + system) in seconds, from `/proc/self/stat` (Linux), else `None`.
fn process_cpu_seconds() -> Option<f64> {
    let stat = std::fs::read_to_string("/proc/self/stat").ok()?;
    // Fields after the parenthesised command name; utime and stime are fields 14 and 15.
    let rest = stat.rsplit_once(')')?.1;
    let f: Vec<&str> = rest.split_whitespace().collect();
    let ticks = f.get(11)?.parse::<f64>().ok()? + f.get(12)?.parse::<f64>().ok()?;
    Some(ticks / 100.0) // USER_HZ is 100 on Linux
}

/// Best GFLOP/s of a square matmul of each size in `sizes` through the host kernel (faer) SAC's
/// update uses, with this thread budget; returns `(GFLOP/s, size)`.
pub fn peak_matmul_gflops(threads: &Threads, sizes: &[usize]) -> (f64, usize) {
    let par = threads.par();
    best_rate(threads, sizes, &mut |n, a, b, c| matmul(c, a, Op::N, b, Op::N, [n, n, n], false, par))
}

/// A square product `f(n, a, b, c)`: `c = a b`, all `n x n`.
type MatmulFn<'a> = dyn FnMut(usize, &[f32], &[f32], &mut [f32]) + Send + 'a;

/// Best of 3 timed batches of `f(n, a, b, c)` (an `n x n x n` product into `c`) per size.
fn best_rate(threads: &Threads, sizes: &[usize], f: &mut MatmulFn<'_>) -> (f64, usize) {
    threads.run(|| {
        let mut best = (0.0, 0);
        for &n in sizes {
            let a: Vec<f32> = (0..n * n).map(|i| (i % 7) as f32 * 0.1).collect();
            let b: Vec<f32> = (0..n * n).map(|i| (i % 5) as f32 * 0.1).collect();
            let mut c = vec![0.0; n * n];
            let flops = 2.0 * (n * n * n) as f64;
            let reps = ((2e9 / flops) as usize).clamp(3, 400);
            for _ in 0..3 {
                f(n, &a, &b, &mut c);
            }
            for _ in 0..3 {
                let t = Instant::now();
                for _ in 0..reps {
                    f(n, &a, &b, &mut c);
                }
                let g = flops * reps as f64 / t.elapsed().as_secs_f64() / 1e9;
                if g > best.0 {
                    best = (g, n);
                }
            }
        }
        best
    })
}

/// Wall and CPU seconds of `f`.
fn timed(f: &mut dyn FnMut() -> Result<(), ModelError>) -> Result<(f64, Option<f64>), ModelError> {
    let cpu0 = process_cpu_seconds();
    let t = Instant::now();
    f()?;
    let secs = t.elapsed().as_secs_f64();
    let cpu = match (cpu0, process_cpu_seconds()) {
        (Some(a), Some(b)) if b >= a => Some(b - a),
        _ => None,
    };
    Ok((secs, cpu))
}

/// Times SAC updates on synthetic batches and measures the matmul peak in the same run.
pub fn bench_sac(cfg: LearnerBenchConfig) -> Result<LearnerBenchReport, ModelError> {
    let sac_cfg = SacConfig {
        actor: MlpConfig::new(cfg.hidden.clone()),
        critic: MlpConfig::new(cfg.hidden.clone()),
        batch_size: cfg.batch,
        threads: cfg.threads,
        ..SacConfig::default()
    };
    let mut sac = sac_cfg.init(cfg.state_dim, cfg.goal_dim, cfg.action_dim, cfg.seed)?;
    let dims = TransitionDims { state: cfg.state_dim, goal: cfg.goal_dim, action: cfg.action_dim };
    let mut rng = rsa_core::stream(cfg.seed, "bench/data");
    let batches: Vec<TransitionBatch> = (0..4)
        .map(|_| {
            let mut b = TransitionBatch::new(cfg.batch, dims);
            for v in b.states.iter_mut().chain(b.next_states.iter_mut()).chain(b.goals.iter_mut()) {
                *v = rsa_core::uniform(&mut rng, -1.0, 1.0);
            }
            for v in b.actions.iter_mut() {
                *v = rsa_core::uniform(&mut rng, -1.0, 1.0);
            }
            for r in b.rewards.iter_mut() {
                *r = if rsa_core::uniform(&mut rng, 0.0, 1.0) < 0.2 { 0.0 } else { -1.0 };
            }
            b
        })
        .collect();
    for i in 0..cfg.warmup {
        sac.update(&batches[i % batches.len()])?;
    }
    let (secs, cpu) = timed(&mut || {
        for i in 0..cfg.updates {
            sac.update(&batches[i % batches.len()])?;
        }
        Ok(())
    })?;
    let threads = Threads::new(cfg.threads)?;
    let sizes = [256, 512, 1024];
    let (peak, peak_n) = peak_matmul_gflops(&threads, &sizes);
    let flops = 2.0 * sac.macs_per_update(cfg.batch) as f64;
    let ups = cfg.updates as f64 / secs;
    let achieved = flops * ups / 1e9;
    Ok(LearnerBenchReport {
        algo: "sac".into(),
        hidden: cfg.hidden,
        batch: cfg.batch,
        threads: cfg.threads,
        updates: cfg.updates,
        updates_per_sec: ups,
        ms_per_update: 1e3 * secs / cfg.updates as f64,
        flops_per_update: flops,
        achieved_gflops: achieved,
        peak_matmul_gflops: peak,
        peak_matmul_size: peak_n,
        share_of_peak: if peak > 0.0 { achieved / peak } else { 0.0 },
        updates_per_cpu_sec: cpu.filter(|c| *c > 0.0).map(|c| cfg.updates as f64 / c),
    })
}
