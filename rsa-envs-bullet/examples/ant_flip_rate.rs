//! How often does the ant flip onto its back under random actions? A physics cross-check against
//! MuJoCo's ant (`scripts/mujoco_ant_flips.py` runs the same protocol on GR's model): actions drawn
//! uniformly in `[-1, 1]^8` and held for `hold` control steps, no resets but after a flip (the ant is
//! put back at the start and the count goes on), flat floor of the 4 m arena (walls far away).
//!
//! `cargo run --release -p rsa-envs-bullet --example ant_flip_rate -- [steps] [seed] [hold...]`
//! (defaults 100000 steps, seed 0, holds 1 5 25). Prints one line per hold: flips, flips per 100k
//! control steps, wall contacts are not separated out.

use rand::RngExt;
use rsa_core::{Env, stream};
use rsa_envs_bullet::{AntConfig, AntFactory};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let steps: u64 = args.first().map_or(Ok(100_000), |s| s.parse())?;
    let seed: u64 = args.get(1).map_or(Ok(0), |s| s.parse())?;
    let holds: Vec<u64> = if args.len() > 2 {
        args[2..].iter().map(|s| s.parse()).collect::<Result<_, _>>()?
    } else {
        vec![1, 5, 25]
    };
    let f = AntFactory::new("ant-open", AntConfig::default())?;
    println!("hold,steps,flips,flips_per_100k,mean_up_z,mean_speed");
    for hold in holds {
        let mut env = f.make_ant()?;
        let mut rng = stream(seed, "ant_flip_rate");
        env.manual_reset(&mut rng)?;
        let mut a = [0.0f32; 8];
        let (mut flips, mut up, mut speed) = (0u64, 0.0f64, 0.0f64);
        for t in 0..steps {
            if t % hold == 0 {
                a.iter_mut().for_each(|v| *v = rng.random_range(-1.0..=1.0));
            }
            let [x0, y0, _] = env.torso_pos();
            env.step(&a)?;
            let [x1, y1, _] = env.torso_pos();
            speed += f64::from((x1 - x0).hypot(y1 - y0)) / 0.05;
            up += f64::from(env.up_z());
            if env.is_flipped() {
                flips += 1;
                env.manual_reset(&mut rng)?;
            }
        }
        let n = steps as f64;
        println!("{hold},{steps},{flips},{:.1},{:.3},{:.3}", flips as f64 * 1e5 / n, up / n, speed / n);
    }
    Ok(())
}
