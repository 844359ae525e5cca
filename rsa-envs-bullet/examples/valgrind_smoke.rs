//! A short run of both point maze tasks for valgrind: builds, steps, resets, fails and frees worlds.
//!
//! `cargo build --release -p rsa-envs-bullet --example valgrind_smoke && valgrind --error-exitcode=1
//! --leak-check=full --errors-for-leak-kinds=definite,indirect target/release/examples/valgrind_smoke`

use rsa_core::{EnvFactory, stream, uniform};
use rsa_envs_bullet::{BodyId, PointMazeConfig, PointMazeFactory, World};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let tasks =
        [("point-imaze", PointMazeConfig::default()), ("point-imaze-trap", PointMazeConfig::trap_default())];
    let mut steps = 0;
    for (name, cfg) in tasks {
        let factory = PointMazeFactory::new(name, cfg)?;
        let mut rng = stream(1, name);
        for seed in 0..2 {
            let mut env = factory.make(seed)?;
            for t in 0..300 {
                env.step(&[uniform(&mut rng, -1.0, 1.0), uniform(&mut rng, -1.0, 1.0)])?;
                steps += 1;
                if env.is_irreversible() || t % 100 == 99 {
                    env.manual_reset(&mut rng)?;
                }
            }
            assert!(env.step(&[f32::NAN, 0.0]).is_err());
            let ep = env.sample_episode(&mut rng);
            env.set_state(&ep.initial_state)?;
        }
    }
    // Error paths of the raw world free what they opened.
    let mut a = World::new([0.0, 0.0, -9.81])?;
    let foreign: BodyId = a.add_static_box([1.0; 3], [0.0; 3], 0.5, 0.0)?;
    let mut w = World::new([0.0, 0.0, -9.81])?;
    assert!(w.body_state(foreign).is_err());
    assert!(w.add_static_box([-1.0, 1.0, 1.0], [0.0; 3], 0.5, 0.0).is_err());
    drop(w);
    drop(a);
    println!("valgrind smoke: {steps} env steps, all worlds freed");
    Ok(())
}
