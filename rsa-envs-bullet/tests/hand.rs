//! Physics behaviour of the hand tasks: forward kinematics, PD motors, reachable goals, the cube
//! resting on and dropping off the palm, determinism and blow-up handling.

use approx::assert_abs_diff_eq;
use rsa_core::{Env, EnvError, EnvFactory};
use rsa_envs_bullet::{
    Frame, GR_WORLD_MEETING_OFFSET, HandDrive, HandManipulate, HandManipulateConfig, HandManipulateFactory,
    HandReachConfig, HandReachFactory, InverseKinematics, MANIPULATE_INITIAL_POSE, Quat, REACH_INITIAL_POSE,
    fingertips, random_configuration,
};

fn reach() -> HandReachFactory {
    HandReachFactory::new("hand-reach", HandReachConfig::default()).expect("factory")
}

fn manipulate() -> HandManipulateFactory {
    HandManipulateFactory::new("hand-manipulate", HandManipulateConfig::default()).expect("factory")
}

fn upright() -> Frame {
    Frame { pos: [0.0; 3], rot: Quat::IDENTITY }
}

fn l2(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| (x - y) * (x - y)).sum::<f64>().sqrt()
}

#[test]
fn fingertip_sites_agree_with_forward_kinematics_of_the_joint_angles() {
    let f = reach();
    let mut env = f.make_reach().expect("env");
    let mut rng = rsa_core::stream(1, "fk");
    let mut worst: f64 = 0.0;
    for _ in 0..20 {
        // A random configuration set directly, then one reached by the motors.
        let q = random_configuration(f.model(), &mut rng);
        let mut s = vec![0.0f32; 63];
        for (k, v) in q.iter().enumerate() {
            s[k] = *v as f32;
        }
        env.set_state(&s).expect("set");
        let q_f32: Vec<f64> = s[..24].iter().map(|&v| f64::from(v)).collect();
        worst = worst.max(l2(&env.fingertips(), &fingertips(f.model(), upright(), &q_f32)));
        let a = f.model().action_for(&random_configuration(f.model(), &mut rng));
        for _ in 0..5 {
            env.step(&a).expect("step");
        }
        worst = worst.max(l2(&env.fingertips(), &fingertips(f.model(), upright(), &env.joint_angles())));
    }
    assert!(worst < 1e-5, "Bullet's sites are {worst} m from the Rust forward kinematics");
}

#[test]
fn pd_motors_bring_every_joint_to_its_target() {
    for (drive, n) in [(HandDrive::PdTorque, 10), (HandDrive::BulletMotor, 3)] {
        let mut cfg = HandReachConfig::default();
        cfg.hand.drive = drive;
        pd_reaches_targets(&HandReachFactory::new("hand-reach", cfg).expect("factory"), n);
    }
}

fn pd_reaches_targets(f: &HandReachFactory, n: usize) {
    let mut env = f.make_reach().expect("env");
    let mut rng = rsa_core::stream(2, "pd");
    for _ in 0..n {
        let q = random_configuration(f.model(), &mut rng);
        let a = f.model().action_for(&q);
        for _ in 0..40 {
            env.step(&a).expect("step");
        }
        let got = env.joint_angles();
        let o = env.observe();
        for (k, j) in f.model().joints.iter().enumerate() {
            assert!((got[k] - q[k]).abs() < 0.01, "{}: {} for target {}", j.name, got[k], q[k]);
            assert!(o.state[24 + k].abs() < 0.01, "{} still moves at {} rad/s", j.name, o.state[24 + k]);
        }
    }
}

#[test]
fn commanding_a_goals_configuration_reaches_it_within_eps() {
    let f = reach();
    let mut env = f.make_reach().expect("env");
    let spec = f.spec().clone();
    let mut rng = rsa_core::stream(3, "goals");
    let mut reset_rng = rsa_core::stream(3, "resets");
    let mut worst: f64 = 0.0;
    for _ in 0..20 {
        env.manual_reset(&mut reset_rng).expect("reset");
        let q = random_configuration(f.model(), &mut rng);
        let goal: Vec<f32> = fingertips(f.model(), upright(), &q).iter().map(|&v| v as f32).collect();
        let a = f.model().action_for(&q);
        for _ in 0..40 {
            env.step(&a).expect("step");
        }
        let o = env.observe();
        let d = spec.success.distance(&o.achieved_goal, &goal);
        worst = worst.max(f64::from(d));
        assert!(spec.success.is_success(&o.achieved_goal, &goal), "missed by {d} m (eps 0.01)");
    }
    assert!(worst < 0.005, "worst miss {worst} m");
    // About 10% of the goals are the initial pose's fingertips.
    let nominal: Vec<f32> = env.nominal_start()[48..].to_vec();
    let n = (0..1000).filter(|_| env.sample_goal(&mut rng) == nominal).count();
    assert!((60..=140).contains(&n), "{n} of 1000 goals are the initial pose");
}

fn idle(f: &HandManipulateFactory) -> Vec<f32> {
    f.model().action_for(&MANIPULATE_INITIAL_POSE.map(f64::from))
}

#[test]
fn the_cube_rests_on_the_idle_palm_for_1000_steps() {
    let f = manipulate();
    let mut env = f.make_manipulate().expect("env");
    let a = idle(&f);
    let (p0, r0) = env.cube();
    for t in 0..1000 {
        env.step(&a).expect("step");
        assert!(!env.is_irreversible(), "dropped at step {t}");
    }
    let (p, r) = env.cube();
    let moved = l2(&p, &p0);
    assert!(moved < 0.005, "the cube crept {moved} m");
    assert!(r.angle_to(r0) < 0.05, "the cube turned {} rad", r.angle_to(r0));
    assert_abs_diff_eq!(p[2] - env.palm_face_z(), 0.025, epsilon = 0.002); // resting on the palm
    // From rho_0 too (noisy pose, shifted and turned cube).
    let mut rng = rsa_core::stream(4, "rest");
    for _ in 0..5 {
        env.manual_reset(&mut rng).expect("reset");
        for _ in 0..200 {
            env.step(&a).expect("step");
        }
        assert!(!env.is_irreversible());
    }
}

#[test]
fn a_soft_cube_contact_sinks_by_its_weight_over_the_stiffness_and_stays_in_the_hand() {
    // At rest on the level idle palm the four corner contacts of the cube's face carry its weight:
    // springs of stiffness k per contact point sink by m g / 4k (0.1 kg at 200 N/m: 1.2 mm),
    // Bullet's rigid contact by ~0.
    let sink = |k: f32, d: f32| {
        let cfg = HandManipulateConfig {
            cube_contact_stiffness: k,
            cube_contact_damping: d,
            ..HandManipulateConfig::default()
        };
        let f = HandManipulateFactory::new("hand-manipulate", cfg).expect("factory");
        let mut env = f.make_manipulate().expect("env");
        let a = idle(&f);
        for t in 0..250 {
            env.step(&a).expect("step");
            assert!(!env.is_irreversible(), "k {k}: dropped at step {t}");
        }
        env.palm_face_z() + 0.025 - env.cube().0[2]
    };
    let (rigid, soft, stiffer) = (sink(0.0, 0.0), sink(200.0, 10.0), sink(2000.0, 30.0));
    let expected = 0.1 * 9.81 / (4.0 * 200.0);
    assert_abs_diff_eq!(rigid, 0.0, epsilon = 0.001);
    assert_abs_diff_eq!(soft, expected, epsilon = 0.3 * expected);
    assert!(stiffer > rigid && stiffer < 0.3 * soft, "k 2000 sinks {stiffer} m against {soft} at k 200");
    // Half a soft contact is an error naming both fields.
    let bad = HandManipulateConfig { cube_contact_stiffness: 200.0, ..HandManipulateConfig::default() };
    let e = HandManipulateFactory::new("hand-manipulate", bad).unwrap_err().to_string();
    assert!(e.contains("cube_contact_stiffness") && e.contains("cube_contact_damping"), "{e}");
}

fn tilt(f: &HandManipulateFactory, env: &mut HandManipulate, joint: usize, unit: f32) -> usize {
    let mut a = idle(f);
    a[joint] = unit;
    (1..=200)
        .find(|_| {
            env.step(&a).expect("step");
            env.is_irreversible()
        })
        .unwrap_or(usize::MAX)
}

#[test]
fn tilting_the_hand_drops_the_cube_for_good() {
    let f = manipulate();
    let mut rng = rsa_core::stream(5, "drop");
    // WRJ0 fully back (40 degrees) and forward (28); WRJ1 turns the upturned palm about the
    // vertical and cannot tilt it.
    for (joint, unit) in [(1usize, -1.0f32), (1, 1.0)] {
        let mut env = f.make_manipulate().expect("env");
        let t = tilt(&f, &mut env, joint, unit);
        assert!(t < 200, "tilting actuator {joint} to {unit} did not drop the cube");
        let (p, _) = env.cube();
        // Absorbing: random actions, then every finger flexed and the palm levelled, never bring it back.
        for _ in 0..300 {
            let a: Vec<f32> = (0..20).map(|_| rsa_core::uniform(&mut rng, -1.0, 1.0)).collect();
            env.step(&a).expect("step");
            assert!(env.is_irreversible(), "left the dropped state");
        }
        let mut scoop = vec![1.0f32; 20];
        scoop[0] = idle(&f)[0];
        scoop[1] = idle(&f)[1];
        for _ in 0..200 {
            env.step(&scoop).expect("step");
            assert!(env.is_irreversible(), "left the dropped state");
        }
        let (q, _) = env.cube();
        assert!(q[2] < env.palm_face_z() - 0.2, "the cube lies on the floor (z {}, was {})", q[2], p[2]);
    }
}

#[test]
fn same_state_and_actions_give_the_same_future_whatever_the_history() {
    let f = manipulate();
    let mut a = f.make_manipulate().expect("a");
    let mut b = f.make_manipulate().expect("b");
    let mut rng = rsa_core::stream(6, "hist");
    for _ in 0..50 {
        let u: Vec<f32> = (0..20).map(|_| rsa_core::uniform(&mut rng, -0.3, 0.3)).collect();
        b.step(&u).expect("history");
    }
    let s0 = a.sample_initial_state(&mut rng);
    a.set_state(&s0).expect("a");
    b.set_state(&s0).expect("b");
    for _ in 0..100 {
        let u: Vec<f32> = (0..20).map(|_| rsa_core::uniform(&mut rng, -1.0, 1.0)).collect();
        let (ra, rb) = (a.step(&u), b.step(&u));
        assert_eq!(ra.is_ok(), rb.is_ok());
        let bits = |e: &HandManipulate| e.observe().state.iter().map(|v| v.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(&a), bits(&b));
    }
}

#[test]
fn a_blow_up_is_an_error_remembered_until_a_reset() {
    let f = manipulate();
    let mut env = f.make_manipulate().expect("env");
    let mut s = env.nominal_start();
    s[48 + 2] = 1e3; // the cube shot up at 1 km/s
    env.set_state(&s).expect("set");
    let e = env.step(&[0.0; 20]).unwrap_err();
    assert!(matches!(e, EnvError::PhysicsBlowUp { .. }), "{e}");
    assert!(matches!(env.step(&[0.0; 20]), Err(EnvError::PhysicsBlowUp { .. })));
    env.manual_reset(&mut rsa_core::stream(7, "r")).expect("reset");
    env.step(&[0.0; 20]).expect("steps again");
    assert!(matches!(env.step(&[f32::NAN; 20]), Err(EnvError::NonFiniteAction { index: 0, .. })));
    let bad = HandManipulateConfig { cube_size: 0.5, ..HandManipulateConfig::default() };
    let e = HandManipulateFactory::new("hand-manipulate", bad).unwrap_err().to_string();
    assert!(e.contains("cube_size"), "{e}");
}

#[test]
fn opening_the_fingers_that_hold_the_cube_on_a_tilted_palm_drops_it() {
    let f = manipulate();
    let mut env = f.make_manipulate().expect("env");
    // Curl the four fingers up into a wall (J2 = 1.2 rad), then tilt the palm 40 degrees towards
    // them (WRJ0 at -0.698): the cube slides against the fingers and is held there.
    let mut q = MANIPULATE_INITIAL_POSE.map(f64::from);
    let j2 = ["FFJ2", "MFJ2", "RFJ2", "LFJ2"]
        .map(|n| f.model().joints.iter().position(|j| j.name == n).expect("joint"));
    for &j in &j2 {
        q[j] = 1.2;
    }
    let mut hold = f.model().action_for(&q);
    for _ in 0..30 {
        env.step(&hold).expect("curl");
    }
    hold[1] = -1.0;
    let (p0, _) = env.cube();
    for t in 0..150 {
        env.step(&hold).expect("tilt");
        assert!(!env.is_irreversible(), "dropped while held, step {t}");
    }
    let (p1, _) = env.cube();
    assert!(p1[1] > p0[1] + 0.02, "the cube slid towards the fingers: y {} -> {}", p0[1], p1[1]);
    // Open the fingers, palm still tilted: the cube slides off over them.
    for &j in &j2 {
        q[j] = 0.0;
    }
    let mut open = f.model().action_for(&q);
    open[1] = -1.0;
    let t = (1..=100).find(|_| {
        env.step(&open).expect("open");
        env.is_irreversible()
    });
    assert!(t.is_some(), "opening the hand did not drop the cube");
    let mut rng = rsa_core::stream(8, "after");
    for _ in 0..200 {
        let a: Vec<f32> = (0..20).map(|_| rsa_core::uniform(&mut rng, -1.0, 1.0)).collect();
        env.step(&a).expect("step");
        assert!(env.is_irreversible(), "left the dropped state");
    }
}

/// HandReach's default goals are GR's `_sample_goal`: the thumb and one other finger meet near
/// `palm + meeting_offset` (GR's (0, -0.09, 0.05) in this hand's axes; each 5 mm short of the meeting point, so the two tips are at most
/// 1 cm apart); the other three tips stay where the initial pose has them; 10 % of goals are the
/// initial pose whole. The random-configuration goals of the first build stay an option.
#[test]
fn reach_goals_follow_gr_thumb_and_one_finger_meeting_above_the_palm() {
    let f = reach();
    let env = f.make_reach().expect("env");
    let initial: Vec<f32> = env.nominal_start()[48..].to_vec();
    let mut rng = rsa_core::stream(9, "gr-goals");
    let (mut moved_fingers, mut whole_initial, mut far) = ([0usize; 4], 0, 0.0f32);
    for _ in 0..2000 {
        let g = env.sample_goal(&mut rng);
        let moved: Vec<usize> =
            (0..5).filter(|&k| g[3 * k..3 * k + 3] != initial[3 * k..3 * k + 3]).collect();
        if moved.is_empty() {
            whole_initial += 1;
            continue;
        }
        assert_eq!(moved.len(), 2, "exactly two tips move: {moved:?}");
        assert_eq!(moved[1], 4, "one of them is the thumb: {moved:?}");
        moved_fingers[moved[0]] += 1;
        let gap: f32 = (0..3).map(|k| (g[3 * moved[0] + k] - g[12 + k]).powi(2)).sum::<f32>().sqrt();
        assert!(gap <= 0.0100 + 1e-5, "the two tips stop 5 mm short of one point: gap {gap}");
        for &k in &moved {
            let d: f32 = (0..3).map(|j| (g[3 * k + j] - initial[3 * k + j]).powi(2)).sum::<f32>().sqrt();
            far = far.max(d);
        }
    }
    assert!((140..=260).contains(&whole_initial), "{whole_initial} of 2000 goals are the initial pose");
    assert!(moved_fingers.iter().all(|&n| n > 350), "the finger is drawn uniformly: {moved_fingers:?}");
    eprintln!("GR goals: fingers {moved_fingers:?}, largest tip move {far:.3} m");
    assert!(far < 0.2, "a moved tip travels {far} m: the meeting point is not near the hand");
    let rc = HandReachConfig {
        goals: rsa_envs_bullet::ReachGoals::RandomConfiguration,
        ..HandReachConfig::default()
    };
    let f = HandReachFactory::new("hand-reach", rc).expect("factory");
    let env = f.make_reach().expect("env");
    let g = env.sample_goal(&mut rng);
    let moved = (0..5).filter(|&k| g[3 * k..3 * k + 3] != initial[3 * k..3 * k + 3]).count();
    assert!(moved == 5 || moved == 0, "random configurations move every tip ({moved})");
}

/// GR's meeting point lies where our hand can bring the thumb and a finger together: among
/// random joint configurations some put both tips within 2 cm of it (a coarse check; the test
/// below asks for whole goals within eps).
#[test]
fn gr_meeting_point_is_within_reach_of_thumb_and_index() {
    let f = reach();
    let env = f.make_reach().expect("env");
    let initial: Vec<f64> = HandReachConfig::default().initial_pose.iter().map(|&v| f64::from(v)).collect();
    let palm = rsa_envs_bullet::palm_frame(f.model(), upright(), &initial).pos;
    let offset = HandReachConfig::default().meeting_offset.map(f64::from);
    let meeting: Vec<f64> = (0..3).map(|k| palm[k] + offset[k]).collect();
    let mut rng = rsa_core::stream(4, "reach-check");
    let mut best = f64::INFINITY;
    for _ in 0..20_000 {
        let q = random_configuration(f.model(), &mut rng);
        let t = fingertips(f.model(), upright(), &q);
        let d = |k: usize| l2(&t[3 * k..3 * k + 3], &meeting);
        best = best.min(d(0).max(d(4)));
    }
    drop(env);
    eprintln!("closest thumb + index pair to GR's meeting point over 20k random configurations: {best:.4} m");
    assert!(best < 0.02, "the thumb and index never get within {best} m of the meeting point");
}

/// GR's goals are within reach of the motors (issue #16): for 40 goals of the default sampler, the
/// configuration closest to the goal (inverse kinematics from the initial pose and four random
/// finger poses), commanded as one constant action for a 50-step episode from rho_0, ends within
/// eps for at least 90 % of the goals. With GR's offset read unrotated in this hand's axes (the
/// first builds' goals) the closest configuration misses the median goal by more than 2 eps.
#[test]
fn gr_goals_are_reached_within_eps_by_one_constant_action() {
    let f = reach();
    let mut env = f.make_reach().expect("env");
    let eps = f.config().eps;
    let ik = InverseKinematics::new(f.model(), upright());
    let initial = REACH_INITIAL_POSE.map(f64::from);
    let mut rng = rsa_core::stream(11, "gr-feasibility");
    let closest = |goal: &[f32], rng: &mut rsa_core::Rng| {
        let g: Vec<f64> = goal.iter().map(|&v| f64::from(v)).collect();
        let mut starts = vec![initial];
        for _ in 0..4 {
            let mut q = random_configuration(f.model(), rng);
            q[..2].copy_from_slice(&initial[..2]);
            starts.push(q);
        }
        ik.closest(&g, &starts)
    };
    let mut reached = Vec::new();
    for _ in 0..40 {
        let goal = env.sample_goal(&mut rng);
        let action = f.model().action_for(&closest(&goal, &mut rng).q);
        env.manual_reset(&mut rng).expect("reset");
        for _ in 0..50 {
            env.step(&action).expect("step");
        }
        reached.push(f.spec().success.distance(&env.observe().achieved_goal, &goal));
    }
    let unrotated = HandReachConfig { meeting_offset: GR_WORLD_MEETING_OFFSET, ..HandReachConfig::default() };
    let old = HandReachFactory::new("hand-reach", unrotated).expect("factory").make_reach().expect("env");
    let mut missed: Vec<f64> =
        (0..40).map(|_| closest(&old.sample_goal(&mut rng), &mut rng).distance).collect();
    reached.sort_by(f32::total_cmp);
    missed.sort_by(f64::total_cmp);
    let within = reached.iter().filter(|&&d| d < eps).count();
    eprintln!(
        "GR goals: {within} of 40 within eps, median {:.4} m, worst {:.4} m; unrotated offset: kinematic median {:.4} m",
        reached[20], reached[39], missed[20]
    );
    assert!(within >= 36, "only {within} of 40 GR goals reached within {eps} m: {reached:?}");
    assert!(
        missed[20] > 2.0 * f64::from(eps),
        "the unrotated meeting point is in reach after all: {missed:?}"
    );
}
