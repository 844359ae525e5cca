//! A short run of the point maze, ant and hand tasks for valgrind: builds, steps, resets, fails and
//! frees worlds (rigid-only and multibody).
//!
//! `cargo build --release -p rsa-envs-bullet --example valgrind_smoke && valgrind --error-exitcode=1
//! --leak-check=full --errors-for-leak-kinds=definite,indirect target/release/examples/valgrind_smoke`

use rsa_core::{EnvFactory, stream, uniform};
use rsa_envs_bullet::{
    AntConfig, AntFactory, BodyDesc, BodyId, BoxDesc, HandManipulateConfig, HandManipulateFactory,
    HandReachConfig, HandReachFactory, IDENTITY_ROT, Joint, LinkDesc, Mass, MultiBodyDesc, PointMazeConfig,
    PointMazeFactory, ShapeDesc, World,
};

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
    for (name, cfg) in [("ant-open", AntConfig::default()), ("ant-open-trap", AntConfig::trap_default())] {
        let factory = AntFactory::new(name, cfg.with_cell_size(2.0))?;
        let mut rng = stream(2, name);
        let mut env = factory.make(0)?;
        let mut a = [0.0f32; 8];
        for t in 0..150 {
            a.iter_mut().for_each(|v| *v = uniform(&mut rng, -1.0, 1.0));
            if env.step(&a).is_err() || env.is_irreversible() || t % 50 == 49 {
                env.manual_reset(&mut rng)?;
            }
            steps += 1;
        }
        let mut events = Vec::new();
        env.drain_events(&mut events);
        a[0] = f32::NAN;
        assert!(env.step(&a).is_err());
    }
    // The hand (explicit PD joints with soft limits, no self-collision pairs), with and without the cube.
    let hands: [Box<dyn EnvFactory>; 2] = [
        Box::new(HandReachFactory::new("hand-reach", HandReachConfig::default())?),
        Box::new(HandManipulateFactory::new("hand-manipulate", HandManipulateConfig::default())?),
    ];
    for factory in &hands {
        let mut rng = stream(3, "hand");
        let mut env = factory.make(0)?;
        let mut a = vec![0.0f32; factory.spec().action_dim];
        for t in 0..40 {
            a.iter_mut().for_each(|v| *v = uniform(&mut rng, -1.0, 1.0));
            if env.step(&a).is_err() || env.is_irreversible() || t % 20 == 19 {
                env.manual_reset(&mut rng)?;
            }
            steps += 1;
        }
        a[0] = f32::NAN;
        assert!(env.step(&a).is_err());
    }
    // A multibody world with a shapeless link (empty collider), a PD joint, a free box; bad input.
    let mut m = World::new_multibody([0.0, 0.0, -9.81])?;
    m.add_static_box([2.0, 2.0, 0.5], [0.0, 0.0, -0.5], 0.5, 0.0)?;
    let base = BodyDesc { mass: Mass::Total(0.0), inertia: None, friction: 1.0, shapes: vec![] };
    let mut desc = MultiBodyDesc::fixed(base, [0.0, 0.0, 1.0]);
    let arm = BodyDesc { mass: Mass::Total(1.0), inertia: Some([0.01; 3]), friction: 1.0, shapes: vec![] };
    let pd = rsa_envs_bullet::Actuation::Position { kp: 0.1, kd: 1.0, max: 10.0 };
    desc.links.push(
        LinkDesc::new(None, Joint::revolute([0.0, 1.0, 0.0]).with_limits(-1.0, 1.0).with_actuation(pd), arm)
            .with_offsets([0.0; 3], [0.0, 0.0, -0.3]),
    );
    desc.links.push(LinkDesc::new(
        Some(0),
        Joint::Fixed,
        BodyDesc::from_shapes(100.0, vec![ShapeDesc::sphere(0.05)]),
    ));
    let mb = m.add_multibody(&desc)?;
    let cube = BoxDesc {
        half: [0.05; 3],
        mass: 0.1,
        pos: [0.5, 0.0, 0.2],
        rot: IDENTITY_ROT,
        friction: 1.0,
        restitution: 0.0,
        contact_stiffness: 0.0,
        contact_damping: 0.0,
    };
    m.add_box(&cube)?;
    let mut s = rsa_envs_bullet::MultiBodyState::new(1);
    for _ in 0..50 {
        m.step_multibody(mb, Some(&[0.5]), 0.01, 2, &mut s)?;
    }
    assert!(m.set_joint_commands(mb, &[0.0, 1.0]).is_err());
    let mut bad = desc.clone();
    bad.links[0].parent = Some(3);
    assert!(m.add_multibody(&bad).is_err());
    drop(m);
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
