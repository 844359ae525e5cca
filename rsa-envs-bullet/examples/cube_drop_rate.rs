//! How long does the cube stay on the hand under random actions? A physics cross-check against
//! GR's HandManipulateBlockRotateZ (`scripts/gr_cube_drops.py` runs the same protocol there):
//! actions uniform in `[-1, 1]^20` (absolute joint targets, as GR's), held for `hold` control
//! steps (`hold` 0: the zero action throughout, the middle of every joint range), from a draw of
//! rho_0, until the cube's centre is 0.05 m below where it started or 1000 steps pass. Prints the
//! median and mean steps to the drop per hold.
//!
//! `cargo run --release -p rsa-envs-bullet --example cube_drop_rate -- [episodes] [seed] [toml] [hold...]`
//! (defaults 50 episodes, seed 0, the default task, holds 0 1 5 25; `toml` is a
//! `HandManipulateConfig` fragment such as `'hand = { wrist_kp = 5.0 }'`, `""` for the default).

use rand::RngExt;
use rsa_core::{Env, stream};
use rsa_envs_bullet::{HAND_ACTUATORS, HandManipulateConfig, HandManipulateFactory};

/// Steps after which an episode counts as kept.
const LIMIT: u64 = 1000;
/// The cube's height in the state (after 24 joint angles, 24 joint speeds, the cube's 6 speeds, x, y).
const CUBE_Z: usize = 56;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let episodes: usize = args.first().map_or(Ok(50), |s| s.parse())?;
    let seed: u64 = args.get(1).map_or(Ok(0), |s| s.parse())?;
    let cfg: HandManipulateConfig = toml::from_str(args.get(2).map_or("", String::as_str))?;
    let holds: Vec<u64> = if args.len() > 3 {
        args[3..].iter().map(|s| s.parse()).collect::<Result<_, _>>()?
    } else {
        vec![0, 1, 5, 25]
    };
    let f = HandManipulateFactory::new("hand-manipulate", cfg)?;
    println!("hold,episodes,median_steps_to_drop,mean_steps_to_drop,kept_to_limit");
    for hold in holds {
        let mut env = f.make_manipulate()?;
        let mut rng = stream(seed, "cube_drop_rate");
        let mut lengths = Vec::with_capacity(episodes);
        for _ in 0..episodes {
            env.manual_reset(&mut rng)?;
            let z0 = env.observe().state[CUBE_Z];
            let mut a = [0.0f32; HAND_ACTUATORS];
            let mut t = 0;
            while t < LIMIT {
                if hold > 0 && t % hold == 0 {
                    a.iter_mut().for_each(|v| *v = rng.random_range(-1.0..=1.0));
                }
                env.step(&a)?;
                t += 1;
                if env.observe().state[CUBE_Z] < z0 - 0.05 {
                    break;
                }
            }
            lengths.push(t);
        }
        let kept = lengths.iter().filter(|&&n| n >= LIMIT).count();
        let mean = lengths.iter().sum::<u64>() as f64 / episodes as f64;
        lengths.sort_unstable();
        println!("{hold},{episodes},{},{mean:.1},{kept}", lengths[episodes / 2]);
    }
    Ok(())
}
