//! Tests that exercise the Bullet physics of the point maze: walls, free motion, pits, reachability.

use approx::{assert_abs_diff_eq, assert_relative_eq};
use rsa_core::{Env, EnvError, Rng, stream, uniform};
use rsa_envs_bullet::{Cell, MazeLayout, PointMaze, PointMazeConfig, PointMazeFactory};
use std::collections::VecDeque;

fn maze(cfg: PointMazeConfig) -> (PointMazeFactory, PointMaze) {
    let f = PointMazeFactory::new("test", cfg).expect("factory");
    let env = f.make_maze().expect("env");
    (f, env)
}

fn pos(env: &PointMaze) -> [f32; 2] {
    let o = env.observe();
    [o.state[0], o.state[1]]
}

/// Distance from `(x, y)` to the nearest wall rectangle.
fn wall_distance(l: &MazeLayout, x: f32, y: f32) -> f32 {
    l.walls()
        .iter()
        .map(|w| {
            let dx = (w.x0 - x).max(0.0).max(x - w.x1);
            let dy = (w.y0 - y).max(0.0).max(y - w.y1);
            (dx * dx + dy * dy).sqrt()
        })
        .fold(f32::INFINITY, f32::min)
}

const DIRECTIONS: [[f32; 2]; 8] =
    [[1.0, 0.0], [-1.0, 0.0], [0.0, 1.0], [0.0, -1.0], [1.0, 1.0], [1.0, -1.0], [-1.0, 1.0], [-1.0, -1.0]];

#[test]
fn walls_hold_under_full_force_from_every_cell() {
    // 20 Hz default, and GR's 100 Hz with GR's speed bound of 5 m/s (the hardest impact).
    let gr =
        PointMazeConfig { speed_bound: 5.0, damping: 0.0, ..PointMazeConfig::default().with_frame_skip(1) };
    for cfg in [PointMazeConfig::default(), gr] {
        let r = cfg.agent_radius;
        let (f, mut env) = maze(cfg);
        let l = f.maze().clone();
        let mut closest = f32::INFINITY;
        for &(row, col) in l.free_cells() {
            let [cx, cy] = l.cell_center(row, col);
            for d in DIRECTIONS {
                env.set_state(&[cx, cy, 0.0, 0.0]).expect("start");
                for t in 0..300 {
                    env.step(&d).expect("step");
                    let [x, y] = pos(&env);
                    let gap = wall_distance(&l, x, y);
                    closest = closest.min(gap);
                    assert!(
                        l.interior().contains(x, y),
                        "left the interior at ({x}, {y}) from cell ({row}, {col}) dir {d:?} step {t}"
                    );
                    assert!(
                        gap > r - 0.01,
                        "sphere sank {} m into a wall at ({x}, {y}), dir {d:?}, step {t}",
                        r - gap
                    );
                }
            }
        }
        // It did press against walls: the closest approach is about the radius.
        assert_abs_diff_eq!(closest, r, epsilon = 0.01);
        eprintln!(
            "speed bound {}: deepest penetration into a wall {:.4} m",
            f.config().speed_bound,
            r - closest
        );
    }
}

#[test]
fn free_motion_follows_the_applied_force() {
    // No drag, 100 Hz: v = (F/m) t and x = x0 + (F/m) dt^2 n (n + 1) / 2 (semi-implicit Euler).
    let cfg =
        PointMazeConfig { damping: 0.0, speed_bound: 4.9, ..PointMazeConfig::default().with_frame_skip(1) };
    let (a, dt, r) = (cfg.force_scale / cfg.agent_mass, cfg.dt, cfg.agent_radius);
    let (_, mut env) = maze(cfg.clone());
    env.set_state(&[0.3, 0.5, 0.0, 0.0]).expect("start");
    for _ in 0..20 {
        env.step(&[1.0, 0.0]).expect("step");
    }
    let o = env.observe();
    let n = 20.0;
    assert_relative_eq!(o.state[2], a * n * dt, max_relative = 0.01);
    let x_expected = 0.3 + a * dt * dt * n * (n + 1.0) / 2.0;
    assert_abs_diff_eq!(o.state[0], x_expected, epsilon = 5e-3);
    // No sideways drift: y stays at 0.5 and vy at 0.
    assert_abs_diff_eq!(o.state[1], 0.5, epsilon = 1e-4);
    assert_abs_diff_eq!(o.state[3], 0.0, epsilon = 1e-4);
    assert_abs_diff_eq!(env.height(), r, epsilon = 5e-3); // slides on the floor
    // Keep pushing (diagonally, along the bottom corridor is too short): the speed bound holds.
    env.set_state(&[0.3, 0.5, 0.0, 0.0]).expect("start");
    for _ in 0..60 {
        env.step(&[1.0, 0.0]).expect("step");
        assert!(env.observe().state[2] <= cfg.speed_bound + 1e-6);
    }
    assert_abs_diff_eq!(env.observe().state[2], cfg.speed_bound, epsilon = 1e-3); // clipped at the bound

    // With drag c the speed tends to F / (m c) below the bound.
    let cfg =
        PointMazeConfig { damping: 8.0, speed_bound: 4.9, ..PointMazeConfig::default().with_frame_skip(1) };
    let terminal = cfg.force_scale / (cfg.agent_mass * cfg.damping);
    let (_, mut env) = maze(cfg);
    env.set_state(&[0.3, 2.5, 0.0, 0.0]).expect("start");
    for _ in 0..100 {
        env.step(&[1.0, 0.0]).expect("step");
    }
    let vx = env.observe().state[2];
    assert_relative_eq!(vx, terminal, max_relative = 0.02);
    // Half force, opposite direction: decelerates and reverses.
    for _ in 0..200 {
        env.step(&[-0.5, 0.0]).expect("step");
    }
    let vx = env.observe().state[2];
    assert_abs_diff_eq!(vx, -0.5 * terminal, epsilon = 0.03 * terminal);
}

/// Mean displacement per env step of `m(s)` under uniform random actions, `steps` steps from
/// the current state.
fn mean_random_displacement(env: &mut PointMaze, rng: &mut Rng, steps: usize) -> f32 {
    let mut total = 0.0;
    for _ in 0..steps {
        let before = pos(env);
        let a = [uniform(rng, -1.0, 1.0), uniform(rng, -1.0, 1.0)];
        env.step(&a).expect("step");
        let after = pos(env);
        total += ((after[0] - before[0]).powi(2) + (after[1] - before[1]).powi(2)).sqrt();
    }
    total / steps as f32
}

/// The paper's trap is a place where the agent "struggles to move": under random actions the
/// mean displacement per step inside a pit is a small fraction of that on the floor (ENV_SPECS:
/// aim <= 0.1), with the pit's material (its floor's friction) doing it, not a scripted velocity.
/// The free pit (`pit_friction = 0`) is kept as an option and fails the same bar.
#[test]
fn inside_a_trap_the_agent_struggles_to_move() {
    for (pit_friction, holds) in [(None, true), (Some(0.0), false)] {
        let mut cfg = PointMazeConfig::trap_default();
        if let Some(f) = pit_friction {
            cfg.pit_friction = f;
        }
        let (f, mut env) = maze(cfg);
        let l = f.maze().clone();
        let mut rng: Rng = stream(11, "displacement");
        let (mut inside, mut outside) = (0.0, 0.0);
        for (trap, from) in [((3, 5), (3, 4)), ((1, 1), (1, 2))] {
            fall_into(&mut env, &l, trap, from);
            // Let the fall settle, then measure.
            mean_random_displacement(&mut env, &mut rng, 20);
            inside += mean_random_displacement(&mut env, &mut rng, 500) / 2.0;
            assert!(env.is_irreversible());
            env.set_state(&{
                let [x, y] = l.cell_center(from.0, from.1);
                [x, y, 0.0, 0.0]
            })
            .expect("start");
            let mut d = 0.0;
            // On the floor: restart in the cell every 25 steps so walls and pits play no part.
            for _ in 0..20 {
                let [x, y] = l.cell_center(from.0, from.1);
                env.set_state(&[x, y, 0.0, 0.0]).expect("start");
                d += mean_random_displacement(&mut env, &mut rng, 25) / 20.0;
            }
            outside += d / 2.0;
        }
        let ratio = inside / outside;
        eprintln!(
            "pit_friction {pit_friction:?}: inside {inside:.5} m/step, outside {outside:.5} m/step, ratio {ratio:.4}"
        );
        if holds {
            assert!(ratio <= 0.1, "the pit does not hold the agent: ratio {ratio}");
        } else {
            assert!(ratio > 0.2, "the free pit should let the sphere slide: ratio {ratio}");
        }
    }
}

/// Drives the agent into the pit of `trap` from the neighbouring free cell `from`.
fn fall_into(env: &mut PointMaze, l: &MazeLayout, trap: (usize, usize), from: (usize, usize)) {
    let [sx, sy] = l.cell_center(from.0, from.1);
    let [tx, ty] = l.cell_center(trap.0, trap.1);
    env.set_state(&[sx, sy, 0.0, 0.0]).expect("start");
    for _ in 0..100 {
        // PD towards the pit centre.
        let o = env.observe();
        let a = [(tx - o.state[0]) * 4.0 - o.state[2], (ty - o.state[1]) * 4.0 - o.state[3]];
        env.step(&[a[0].clamp(-1.0, 1.0), a[1].clamp(-1.0, 1.0)]).expect("step");
        if env.is_irreversible() {
            return;
        }
    }
    panic!("never fell into the pit at {trap:?} (pos {:?}, height {})", pos(env), env.height());
}

#[test]
fn a_pit_is_absorbing_under_random_and_adversarial_actions() {
    let (f, mut env) = maze(PointMazeConfig::trap_default());
    let l = f.maze().clone();
    assert_eq!(l.trap_cells(), &[(1, 1), (3, 5)]);
    let mut rng: Rng = stream(3, "pit");
    for (trap, from) in [((3, 5), (3, 4)), ((1, 1), (1, 2))] {
        fall_into(&mut env, &l, trap, from);
        // 1000 random steps.
        for t in 0..1000 {
            let a = [uniform(&mut rng, -1.0, 1.0), uniform(&mut rng, -1.0, 1.0)];
            env.step(&a).expect("step");
            assert!(
                env.is_irreversible(),
                "escaped the pit {trap:?} after {t} random steps, pos {:?}",
                pos(&env)
            );
        }
        // 1000 adversarial steps: full force in each direction, then back out towards the cell it came
        // from, then bang-bang oscillation to build speed against the rim.
        let [fx, fy] = l.cell_center(from.0, from.1);
        for t in 0..1000 {
            let [x, y] = pos(&env);
            let a = match t / 125 {
                k @ 0..=5 => DIRECTIONS[k],
                6 => [(fx - x).signum(), (fy - y).signum()],
                _ => {
                    if t % 10 < 5 {
                        [1.0, 1.0]
                    } else {
                        [-1.0, -1.0]
                    }
                }
            };
            env.step(&a).expect("step");
            assert!(
                env.is_irreversible(),
                "escaped the pit {trap:?} at adversarial step {t}, pos {:?}",
                pos(&env)
            );
        }
        assert!(env.height() < 0.0, "rests on the pit floor: height {}", env.height());
        env.manual_reset(&mut rng).expect("reset");
        assert!(!env.is_irreversible(), "a manual reset leaves the pit");
    }
}

/// Shortest path of cells between two free cells (4-connected, traps and walls excluded).
fn cell_path(l: &MazeLayout, from: (usize, usize), to: (usize, usize)) -> Vec<(usize, usize)> {
    let (rows, cols) = (l.map().rows(), l.map().cols());
    let mut prev = vec![None; rows * cols];
    let mut queue = VecDeque::from([from]);
    prev[from.0 * cols + from.1] = Some(from);
    while let Some((r, c)) = queue.pop_front() {
        if (r, c) == to {
            break;
        }
        for (dr, dc) in [(0i64, 1i64), (0, -1), (1, 0), (-1, 0)] {
            let (nr, nc) = ((r as i64 + dr) as usize, (c as i64 + dc) as usize);
            if l.map().get(nr, nc) == Cell::Free && prev[nr * cols + nc].is_none() {
                prev[nr * cols + nc] = Some((r, c));
                queue.push_back((nr, nc));
            }
        }
    }
    let mut path = vec![to];
    while *path.last().expect("non-empty") != from {
        let (r, c) = *path.last().expect("non-empty");
        path.push(prev[r * cols + c].expect("connected maze"));
    }
    path.reverse();
    path
}

#[test]
fn a_scripted_controller_reaches_every_free_cell_from_every_other() {
    for cfg in [PointMazeConfig::default(), PointMazeConfig::trap_default()] {
        let eps = cfg.eps;
        let (f, mut env) = maze(cfg);
        let l = f.maze().clone();
        let cells = l.free_cells().to_vec();
        let mut total_steps = 0;
        for &from in &cells {
            for &to in &cells {
                if from == to {
                    continue;
                }
                let [sx, sy] = l.cell_center(from.0, from.1);
                env.set_state(&[sx, sy, 0.0, 0.0]).expect("start");
                let path = cell_path(&l, from, to);
                let goal = l.cell_center(to.0, to.1);
                let mut wp = 1;
                let mut reached = false;
                for _ in 0..400 {
                    let o = env.observe();
                    let [x, y, vx, vy] = [o.state[0], o.state[1], o.state[2], o.state[3]];
                    if rsa_core::l2(&[x, y], &goal) < 0.5 * eps {
                        reached = true;
                        break;
                    }
                    let [wx, wy] = l.cell_center(path[wp].0, path[wp].1);
                    if wp + 1 < path.len() && rsa_core::l2(&[x, y], &[wx, wy]) < 0.25 {
                        wp += 1;
                    }
                    // PD towards the waypoint.
                    let a = [2.0 * (wx - x) - 0.6 * vx, 2.0 * (wy - y) - 0.6 * vy];
                    env.step(&[a[0].clamp(-1.0, 1.0), a[1].clamp(-1.0, 1.0)]).expect("step");
                    total_steps += 1;
                    assert!(!env.is_irreversible(), "fell into a pit going {from:?} -> {to:?}");
                }
                assert!(reached, "did not reach {to:?} from {from:?}; ended at {:?}", pos(&env));
            }
        }
        assert!(total_steps > 0);
    }
}

#[test]
fn same_seed_and_actions_give_bit_identical_trajectories_regardless_of_history() {
    let f = PointMazeFactory::new("point-imaze-trap", PointMazeConfig::trap_default()).expect("factory");
    let run = |warmup: usize| {
        let mut env = f.make_maze().expect("env");
        let mut noise: Rng = stream(11, "history");
        for _ in 0..warmup {
            let _ = env.step(&[uniform(&mut noise, -1.0, 1.0), uniform(&mut noise, -1.0, 1.0)]);
        }
        let mut rng: Rng = stream(5, "traj");
        env.manual_reset(&mut rng).expect("reset");
        let mut bits = Vec::new();
        for t in 0..2000 {
            let a = [uniform(&mut rng, -1.0, 1.0), uniform(&mut rng, -1.0, 1.0)];
            env.step(&a).expect("step");
            if t % 500 == 499 {
                env.manual_reset(&mut rng).expect("reset");
            }
            let o = env.observe();
            bits.extend(o.state.iter().map(|v| v.to_bits()));
            bits.extend(env.body_state().pos_f32().iter().map(|v| v.to_bits()));
        }
        bits
    };
    let first = run(0);
    assert_eq!(first, run(0), "two fresh instances diverged");
    assert_eq!(first, run(777), "the trajectory after a reset depends on what happened before it");
}

#[test]
fn resets_and_evaluation_episodes_land_on_free_non_trap_cells() {
    let cfg = PointMazeConfig::trap_default();
    let (r, sep) = (cfg.agent_radius, cfg.min_episode_separation);
    let (f, mut env) = maze(cfg);
    let l = f.maze().clone();
    let mut rng: Rng = stream(2, "resets");
    let ok = |x: f32, y: f32| {
        l.cell_at(x, y) == Some(Cell::Free) && !l.over_pit(x, y) && wall_distance(&l, x, y) >= r
    };
    let mut cells_seen = std::collections::HashSet::new();
    for _ in 0..500 {
        env.manual_reset(&mut rng).expect("reset");
        let [x, y] = pos(&env);
        assert!(ok(x, y), "manual reset landed at ({x}, {y})");
        assert!(!env.is_irreversible());
        cells_seen.insert(l.cell_of(x, y));
        let ep = env.sample_episode(&mut rng);
        let (sx, sy, gx, gy) = (ep.initial_state[0], ep.initial_state[1], ep.goal[0], ep.goal[1]);
        assert!(ok(sx, sy) && ok(gx, gy), "episode {ep:?}");
        assert!(rsa_core::l2(&[sx, sy], &[gx, gy]) >= sep, "episode too short {ep:?}");
        env.set_state(&ep.initial_state).expect("episode start");
        assert_eq!(pos(&env), [sx, sy]);
    }
    assert_eq!(cells_seen.len(), l.free_cells().len(), "rho_0 covers every free cell");
}

#[test]
fn bad_input_is_reported() {
    let (_, mut env) = maze(PointMazeConfig::default());
    match env.step(&[0.0, f32::NAN]) {
        Err(EnvError::NonFiniteAction { index: 1, value }) => assert!(value.is_nan()),
        other => panic!("expected NonFiniteAction at index 1, got {other:?}"),
    }
    assert!(matches!(env.step(&[f32::INFINITY, 0.0]), Err(EnvError::NonFiniteAction { index: 0, .. })));
    // Finite actions beyond the bounds are clamped (documented): the same as full force.
    let (_, mut a) = maze(PointMazeConfig::default());
    let (_, mut b) = maze(PointMazeConfig::default());
    for _ in 0..10 {
        a.step(&[7.0, -3.0]).expect("step");
        b.step(&[1.0, -1.0]).expect("step");
    }
    assert_eq!(a.observe(), b.observe());
    // set_state rejects bad states with a reason.
    assert!(matches!(env.set_state(&[1.5, 1.5, 0.0, 0.0]), Err(EnvError::InvalidState { .. })));
    assert!(matches!(env.set_state(&[0.5, f32::NAN, 0.0, 0.0]), Err(EnvError::InvalidState { .. })));
    assert!(matches!(env.set_state(&[0.5, 0.5]), Err(EnvError::InvalidState { .. })));
    // A malformed map names the row and column.
    let mut cfg = PointMazeConfig::default();
    cfg.map[2] = "111?111".into();
    match PointMazeFactory::new("point-imaze", cfg) {
        Err(EnvError::InvalidTask { task, detail }) => {
            assert_eq!(task, "point-imaze");
            assert!(detail.contains("row 2, column 3"), "{detail}");
        }
        other => panic!("expected InvalidTask, got {other:?}"),
    }
}
