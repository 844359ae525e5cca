//! The ant tasks: physics behaviour of the Bullet multibody ant (ENV_SPECS, issue #8).

use approx::assert_abs_diff_eq;
use rand::RngExt;
use rsa_core::trainer::{Supervisor, SupervisorConfig, is_irreversible_cause};
use rsa_core::{Env, EnvEvent, EnvFactory, ResetCause, stream};
use rsa_envs_bullet::{ANT_STATE_DIM, AntConfig, AntEnv, AntFactory};

fn open(cell: f32) -> AntFactory {
    AntFactory::new("ant-open", AntConfig::default().with_cell_size(cell)).expect("ant-open")
}

fn trap(cell: f32) -> AntFactory {
    AntFactory::new("ant-open-trap", AntConfig::trap_default().with_cell_size(cell)).expect("ant-open-trap")
}

fn dist2(a: [f32; 3], b: [f32; 3]) -> f32 {
    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2)).sqrt()
}

/// GR's joint ranges in rad, joints in qpos order.
fn limits() -> [(f32, f32); 8] {
    let (h, a) = ((-30f32).to_radians(), 30f32.to_radians());
    let (lo, hi) = (30f32.to_radians(), 70f32.to_radians());
    [(h, a), (lo, hi), (h, a), (-hi, -lo), (h, a), (-hi, -lo), (h, a), (lo, hi)]
}

#[test]
fn a_passive_ant_settles_upright_on_its_feet() {
    let mut env = open(4.0).make_ant().expect("env");
    for _ in 0..100 {
        env.step(&[0.0; 8]).expect("step");
    }
    let [_, _, z] = env.torso_pos();
    eprintln!("passive torso height {z}");
    // Ankles rest at their 30 degree limit: the torso stands shin * sin 30 + capsule radius high.
    let expected = 0.4 * std::f32::consts::SQRT_2 * 0.5 + 0.08;
    assert_abs_diff_eq!(z, expected, epsilon = 0.01);
    assert!(env.up_z() > 0.999, "upright: up_z = {}", env.up_z());
    for foot in env.feet().expect("feet") {
        assert!((foot[2] - 0.08).abs() < 0.01, "every foot rests on the floor: {foot:?}");
    }
    let s = env.observe().state;
    let speed = s[15..18].iter().map(|v| v * v).sum::<f32>().sqrt();
    assert!(speed < 0.01, "at rest: torso speed {speed}");
    for (j, (lo, hi)) in limits().into_iter().enumerate() {
        assert!(s[7 + j] >= lo - 0.01 && s[7 + j] <= hi + 0.01, "joint {j} = {} in [{lo}, {hi}]", s[7 + j]);
    }
}

#[test]
fn joint_angles_stay_within_limits_under_random_torques() {
    let f = open(4.0);
    let mut env = f.make_ant().expect("env");
    let mut rng = stream(3, "ant/random");
    let mut worst = 0.0f32;
    let mut a = [0.0f32; 8];
    for t in 0..4000 {
        for v in &mut a {
            *v = rng.random_range(-1.0..=1.0);
        }
        env.step(&a).unwrap_or_else(|e| panic!("step {t}: {e}"));
        let s = env.observe().state;
        for (j, (lo, hi)) in limits().into_iter().enumerate() {
            worst = worst.max(lo - s[7 + j]).max(s[7 + j] - hi);
        }
        if t % 1000 == 999 {
            env.manual_reset(&mut rng).expect("reset");
        }
    }
    eprintln!("worst joint limit violation over 4000 random steps: {worst} rad");
    assert!(worst < 0.06, "worst limit violation {worst} rad ({} deg)", worst.to_degrees());
}

/// Front legs in phase, back legs half a period later; each ankle half a period after its hip.
fn gait(t: usize, amplitude: f32) -> [f32; 8] {
    let th = 0.5 * t as f32;
    let mut a = [0.0; 8];
    for k in 0..4 {
        let pk = if k < 2 { 0.0 } else { std::f32::consts::PI };
        let mirror = if k == 1 || k == 2 { -1.0 } else { 1.0 };
        a[2 * k] = amplitude * (th + pk).sin();
        a[2 * k + 1] = amplitude * mirror * (th + pk + std::f32::consts::PI).sin();
    }
    a
}

fn walk(env: &mut AntEnv, amplitude: f32, steps: usize) -> f32 {
    let p0 = env.torso_pos();
    for t in 0..steps {
        env.step(&gait(t, amplitude)).expect("step");
        assert!(!env.is_flipped(), "the gait keeps the ant upright");
    }
    dist2(env.torso_pos(), p0)
}

#[test]
fn a_scripted_open_loop_gait_moves_the_torso() {
    let f = open(4.0);
    let d = walk(&mut f.make_ant().expect("env"), 1.0, 200);
    assert!(d > 1.5, "the gait moved the torso {d} m in 10 s");
    let still = walk(&mut f.make_ant().expect("env"), 0.0, 200);
    assert!(still < 0.05, "no torque, no motion: {still} m");
    // The motion comes from the actuators: the same gait at gear 1 N m barely moves the ant.
    let weak = AntFactory::new("ant-open", AntConfig { gear: 1.0, ..AntConfig::default() }).expect("weak");
    let w = walk(&mut weak.make_ant().expect("env"), 1.0, 200);
    eprintln!("gait: {d} m at gear 150, {w} m at gear 1, {still} m without torque (10 s)");
    assert!(w < 0.25 * d, "gear 1 moved {w} m vs {d} m at gear 150");
}

/// A state with the torso at `(x, y, z)`, upright, joints at rest.
fn placed(env: &AntEnv, x: f32, y: f32, z: f32) -> Vec<f32> {
    let mut s = env.nominal_start();
    s[..3].copy_from_slice(&[x, y, z]);
    s
}

#[test]
fn falling_into_a_pit_is_irreversible_under_any_actions() {
    for cell in [4.0, 2.0] {
        let f = trap(cell);
        let layout = f.maze().clone();
        for &(r, c) in layout.trap_cells() {
            let mut env = f.make_ant().expect("env");
            let [x, y] = layout.cell_center(r, c);
            env.set_state(&placed(&env, x, y, 0.75)).expect("above the pit");
            assert!(!env.is_irreversible(), "above the rim is not yet irreversible");
            assert_eq!(env.is_irreversible_state(&env.observe().state), Some(false), "the state says so too");
            let mut t = 0;
            while !env.is_irreversible() {
                env.step(&[0.0; 8]).expect("fall");
                t += 1;
                assert!(t < 100, "cell {cell}: the ant did not fall into pit ({r}, {c})");
            }
            assert_eq!(
                env.is_irreversible_state(&env.observe().state),
                Some(true),
                "in the pit, by its state"
            );
            let mut rng = stream(r as u64 * 10 + c as u64, "ant/pit");
            let mut a = [0.0f32; 8];
            for t in 0..3000 {
                match t / 1000 {
                    0 => a.iter_mut().for_each(|v| *v = rng.random_range(-1.0..=1.0)),
                    1 => a = gait(t, 1.0),
                    _ => a
                        .iter_mut()
                        .enumerate()
                        .for_each(|(j, v)| *v = if (t / 10 + j) % 2 == 0 { 1.0 } else { -1.0 }),
                }
                match env.step(&a) {
                    Ok(()) => {}
                    Err(e) => panic!("cell {cell}, pit ({r}, {c}), step {t}: {e}"),
                }
                assert!(
                    env.is_irreversible(),
                    "cell {cell}: left pit ({r}, {c}) at step {t}: {:?}",
                    env.torso_pos()
                );
            }
            env.manual_reset(&mut rng).expect("reset");
            assert!(!env.is_irreversible(), "a manual reset leaves the pit");
        }
    }
}

/// Mean torso displacement in the plane per step over `steps` uniformly random actions.
fn mean_random_displacement(env: &mut AntEnv, rng: &mut rsa_core::Rng, steps: usize) -> f32 {
    let mut total = 0.0;
    for _ in 0..steps {
        let p0 = env.torso_pos();
        let a: [f32; 8] = std::array::from_fn(|_| rng.random_range(-1.0..=1.0));
        env.step(&a).expect("step");
        total += dist2(env.torso_pos(), p0);
    }
    total / steps as f32
}

/// Mean displacement per step under random actions inside the pits (after the fall has settled)
/// and on the floor of the cell beside each pit (restarted every 25 steps, so walls and pits play
/// no part), averaged over both pits.
fn displacement_inside_and_outside(cfg: AntConfig) -> (f32, f32) {
    let f = AntFactory::new("ant-open-trap", cfg).expect("ant-open-trap");
    let layout = f.maze().clone();
    let mut env = f.make_ant().expect("env");
    let mut rng = stream(12, "ant/displacement");
    let (mut inside, mut outside) = (0.0, 0.0);
    let pits = layout.trap_cells().to_vec();
    for &(r, c) in &pits {
        let [x, y] = layout.cell_center(r, c);
        env.set_state(&placed(&env, x, y, 0.75)).expect("above the pit");
        for _ in 0..100 {
            env.step(&[0.0; 8]).expect("fall");
        }
        assert!(env.is_irreversible(), "fell into pit ({r}, {c})");
        assert_eq!(env.irreversible_kind(), Some("trap"), "pit ({r}, {c})");
        mean_random_displacement(&mut env, &mut rng, 40);
        inside += mean_random_displacement(&mut env, &mut rng, 500) / pits.len() as f32;
        assert!(env.is_irreversible(), "still in pit ({r}, {c})");
        // The free cell beside the pit, towards the arena's centre column.
        let beside = if c == 1 { (r, c + 1) } else { (r, c - 1) };
        let [bx, by] = layout.cell_center(beside.0, beside.1);
        let mut d = 0.0;
        for _ in 0..20 {
            env.set_state(&placed(&env, bx, by, 0.75)).expect("beside the pit");
            for _ in 0..20 {
                env.step(&[0.0; 8]).expect("settle");
            }
            d += mean_random_displacement(&mut env, &mut rng, 25) / 20.0;
            assert!(!env.is_irreversible(), "the cell beside pit ({r}, {c}) is floor");
        }
        outside += d / pits.len() as f32;
    }
    (inside, outside)
}

#[test]
fn inside_a_tar_pit_the_ant_struggles_to_move() {
    for cell in [2.0, 4.0] {
        // The default tar, and the empty pit of the first build.
        for holds in [true, false] {
            let mut cfg = AntConfig::trap_default().with_cell_size(cell);
            if !holds {
                (cfg.pit_drag, cfg.pit_joint_drag) = (0.0, 0.0);
            }
            let (inside, outside) = displacement_inside_and_outside(cfg);
            let ratio = inside / outside;
            let what = if holds { "tar" } else { "empty" };
            eprintln!(
                "cell {cell} m, {what} pit: inside {inside:.5} m/step, outside {outside:.5} m/step, ratio {ratio:.4}"
            );
            if holds {
                assert!(ratio <= 0.1, "cell {cell}: the tar does not hold the ant: ratio {ratio}");
            } else {
                assert!(ratio > 0.3, "cell {cell}: in an empty pit the ant moves about: ratio {ratio}");
            }
        }
    }
}

/// The scan that chose the defaults (docs/bullet.md): drag on the body parts alone leaves the
/// legs flailing at full speed; the joint torque is what holds the ant, more of it holds tighter.
#[test]
fn more_viscous_tar_holds_the_ant_tighter() {
    let mut last = f32::INFINITY;
    for (drag, joint) in [(0.0, 0.0), (50.0, 0.0), (50.0, 100.0), (50.0, 300.0), (50.0, 1000.0)] {
        let cfg = AntConfig {
            pit_drag: drag,
            pit_joint_drag: joint,
            ..AntConfig::trap_default().with_cell_size(2.0)
        };
        let (i, o) = displacement_inside_and_outside(cfg);
        let ratio = i / o;
        eprintln!("pit_drag {drag}, pit_joint_drag {joint}: inside {i:.5}, outside {o:.5}, ratio {ratio:.4}");
        assert!(ratio < last, "pit_drag {drag}, pit_joint_drag {joint}: ratio {ratio} not below {last}");
        last = ratio;
    }
}

#[test]
fn flips_are_reported_as_events_and_are_not_irreversible() {
    let f = trap(4.0);
    let mut env = f.make_ant().expect("env");
    // Tilted 80 degrees about x and spinning on: it goes over.
    let mut s = env.nominal_start();
    let half = 80f32.to_radians() / 2.0;
    s[2] = 0.6;
    s[3..7].copy_from_slice(&[half.sin(), 0.0, 0.0, half.cos()]);
    s[7 + 8 + 3] = 6.0;
    env.set_state(&s).expect("tilted");
    assert!(!env.is_flipped());
    let mut events = Vec::new();
    for _ in 0..60 {
        env.step(&[0.0; 8]).expect("step");
        env.drain_events(&mut events);
    }
    assert!(env.is_flipped() && env.up_z() < 0.0, "on its back: up_z = {}", env.up_z());
    let flips = events.iter().filter(|e| matches!(e, EnvEvent::Flipped { up_z } if *up_z < 0.0)).count();
    assert_eq!(flips as u64, env.flips());
    assert!(flips >= 1, "events {events:?}");
    assert!(!env.is_irreversible(), "a flip is not irreversible");
    assert_eq!(env.irreversible_kind(), None);
    assert_eq!(env.is_irreversible_state(&env.observe().state), Some(false));
    let mut more = Vec::new();
    env.drain_events(&mut more);
    assert!(more.is_empty(), "drained events are gone");
}

#[test]
fn with_flip_is_irreversible_a_flipped_ant_is_irreversible_and_an_upright_one_is_not() {
    let cfg = AntConfig { flip_is_irreversible: true, ..AntConfig::default().with_cell_size(2.0) };
    let f = AntFactory::new("ant-open", cfg).expect("ant-open");
    assert!(f.spec().has_irreversible_states, "a flip is an irreversible state of ant-open now");
    let mut env = f.make_ant().expect("env");
    let upright = env.nominal_start();
    env.set_state(&upright).expect("upright");
    assert!(!env.is_irreversible() && env.is_irreversible_state(&env.observe().state) == Some(false));
    // On its back: turned 180 degrees about x.
    let mut back = upright.clone();
    back[2] = 0.4;
    back[3..7].copy_from_slice(&[1.0, 0.0, 0.0, 0.0]);
    env.set_state(&back).expect("on its back");
    for _ in 0..20 {
        env.step(&[0.0; 8]).expect("step");
    }
    assert!(env.is_flipped(), "up_z = {}", env.up_z());
    assert!(env.is_irreversible(), "flipped counts as irreversible with the option");
    assert_eq!(env.is_irreversible_state(&env.observe().state), Some(true), "and the state says so");
    assert_eq!(env.irreversible_kind(), Some("flip"), "counted as a flip, not a trap fall");
    let mut sup = Supervisor::new(SupervisorConfig::default(), stream(3, "ant/sup"));
    let key = sup.manual_reset(&mut env, &ResetCause::Irreversible).expect("reset");
    assert_eq!(
        (key.as_str(), sup.by_cause()),
        ("irreversible:flip", &[("irreversible:flip".to_string(), 1)][..])
    );
    assert!(is_irreversible_cause(&key) && !env.is_flipped() && env.irreversible_kind().is_none());
    // The state rule and the env agree on a tilt either side of the threshold (90 degrees).
    for (deg, flipped) in [(60.0f32, false), (120.0, true)] {
        let half = deg.to_radians() / 2.0;
        let mut s = upright.clone();
        s[3..7].copy_from_slice(&[half.sin(), 0.0, 0.0, half.cos()]);
        assert_eq!(env.is_irreversible_state(&s), Some(flipped), "{deg} degrees");
    }
}

#[test]
fn the_kind_a_state_names_is_the_kind_the_env_reports_once_set_there() {
    for flip_is_irreversible in [false, true] {
        let cfg = AntConfig { flip_is_irreversible, ..AntConfig::trap_default().with_cell_size(2.0) };
        let f = AntFactory::new("ant-open-trap", cfg).expect("ant-open-trap");
        let mut env = f.make_ant().expect("env");
        let standing = env.nominal_start();
        // On its back (180 degrees about x), given as a quaternion of length 2: set_state
        // normalises it, and so must the state's own answer.
        let mut back = standing.clone();
        back[2] = 0.4;
        back[3..7].copy_from_slice(&[2.0, 0.0, 0.0, 0.0]);
        let &(r, c) = f.maze().trap_cells().first().expect("a pit");
        let [x, y] = f.maze().cell_center(r, c);
        let in_pit = placed(&env, x, y, -0.3);
        let mut in_pit_on_its_back = in_pit.clone();
        in_pit_on_its_back[3..7].copy_from_slice(&[1.0, 0.0, 0.0, 0.0]);
        let flip = flip_is_irreversible.then_some("flip");
        for (what, s, want) in [
            ("standing", &standing, None),
            ("on its back", &back, flip),
            ("in a pit", &in_pit, Some("trap")),
            ("in a pit on its back", &in_pit_on_its_back, Some("trap")),
        ] {
            let why = format!("{what}, flip_is_irreversible = {flip_is_irreversible}");
            env.set_state(s).expect(&why);
            assert_eq!(env.irreversible_kind(), want, "{why}: the env");
            assert_eq!(env.irreversible_kind_of_state(s), env.irreversible_kind(), "{why}: the state");
            assert_eq!(env.is_irreversible_state(s), Some(want.is_some()), "{why}: the label");
        }
    }
    let env = trap(2.0).make_ant().expect("env");
    assert_eq!(env.irreversible_kind_of_state(&[0.0; 3]), None, "a state of the wrong length");
}

#[test]
fn same_seed_same_trajectory_regardless_of_history() {
    let run = |history: usize| {
        let f = trap(2.0);
        let mut env = f.make(0).expect("env");
        let mut rng = stream(11, "ant/det");
        for _ in 0..history {
            env.step(&[0.3; 8]).expect("history");
        }
        env.manual_reset(&mut rng).expect("reset");
        let mut out = Vec::new();
        let mut a = [0.0f32; 8];
        for _ in 0..300 {
            a.iter_mut().for_each(|v| *v = rng.random_range(-1.0..=1.0));
            if env.step(&a).is_err() || env.is_irreversible() {
                env.manual_reset(&mut rng).expect("reset");
            }
            out.extend(env.observe().state.iter().map(|v| v.to_bits()));
        }
        out
    };
    let a = run(0);
    assert_eq!(a.len(), 300 * ANT_STATE_DIM);
    assert_eq!(a, run(0), "two fresh instances");
    assert_eq!(a, run(123), "an instance with a history");
}

#[test]
fn resets_and_goals_land_in_free_non_trap_cells() {
    let f = trap(2.0);
    let env = f.make_ant().expect("env");
    let l = f.maze();
    let mut rng = stream(5, "ant/spawn");
    for _ in 0..300 {
        let s = env.sample_initial_state(&mut rng);
        let g = env.sample_goal(&mut rng);
        for (x, y) in [(s[0], s[1]), (g[0], g[1])] {
            assert_eq!(l.cell_at(x, y), Some(rsa_envs_bullet::Cell::Free), "({x}, {y})");
            assert!(!l.over_pit(x, y));
        }
        assert_eq!(s[2], 0.75);
    }
}

#[test]
fn bad_input_is_reported() {
    let mut env = open(2.0).make_ant().expect("env");
    assert!(env.set_state(&[0.0; 5]).is_err());
    let mut s = env.nominal_start();
    s[0] = -5.0;
    assert!(env.set_state(&s).is_err(), "outside the arena");
    let mut s = env.nominal_start();
    s[3..7].copy_from_slice(&[0.0; 4]);
    assert!(env.set_state(&s).is_err(), "zero quaternion");
    let mut a = [0.0; 8];
    a[3] = f32::NAN;
    assert!(matches!(env.step(&a), Err(rsa_core::EnvError::NonFiniteAction { index: 3, .. })));
    env.step(&[5.0; 8]).expect("finite actions outside [-1, 1] are clamped");
    let e =
        AntFactory::new("ant-open", AntConfig { pit_depth: 0.2, ..AntConfig::trap_default() }).unwrap_err();
    assert!(e.to_string().contains("pit_depth"), "{e}");
}
