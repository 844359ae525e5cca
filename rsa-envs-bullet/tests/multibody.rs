//! The multibody layer against physics and kinematics computed by hand.

use approx::{assert_abs_diff_eq, assert_relative_eq};
use rsa_envs_bullet::{
    Actuation, Axis, BodyDesc, BodyPose, BoxDesc, IDENTITY_ROT, Joint, Link, LinkDesc, Mass, MediumDrag,
    MultiBodyDesc, MultiBodyState, Real, ShapeDesc, SphereDesc, World,
};

const G: Real = 9.81;

/// A massless fixed base with one link hanging `length` below a hinge about y at the base:
/// a physical pendulum of mass `m` with inertia `i_c` about its centre of mass.
fn pendulum(length: Real, m: Real, i_c: Real, joint: Joint) -> MultiBodyDesc {
    let base = BodyDesc { mass: Mass::Total(0.0), inertia: None, friction: 1.0, shapes: vec![] };
    let body = BodyDesc { mass: Mass::Total(m), inertia: Some([i_c; 3]), friction: 1.0, shapes: vec![] };
    let mut desc = MultiBodyDesc::fixed(base, [0.0, 0.0, 2.0]);
    desc.links.push(LinkDesc::new(None, joint, body).with_offsets([0.0; 3], [0.0, 0.0, -length]));
    desc
}

fn world() -> World {
    World::new_multibody([0.0, 0.0, -G]).expect("world")
}

#[test]
fn a_pendulum_swings_with_the_analytic_small_angle_period() {
    let (l, m, i_c) = (0.5, 1.0, 0.002);
    let mut w = world();
    let mb = w.add_multibody(&pendulum(l, m, i_c, Joint::revolute([0.0, 1.0, 0.0]))).expect("pendulum");
    let mut s = MultiBodyState::new(1);
    w.multibody_state(mb, &mut s).expect("state");
    s.q_mut()[0] = 0.05;
    w.set_multibody_state(mb, &s).expect("set");
    let dt = 0.0005;
    let (mut t, mut prev, mut crossings) = (0.0, 0.05, Vec::new());
    while crossings.len() < 5 {
        w.step_multibody(mb, None, dt, 1, &mut s).expect("step");
        t += dt;
        let q = s.q()[0];
        if prev > 0.0 && q <= 0.0 {
            // Linear interpolation of the downward zero crossing.
            crossings.push(t - dt * q / (q - prev));
        }
        prev = q;
        assert!(t < 20.0, "no oscillation");
    }
    let measured = (crossings[4] - crossings[0]) / 4.0;
    let analytic = 2.0 * std::f64::consts::PI as Real * ((i_c + m * l * l) / (m * G * l)).sqrt();
    assert_relative_eq!(measured, analytic, max_relative = 0.005);
}

#[test]
fn a_pd_motor_reaches_its_target_against_gravity() {
    let joint =
        Joint::revolute([0.0, 1.0, 0.0]).with_actuation(Actuation::Position { kp: 0.1, kd: 1.0, max: 50.0 });
    let mut w = world();
    let mb = w.add_multibody(&pendulum(0.5, 1.0, 0.002, joint)).expect("arm");
    let mut s = MultiBodyState::new(1);
    for target in [0.8, -0.4] {
        w.set_joint_targets(mb, &[target]).expect("target");
        for _ in 0..400 {
            w.step_multibody(mb, None, 0.005, 1, &mut s).expect("step");
        }
        assert_abs_diff_eq!(s.q()[0], target, epsilon = 0.01);
        assert_abs_diff_eq!(s.qdot()[0], 0.0, epsilon = 0.01); // settled
    }
    // A motor too weak to hold the arm horizontal sags: the torque bound is physical.
    // (Joint damping lets the saturated swing settle; it adds no torque at rest.)
    let weak = Joint::revolute([0.0, 1.0, 0.0])
        .with_actuation(Actuation::Position { kp: 0.1, kd: 1.0, max: 1.0 })
        .with_damping(1.0, 0.0);
    let mut w = world();
    let mb = w.add_multibody(&pendulum(0.5, 1.0, 0.002, weak)).expect("weak arm");
    w.set_joint_targets(mb, &[1.5]).expect("target");
    for _ in 0..1600 {
        w.step_multibody(mb, None, 0.005, 1, &mut s).expect("step");
    }
    // m g l sin(q) = 1 N m at equilibrium: q = asin(1 / 4.905).
    let expected = (1.0 / (G * 0.5)).asin();
    assert_abs_diff_eq!(s.q()[0], expected, epsilon = 0.01);
}

#[test]
fn joint_limits_hold_under_torque() {
    let joint = Joint::revolute([0.0, 1.0, 0.0])
        .with_limits(-0.3, 0.3)
        .with_actuation(Actuation::Torque { max: 10.0 });
    let mut w = world();
    let mb = w.add_multibody(&pendulum(0.5, 1.0, 0.002, joint)).expect("arm");
    let mut s = MultiBodyState::new(1);
    let (mut hi, mut lo) = (Real::MIN, Real::MAX);
    for k in 0..2000 {
        // 20 N m asked, clamped to 10: far beyond gravity's 4.9 N m.
        let tau = if (k / 250) % 2 == 0 { 20.0 } else { -20.0 };
        w.step_multibody(mb, Some(&[tau]), 0.002, 1, &mut s).expect("step");
        hi = hi.max(s.q()[0]);
        lo = lo.min(s.q()[0]);
    }
    assert!(hi < 0.3 + 0.01 && lo > -0.3 - 0.01, "q stayed in [{lo}, {hi}]");
    assert!(hi > 0.29 && lo < -0.29, "the torque drove the joint to both limits: [{lo}, {hi}]");
}

#[test]
fn link_points_follow_the_forward_kinematics_of_a_two_link_arm() {
    let (l1, l2) = (0.4, 0.3);
    let base = BodyDesc { mass: Mass::Total(0.0), inertia: None, friction: 1.0, shapes: vec![] };
    let seg = |len: Real| BodyDesc::from_shapes(1000.0, vec![ShapeDesc::capsule(0.02, len, Axis::X)]);
    let mut desc = MultiBodyDesc::fixed(base, [0.1, -0.2, 1.0]);
    let z = [0.0, 0.0, 1.0];
    desc.links
        .push(LinkDesc::new(None, Joint::revolute(z), seg(l1)).with_offsets([0.0; 3], [0.5 * l1, 0.0, 0.0]));
    desc.links.push(
        LinkDesc::new(Some(0), Joint::revolute(z), seg(l2))
            .with_offsets([0.5 * l1, 0.0, 0.0], [0.5 * l2, 0.0, 0.0]),
    );
    let mut w = World::new_multibody([0.0, 0.0, 0.0]).expect("world");
    let mb = w.add_multibody(&desc).expect("arm");
    let mut s = MultiBodyState::new(2);
    w.multibody_state(mb, &mut s).expect("state");
    for (a, b) in [(0.0, 0.0), (0.7, -1.2), (-2.0, 2.5), (3.0, 0.1)] {
        s.q_mut().copy_from_slice(&[a, b]);
        w.set_multibody_state(mb, &s).expect("set");
        let tip = w.link_point(mb, Link::Index(1), [0.5 * l2, 0.0, 0.0]).expect("tip");
        let elbow = w.link_point(mb, Link::Index(0), [0.5 * l1, 0.0, 0.0]).expect("elbow");
        let fk_tip = [0.1 + l1 * a.cos() + l2 * (a + b).cos(), -0.2 + l1 * a.sin() + l2 * (a + b).sin(), 1.0];
        let fk_elbow = [0.1 + l1 * a.cos(), -0.2 + l1 * a.sin(), 1.0];
        for k in 0..3 {
            assert!((tip[k] - fk_tip[k]).abs() < 1e-5, "q = ({a}, {b}): tip {tip:?} vs {fk_tip:?}");
            assert!((elbow[k] - fk_elbow[k]).abs() < 1e-5, "q = ({a}, {b}): elbow {elbow:?} vs {fk_elbow:?}");
        }
        let base = w.link_point(mb, Link::Base, [0.0, 0.0, 0.0]).expect("base");
        assert_eq!(base, [0.1, -0.2, 1.0]);
    }
}

/// A floating capsule "body" with two hinged legs, on a floor, plus a free box.
fn critter(w: &mut World) -> rsa_envs_bullet::MultiBodyId {
    w.add_static_box([5.0, 5.0, 0.5], [0.0, 0.0, -0.5], 0.5, 0.0).expect("floor");
    let torso = BodyDesc::from_shapes(5.0, vec![ShapeDesc::sphere(0.25)]);
    let leg = || BodyDesc::from_shapes(5.0, vec![ShapeDesc::capsule(0.08, 0.4, Axis::X)]);
    let mut desc = MultiBodyDesc::floating(torso, [0.0, 0.0, 0.6]);
    let act = Actuation::Torque { max: 5.0 };
    for sign in [1.0, -1.0] {
        let joint = Joint::revolute([0.0, 1.0, 0.0])
            .with_limits(-1.0, 1.0)
            .with_actuation(act)
            .with_damping(0.1, 0.05);
        let rot = if sign > 0.0 { IDENTITY_ROT } else { [0.0, 0.0, 1.0, 0.0] };
        desc.links.push(
            LinkDesc::new(None, joint, leg())
                .with_frame_rot(rot)
                .with_offsets([0.3 * sign, 0.0, 0.0], [0.2, 0.0, 0.0]),
        );
    }
    w.add_multibody(&desc).expect("critter")
}

fn torques(k: usize) -> [Real; 2] {
    let t = k as Real * 0.05;
    [5.0 * (3.0 * t).sin(), 5.0 * (2.0 * t + 1.0).cos()]
}

#[test]
fn state_set_get_round_trips_bit_exactly() {
    let mut w = world();
    let mb = critter(&mut w);
    let flat: Vec<Real> = vec![
        0.3,
        -0.2,
        0.7,
        0.1,
        -0.2,
        0.3,
        0.927_361_85,
        0.4,
        -0.6,
        0.5,
        -0.25,
        0.125,
        1.5,
        -2.0,
        0.75,
        3.0,
        -4.0,
    ];
    let s = MultiBodyState::from_flat(flat.clone()).expect("17 = 13 + 2 x 2");
    w.set_multibody_state(mb, &s).expect("set");
    let mut back = MultiBodyState::new(2);
    w.multibody_state(mb, &mut back).expect("get");
    assert_eq!(back.as_slice(), flat.as_slice());
    assert_eq!(
        (back.base_pos(), back.q(), back.qdot()),
        ([0.3, -0.2, 0.7], &[0.4, -0.6][..], &[3.0, -4.0][..])
    );
    // A free box next to the multibody: its pose round-trips too, and it falls under gravity.
    let cube_desc = BoxDesc {
        half: [0.025; 3],
        mass: 0.1,
        pos: [2.0, 0.0, 1.0],
        rot: IDENTITY_ROT,
        friction: 1.0,
        restitution: 0.0,
        contact_stiffness: 0.0,
        contact_damping: 0.0,
    };
    let cube = w.add_box(&cube_desc).expect("box");
    let pose = BodyPose {
        pos: [2.0, 1.0, 0.5],
        rot: [0.0, 0.6, 0.0, 0.8],
        lin_vel: [0.1, 0.0, 0.0],
        ang_vel: [0.0, 0.0, 0.5],
    };
    w.set_body_pose(cube, &pose).expect("set box");
    // A soft contact needs both a stiffness and a damping.
    assert!(w.add_box(&BoxDesc { pos: [3.0, 0.0, 1.0], contact_stiffness: 100.0, ..cube_desc }).is_err());
    assert_eq!(w.body_pose(cube).expect("box pose"), pose);
    let ball = w
        .add_sphere(&SphereDesc {
            radius: 0.1,
            mass: 1.0,
            pos: [-2.0, 0.0, 1.0],
            friction: 0.5,
            restitution: 0.0,
            no_rotation: false,
        })
        .expect("sphere");
    let mut out = MultiBodyState::new(2);
    for k in 0..300 {
        w.step_multibody(mb, Some(&torques(k)), 0.01, 1, &mut out).expect("step");
    }
    let rest = w.body_pose(cube).expect("box pose");
    assert_abs_diff_eq!(rest.pos[2], 0.025, epsilon = 0.005); // the cube rests on the floor
    let ball = w.body_state(ball).expect("sphere state");
    assert_abs_diff_eq!(ball.pos[2], 0.1, epsilon = 0.005); // the sphere rests on the floor
}

#[test]
fn same_commands_give_bit_identical_trajectories() {
    let run = |history: usize| {
        let mut w = world();
        let mb = critter(&mut w);
        let mut s = MultiBodyState::new(2);
        w.multibody_state(mb, &mut s).expect("state");
        let start = s.clone();
        for k in 0..history {
            w.step_multibody(mb, Some(&torques(k + 17)), 0.01, 5, &mut s).expect("history");
        }
        w.set_multibody_state(mb, &start).expect("reset");
        let mut out = Vec::new();
        for k in 0..400 {
            w.step_multibody(mb, Some(&torques(k)), 0.01, 5, &mut s).expect("step");
            out.extend_from_slice(s.as_slice());
        }
        out
    };
    let a = run(0);
    assert_eq!(a, run(0), "two fresh worlds");
    assert!(a.iter().all(|v| v.is_finite()));
    // The legs moved the body: the trajectory is not trivially constant.
    assert!((a[a.len() - 17] - a[0]).abs() + (a[a.len() - 16] - a[1]).abs() > 0.01);
    assert_eq!(a, run(100), "a world with a history, reset to the same state");
}

#[test]
fn bad_descriptions_name_the_item() {
    let mut w = world();
    let mut desc = pendulum(0.5, 1.0, 0.002, Joint::revolute([0.0, 0.0, 0.0]));
    let e = w.add_multibody(&desc).unwrap_err();
    assert!(e.to_string().contains("links[0].joint.axis"), "{e}");
    desc.links[0].joint = Joint::revolute([0.0, 1.0, 0.0]);
    desc.links[0].parent = Some(0);
    let e = w.add_multibody(&desc).unwrap_err();
    assert!(e.to_string().contains("links[0].parent"), "{e}");
    desc.links[0].parent = None;
    desc.links[0].body.shapes.push(ShapeDesc::sphere(-1.0));
    let e = w.add_multibody(&desc).unwrap_err();
    assert!(e.to_string().contains("links[0].shapes[0]"), "{e}");
    let mut rigid = World::new([0.0, 0.0, -G]).expect("rigid world");
    let e = rigid.add_multibody(&pendulum(0.5, 1.0, 0.002, Joint::revolute([0.0, 1.0, 0.0]))).unwrap_err();
    assert!(e.to_string().contains("World::new_multibody"), "{e}");
    let mut s = MultiBodyState::new(3);
    let mb = w.add_multibody(&pendulum(0.5, 1.0, 0.002, Joint::revolute([0.0, 1.0, 0.0]))).expect("ok");
    assert!(w.multibody_state(mb, &mut s).is_err(), "wrong dof is an error, not a crash");
    assert!(w.set_joint_commands(mb, &[Real::NAN]).is_err());
}

#[test]
fn an_explicit_pd_joint_settles_at_the_static_offset_and_its_soft_limit_holds() {
    // Pendulum m = 1 kg, l = 0.5 m held horizontal-ish: kp (target - q) = m g l sin(q) at rest.
    let (kp, kd) = (200.0, 5.0);
    let pd = Actuation::Pd { kp, kd, max: 50.0, limit_stiffness: 2000.0, limit_damping: 10.0 };
    let joint = Joint::revolute([0.0, 1.0, 0.0]).with_actuation(pd).with_limits(-1.0, 0.5);
    let mut w = world();
    let mb = w.add_multibody(&pendulum(0.5, 1.0, 0.002, joint)).expect("arm");
    let mut s = MultiBodyState::new(1);
    w.set_joint_targets(mb, &[0.3]).expect("target");
    for _ in 0..4000 {
        w.step_multibody(mb, None, 0.001, 1, &mut s).expect("step");
    }
    let q = s.q()[0];
    // Gravity pulls the pendulum back towards q = 0 (it hangs along -z; q rotates it about y).
    let residual = kp * (0.3 - q) - 1.0 * G * 0.5 * q.sin();
    assert_abs_diff_eq!(residual, 0.0, epsilon = 1e-2);
    assert_abs_diff_eq!(s.qdot()[0], 0.0, epsilon = 1e-3);
    // A target beyond the upper limit: the soft limit stops the joint just past 0.5.
    w.set_joint_targets(mb, &[1.4]).expect("target");
    let mut peak: Real = 0.0;
    for _ in 0..4000 {
        w.step_multibody(mb, None, 0.001, 1, &mut s).expect("step");
        peak = peak.max(s.q()[0]);
    }
    let q = s.q()[0];
    assert!(q > 0.5 && q < 0.56 && peak < 0.6, "q {q}, peak {peak}");
    // The PD part is clamped: with max 0.1 N m it cannot lift the 2.45 N m pendulum far.
    let weak = Actuation::Pd { kp, kd, max: 0.1, limit_stiffness: 0.0, limit_damping: 0.0 };
    let mut w = world();
    let mb = w
        .add_multibody(&pendulum(0.5, 1.0, 0.002, Joint::revolute([0.0, 1.0, 0.0]).with_actuation(weak)))
        .expect("weak");
    w.set_joint_targets(mb, &[1.0]).expect("target");
    for _ in 0..4000 {
        w.step_multibody(mb, None, 0.001, 1, &mut s).expect("step");
    }
    assert_abs_diff_eq!(s.q()[0], 0.0, epsilon = 0.05);
}

#[test]
fn solver_iterations_are_settable_within_bounds() {
    let mut w = world();
    w.set_solver_iterations(4).expect("4 iterations");
    assert!(w.set_solver_iterations(0).is_err());
    assert!(w.set_solver_iterations(1001).is_err());
    let mut rigid = World::new([0.0, 0.0, -G]).expect("rigid world");
    rigid.set_solver_iterations(20).expect("rigid worlds too");
}

#[test]
fn a_body_falling_through_a_medium_reaches_the_terminal_speed_g_over_c() {
    let c = 5.0;
    let mut w = world();
    w.add_medium([-1.0, -1.0, -100.0], [1.0, 1.0, 100.0], MediumDrag { linear: c, angular: c, joint: 0.0 })
        .expect("medium");
    let ball = |x: Real| {
        MultiBodyDesc::floating(BodyDesc::from_shapes(5.0, vec![ShapeDesc::sphere(0.1)]), [x, 0.0, 50.0])
    };
    let (inside, outside) =
        (w.add_multibody(&ball(0.0)).expect("in"), w.add_multibody(&ball(10.0)).expect("out"));
    let (mut s_in, mut s_out) = (MultiBodyState::new(0), MultiBodyState::new(0));
    let dt = 0.001;
    for _ in 0..2000 {
        w.step_multibody(inside, None, dt, 1, &mut s_in).expect("step");
        w.multibody_state(outside, &mut s_out).expect("state");
    }
    let (v_in, v_out) = (s_in.base_lin_vel()[2], s_out.base_lin_vel()[2]);
    // 2 s = 10 time constants: the speed is g / c to within e^-10.
    assert_relative_eq!(v_in, -G / c, max_relative = 0.01); // inside
    assert_relative_eq!(v_out, -G * 2.0, max_relative = 0.01); // outside falls freely
}

#[test]
fn a_medium_brakes_a_joint_implicitly_at_any_viscosity() {
    // A link turning about the vertical (no gravity torque) under a constant torque, through a
    // rotor: its speed tends to torque / b, and stays stable at b dt / armature = 1000.
    let (torque, armature) = (2.0, 0.1);
    for (b, dt) in [(10.0, 0.001), (1e4, 0.01)] {
        let joint = Joint::revolute([0.0, 0.0, 1.0])
            .with_actuation(Actuation::Torque { max: 10.0 })
            .with_damping(0.0, armature);
        let mut w = world();
        w.add_medium([-5.0; 3], [5.0; 3], MediumDrag { linear: 0.0, angular: 0.0, joint: b })
            .expect("medium");
        let mb = w.add_multibody(&pendulum(0.5, 1.0, 0.002, joint)).expect("arm");
        let mut s = MultiBodyState::new(1);
        let steps = (2.0 / dt) as usize;
        w.set_joint_commands(mb, &[torque]).expect("torque");
        for _ in 0..steps {
            w.step_multibody(mb, None, dt, 1, &mut s).expect("step");
        }
        let qd = s.qdot()[0];
        assert!((qd / (torque / b) - 1.0).abs() < 0.02, "b {b}: {qd} rad/s vs terminal {}", torque / b);
    }
}

#[test]
fn bad_media_are_reported() {
    let drag = MediumDrag { linear: 1.0, angular: 1.0, joint: 1.0 };
    let mut rigid = World::new([0.0, 0.0, -G]).expect("rigid world");
    assert!(rigid.add_medium([0.0; 3], [1.0; 3], drag).is_err(), "a rigid world has no multibodies");
    let mut w = world();
    assert!(w.add_medium([1.0, 0.0, 0.0], [0.0, 1.0, 1.0], drag).is_err(), "lo > hi");
    assert!(w.add_medium([0.0; 3], [1.0; 3], MediumDrag { joint: -1.0, ..drag }).is_err(), "negative drag");
    assert!(w.add_medium([0.0; 3], [Real::NAN, 1.0, 1.0], drag).is_err(), "non-finite box");
    w.add_medium([0.0; 3], [1.0; 3], drag).expect("a good medium");
}
