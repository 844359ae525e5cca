//! Does a flipped ant still move its torso? The successor features' `phi` is the torso's
//! displacement `||m(s_{t+k}) - m(s_t)||`; a trap for RSA is a state from which it stays small.
//! Under random actions (uniform in `[-1, 1]^8`, held `hold` control steps), this prints the mean
//! displacement per control step over strides of `k` steps, for the ant upright (the task's start)
//! and on its back (the start's torso turned 180 degrees about x, 0.3 m up), `episodes` episodes
//! of `len` steps each from each start; the first 20 steps of an episode (settling) are skipped.
//!
//! `cargo run --release -p rsa-envs-bullet --example ant_displacement -- [episodes] [len] [hold] [seed]`
//! (defaults 20, 200, 5, 0). Columns: start, k, mean displacement per step (m), its median over
//! episodes, the share of strides in which the ant is flipped at both ends.

use rand::RngExt;
use rsa_core::{Env, stream};
use rsa_envs_bullet::{AntConfig, AntFactory};

const STRIDES: [usize; 4] = [1, 5, 10, 25];
const SETTLE: usize = 20;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let arg = |i: usize, d: u64| args.get(i).map_or(Ok(d), |s| s.parse::<u64>());
    let (episodes, len, hold, seed) = (arg(0, 20)?, arg(1, 200)? as usize, arg(2, 5)?, arg(3, 0)?);
    let f = AntFactory::new("ant-open", AntConfig::default())?;
    let mut env = f.make_ant()?;
    let mut rng = stream(seed, "ant_displacement");
    println!("start,k,mean_step_displacement_m,median_over_episodes_m,flipped_share");
    for start in ["upright", "on_its_back"] {
        // per stride: per-episode means, and flipped counts
        let mut per_ep: Vec<Vec<f64>> = vec![vec![]; STRIDES.len()];
        let (mut flipped, mut strides) = (vec![0u64; STRIDES.len()], vec![0u64; STRIDES.len()]);
        for _ in 0..episodes {
            env.manual_reset(&mut rng)?;
            if start == "on_its_back" {
                let mut s = env.observe().state;
                s[2] += 0.3;
                // (x, y, z, w) of a half turn about x.
                s[3..7].copy_from_slice(&[1.0, 0.0, 0.0, 0.0]);
                env.set_state(&s)?;
            }
            let (mut xy, mut flip) = (Vec::with_capacity(len), Vec::with_capacity(len));
            let mut a = [0.0f32; 8];
            for t in 0..len + SETTLE {
                if (t as u64).is_multiple_of(hold) {
                    a.iter_mut().for_each(|v| *v = rng.random_range(-1.0..=1.0));
                }
                env.step(&a)?;
                if t >= SETTLE {
                    let [x, y, _] = env.torso_pos();
                    xy.push((x, y));
                    flip.push(env.is_flipped());
                }
            }
            for (j, &k) in STRIDES.iter().enumerate() {
                let (mut sum, mut n) = (0.0f64, 0u64);
                for t in 0..len.saturating_sub(k) {
                    let d = (xy[t + k].0 - xy[t].0).hypot(xy[t + k].1 - xy[t].1);
                    sum += f64::from(d) / k as f64;
                    n += 1;
                    flipped[j] += u64::from(flip[t] && flip[t + k]);
                }
                strides[j] += n;
                per_ep[j].push(sum / n.max(1) as f64);
            }
        }
        for (j, &k) in STRIDES.iter().enumerate() {
            let v = &mut per_ep[j];
            let mean = v.iter().sum::<f64>() / v.len().max(1) as f64;
            v.sort_by(f64::total_cmp);
            let median = v.get(v.len() / 2).copied().unwrap_or(f64::NAN);
            let share = flipped[j] as f64 / strides[j].max(1) as f64;
            println!("{start},{k},{mean:.5},{median:.5},{share:.3}");
        }
    }
    Ok(())
}
