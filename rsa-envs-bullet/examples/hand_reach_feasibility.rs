//! Can the rebuilt hand reach HandReach's goals? For goals drawn by the env's own sampler, the best
//! final fingertip distance of (1) one constant action held for a 50-step episode (the physics) and
//! (2) any joint configuration within the ranges and couplings (the geometry), with the error split
//! between the two tips GR moves and the three it leaves at the initial pose.
//!
//! `cargo run --release -p rsa-envs-bullet --example hand_reach_feasibility -- [goals] [seed] [toml]`
//! (defaults 150 goals, seed 0; `toml` is a `HandReachConfig` fragment, e.g.
//! `'meeting_offset = [0.0, -0.09, 0.05]'`, the unrotated offset of the first builds; the JSON
//! report follows the table.)

use rsa_core::{Env, EnvError, Rng};
use rsa_envs_bullet::{
    Frame, HAND_ACTUATORS, HAND_FINGERTIPS, HAND_JOINTS, HandModel, HandReach, HandReachConfig,
    HandReachFactory, InverseKinematics, Quat, random_configuration,
};

/// GR's episode: the constant action is held for this many control steps.
const EPISODE_STEPS: usize = 50;
/// Coordinates of the five fingertips.
const TIPS: usize = 3 * HAND_FINGERTIPS;
/// Random restarts of the kinematic search (besides the initial pose).
const KIN_RESTARTS: usize = 12;
/// Gauss-Newton rollouts and random-search rollouts of the action search per goal.
const GN_ROLLOUTS: usize = 12;
const ES_ROLLOUTS: usize = 24;
/// rho_0 draws on which the found action is replayed.
const RHO0_DRAWS: usize = 3;
const FINGERS: [&str; HAND_FINGERTIPS] = ["ff", "mf", "rf", "lf", "th"];

fn sq_dist(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| (x - y) * (x - y)).sum()
}

/// Per-tip distances.
fn tip_errors(t: &[f64; TIPS], g: &[f64; TIPS]) -> [f64; HAND_FINGERTIPS] {
    std::array::from_fn(|k| sq_dist(&t[3 * k..3 * k + 3], &g[3 * k..3 * k + 3]).sqrt())
}

/// L2 over the tips in `mask` (true) or not in it (false).
fn split(e: &[f64; HAND_FINGERTIPS], moved: &[bool; HAND_FINGERTIPS], which: bool) -> f64 {
    e.iter().zip(moved).filter(|(_, m)| **m == which).map(|(v, _)| v * v).sum::<f64>().sqrt()
}

/// Holds the action commanding `x` for one episode from `start`; the final tips and joint angles.
fn rollout(
    env: &mut HandReach,
    model: &HandModel,
    kin: &InverseKinematics,
    start: &[f32],
    x: &[f64; HAND_ACTUATORS],
) -> Result<([f64; TIPS], [f64; HAND_JOINTS]), EnvError> {
    let action = model.action_for(&kin.q(x));
    env.set_state(start)?;
    for _ in 0..EPISODE_STEPS {
        env.step(&action)?;
    }
    Ok((env.fingertips(), env.joint_angles()))
}

/// What one goal allows.
struct GoalReport {
    finger: Option<usize>,
    kin: f64,
    kin_tips: [f64; HAND_FINGERTIPS],
    commanded: f64,
    best: f64,
    best_tips: [f64; HAND_FINGERTIPS],
    rho0: Vec<f64>,
    moved: [bool; HAND_FINGERTIPS],
}

/// The action search through the env: Gauss-Newton steps with the kinematic Jacobian on the
/// rollout's residual, then a (1+1) random search; returns (commanded-kinematic distance, best x,
/// its final tips).
fn search_action(
    env: &mut HandReach,
    model: &HandModel,
    kin: &InverseKinematics,
    start: &[f32],
    g: &[f64; TIPS],
    x_kin: &[f64; HAND_ACTUATORS],
    rng: &mut Rng,
) -> Result<(f64, [f64; HAND_ACTUATORS], [f64; TIPS]), EnvError> {
    let (t0, _) = rollout(env, model, kin, start, x_kin)?;
    let commanded = sq_dist(&t0, g).sqrt();
    let (mut x, mut t, mut f) = (*x_kin, t0, sq_dist(&t0, g));
    let mut lambda: f64 = 1e-4;
    for _ in 0..GN_ROLLOUTS {
        let r: [f64; TIPS] = std::array::from_fn(|i| t[i] - g[i]);
        let xn = kin.step(&x, &r, &kin.jacobian(&x), lambda);
        let (tn, _) = rollout(env, model, kin, start, &xn)?;
        let fnew = sq_dist(&tn, g);
        if fnew < f {
            (x, t, f, lambda) = (xn, tn, fnew, (lambda / 3.0).max(1e-12));
        } else {
            lambda *= 4.0;
        }
    }
    let mut sigma = 0.01;
    for _ in 0..ES_ROLLOUTS {
        let xn: [f64; HAND_ACTUATORS] = std::array::from_fn(|k| {
            (x[k] + sigma * f64::from(rsa_core::normal(rng))).clamp(kin.lo[k], kin.hi[k])
        });
        let (tn, _) = rollout(env, model, kin, start, &xn)?;
        let fnew = sq_dist(&tn, g);
        if fnew < f {
            (x, t, f) = (xn, tn, fnew);
            sigma *= 1.5;
        } else {
            sigma *= 0.9;
        }
    }
    Ok((commanded, x, t))
}

fn quantiles(v: &[f64]) -> (f64, f64, f64) {
    let mut s = v.to_vec();
    s.sort_by(f64::total_cmp);
    if s.is_empty() {
        return (f64::NAN, f64::NAN, f64::NAN);
    }
    (s[0], s[s.len() / 2], s[s.len() - 1])
}

fn median(v: impl Iterator<Item = f64>) -> f64 {
    quantiles(&v.collect::<Vec<_>>()).1
}

fn share_below(v: &[f64], eps: f64) -> f64 {
    v.iter().filter(|&&d| d < eps).count() as f64 / v.len().max(1) as f64
}

fn run(n_goals: usize, seed: u64, cfg: HandReachConfig) -> Result<serde_json::Value, EnvError> {
    let factory = HandReachFactory::new("hand-reach", cfg)?;
    let cfg = factory.config().clone();
    let eps = f64::from(cfg.eps);
    let model = factory.model();
    let kin = InverseKinematics::new(model, Frame { pos: [0.0; 3], rot: Quat::IDENTITY });
    let mut env = factory.make_reach()?;
    let nominal = env.nominal_start();
    let initial_tips: Vec<f32> = nominal[2 * HAND_JOINTS..].to_vec();
    let initial_q: Vec<f64> = cfg.initial_pose.iter().map(|&v| f64::from(v)).collect();
    let x_init = kin.x_of(&initial_q);
    let g_init: [f64; TIPS] = std::array::from_fn(|i| f64::from(initial_tips[i]));

    // Where the motors hold the initial pose, against where the goal puts its tips.
    let clock = std::time::Instant::now();
    let mut rollouts = 0usize;
    let (held, _) = rollout(&mut env, model, &kin, &nominal, &x_init)?;
    rollouts += 1;
    let hold_tips = tip_errors(&held, &g_init);
    let hold = sq_dist(&held, &g_init).sqrt();

    let mut goal_rng = rsa_core::stream(seed, "feasibility/goals");
    let mut start_rng = rsa_core::stream(seed, "feasibility/starts");
    let mut search_rng = rsa_core::stream(seed, "feasibility/search");
    let mut rho0_rng = rsa_core::stream(seed, "feasibility/rho0");
    let mut reports = Vec::with_capacity(n_goals);
    for _ in 0..n_goals {
        let goal = env.sample_goal(&mut goal_rng);
        let g: [f64; TIPS] = std::array::from_fn(|i| f64::from(goal[i]));
        let moved: [bool; HAND_FINGERTIPS] =
            std::array::from_fn(|k| goal[3 * k..3 * k + 3] != initial_tips[3 * k..3 * k + 3]);
        let finger = (0..HAND_FINGERTIPS - 1).find(|&k| moved[k]);
        // Starts: the initial pose; random fingers on the initial wrist; fully random configurations.
        let mut starts = vec![kin.q(&x_init)];
        for i in 0..KIN_RESTARTS {
            let mut q = random_configuration(model, &mut start_rng);
            if i < KIN_RESTARTS / 2 {
                q[..2].copy_from_slice(&initial_q[..2]);
            }
            starts.push(q);
        }
        let closest = kin.closest(&g, &starts);
        let (x_kin, kin_d) = (kin.x_of(&closest.q), closest.distance);
        let kin_tips = tip_errors(&kin.tips(&x_kin), &g);
        let (commanded, x_best, t_best) =
            search_action(&mut env, model, &kin, &nominal, &g, &x_kin, &mut search_rng)?;
        rollouts += 1 + GN_ROLLOUTS + ES_ROLLOUTS;
        let mut rho0 = Vec::with_capacity(RHO0_DRAWS);
        for _ in 0..RHO0_DRAWS {
            let s = env.sample_initial_state(&mut rho0_rng);
            let (t, _) = rollout(&mut env, model, &kin, &s, &x_best)?;
            rollouts += 1;
            rho0.push(sq_dist(&t, &g).sqrt());
        }
        let best = sq_dist(&t_best, &g).sqrt();
        let best_tips = tip_errors(&t_best, &g);
        reports.push(GoalReport { finger, kin: kin_d, kin_tips, commanded, best, best_tips, rho0, moved });
    }
    let secs = clock.elapsed().as_secs_f64();

    let col = |f: &dyn Fn(&GoalReport) -> f64| reports.iter().map(f).collect::<Vec<f64>>();
    let kin_d = col(&|r| r.kin);
    let commanded = col(&|r| r.commanded);
    let best = col(&|r| r.best);
    let rho0: Vec<f64> = reports.iter().flat_map(|r| r.rho0.iter().copied()).collect();
    let row = |name: &str, v: &[f64], moved: Option<(f64, f64)>| {
        let (lo, med, hi) = quantiles(v);
        let (m, u) =
            moved.map_or(("-".to_string(), "-".to_string()), |(m, u)| (format!("{m:.4}"), format!("{u:.4}")));
        println!(
            "{name:<40} {lo:>8.4} {med:>8.4} {hi:>8.4} {:>9.1}% {m:>12} {u:>12}",
            100.0 * share_below(v, eps)
        );
    };
    println!(
        "HandReach feasibility: {n_goals} goals of the env's sampler (seed {seed}), goals {:?}, meeting_offset {:?}, eps {}",
        cfg.goals, cfg.meeting_offset, cfg.eps
    );
    println!(
        "{:<40} {:>8} {:>8} {:>8} {:>10} {:>12} {:>12}",
        "final distance (m, L2 of 15)", "min", "median", "max", "< eps", "moved 2", "unmoved 3"
    );
    let mv = |e: &dyn Fn(&GoalReport) -> [f64; HAND_FINGERTIPS]| {
        let moved_reports = || reports.iter().filter(|r| r.finger.is_some());
        (
            median(moved_reports().map(|r| split(&e(r), &r.moved, true))),
            median(moved_reports().map(|r| split(&e(r), &r.moved, false))),
        )
    };
    row("kinematics: any q in ranges + couplings", &kin_d, Some(mv(&|r| r.kin_tips)));
    row("env: command the kinematic optimum", &commanded, None);
    row("env: best constant action (nominal s0)", &best, Some(mv(&|r| r.best_tips)));
    row(&format!("env: that action from rho_0 ({RHO0_DRAWS} draws)"), &rho0, None);
    println!(
        "(medians of the moved / unmoved split over the {} goals that move two tips)",
        reports.iter().filter(|r| r.finger.is_some()).count()
    );
    println!(
        "initial pose held by the motors for {EPISODE_STEPS} steps: {hold:.5} m from the goal's initial tips; per tip {}",
        FINGERS.iter().zip(hold_tips).map(|(n, e)| format!("{n} {e:.5}")).collect::<Vec<_>>().join(", ")
    );
    let mut by_finger = Vec::new();
    for (k, name) in FINGERS[..4].iter().enumerate().map(|(k, n)| (Some(k), *n)).chain([(None, "initial")]) {
        let sel: Vec<&GoalReport> = reports.iter().filter(|r| r.finger == k).collect();
        let kd: Vec<f64> = sel.iter().map(|r| r.kin).collect();
        let bd: Vec<f64> = sel.iter().map(|r| r.best).collect();
        let th = median(sel.iter().filter(|r| r.finger.is_some()).map(|r| r.kin_tips[4]));
        let fi = median(sel.iter().filter_map(|r| r.finger.map(|f| r.kin_tips[f])));
        println!(
            "  {name:<8} n {:>3}: kinematic median {:.4} (thumb tip {th:.4}, finger tip {fi:.4}), env median {:.4}, env < eps {:.1}%",
            sel.len(),
            quantiles(&kd).1,
            quantiles(&bd).1,
            100.0 * share_below(&bd, eps)
        );
        by_finger.push(serde_json::json!({
            "finger": name, "goals": sel.len(), "kinematic_median": quantiles(&kd).1,
            "kinematic_thumb_tip_median": th, "kinematic_finger_tip_median": fi,
            "env_median": quantiles(&bd).1, "env_share_below_eps": share_below(&bd, eps),
        }));
    }
    println!(
        "{rollouts} rollouts of {EPISODE_STEPS} steps in {secs:.1} s ({:.0} env steps/s)",
        (rollouts * EPISODE_STEPS) as f64 / secs
    );
    let summary = |v: &[f64]| {
        let (lo, med, hi) = quantiles(v);
        serde_json::json!({ "min": lo, "median": med, "max": hi, "share_below_eps": share_below(v, eps) })
    };
    let (km, ku) = mv(&|r| r.kin_tips);
    let (bm, bu) = mv(&|r| r.best_tips);
    Ok(serde_json::json!({
        "goals": n_goals, "seed": seed, "eps": cfg.eps, "goal_kind": format!("{:?}", cfg.goals),
        "meeting_offset": cfg.meeting_offset, "episode_steps": EPISODE_STEPS,
        "kinematic": summary(&kin_d), "kinematic_moved_median": km, "kinematic_unmoved_median": ku,
        "commanded_kinematic": summary(&commanded),
        "best_constant_action": summary(&best), "best_moved_median": bm, "best_unmoved_median": bu,
        "best_action_from_rho0": summary(&rho0),
        "initial_pose_hold_error": hold, "initial_pose_hold_error_per_tip": hold_tips,
        "by_finger": by_finger, "rollouts": rollouts, "seconds": secs,
        "per_goal": reports.iter().map(|r| serde_json::json!({
            "finger": r.finger.map_or("initial", |f| FINGERS[f]), "kinematic": r.kin, "commanded": r.commanded,
            "best": r.best, "best_tips": r.best_tips, "kinematic_tips": r.kin_tips,
        })).collect::<Vec<_>>(),
    }))
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let parse = |i: usize, default: u64| -> Result<u64, String> {
        args.get(i).map_or(Ok(default), |s| s.parse().map_err(|e| format!("argument {i} ({s:?}): {e}")))
    };
    let parsed = parse(1, 150).and_then(|n| Ok((n, parse(2, 0)?))).and_then(|(n, seed)| {
        let cfg: HandReachConfig = match args.get(3) {
            Some(t) => toml::from_str(t).map_err(|e| format!("argument 3 (HandReachConfig TOML): {e}"))?,
            None => HandReachConfig::default(),
        };
        Ok((n, seed, cfg))
    });
    let (n, seed, cfg) = match parsed {
        Ok(p) => p,
        Err(e) => {
            eprintln!("hand_reach_feasibility [goals] [seed] [toml]: {e}");
            std::process::exit(2);
        }
    };
    let n = usize::try_from(n.max(1)).unwrap_or(1);
    match run(n, seed, cfg) {
        Ok(report) => println!("{}", serde_json::to_string(&report).unwrap_or_default()),
        Err(e) => {
            eprintln!("hand_reach_feasibility failed: {e}");
            std::process::exit(1);
        }
    }
}
