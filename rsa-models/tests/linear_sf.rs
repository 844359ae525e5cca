//! LinearSf: LSTD equals the closed form on a Markov chain, separates the trap of the toy room,
//! fails with typed errors and recovers, and checkpoints bit-exactly.

use approx::{assert_abs_diff_eq, assert_relative_eq};
use rand::RngExt;
use rsa_core::testing::{PointRoom, PointRoomConfig};
use rsa_core::{Checkpoint, Env, ModelError, SfBatch, SuccessorFeatures};
use rsa_models::linear::{
    FeatureMapConfig, IdentityConfig, LinearSf, LinearSfConfig, LstdMemory, RbfGridConfig,
};

/// Transitions of a 4-state chain in exact proportion to `P` (entries in quarters): one-hot
/// states, `phi(s, s')` from a table, one dummy action.
struct Chain {
    states: Vec<f32>,
    next: Vec<f32>,
    phi: Vec<f32>,
    actions: Vec<f32>,
    dones: Vec<f32>,
}

const P4: [[usize; 4]; 4] = [[1, 3, 0, 0], [0, 2, 2, 0], [1, 0, 1, 2], [2, 0, 0, 2]];
const PHI: [[f32; 4]; 4] =
    [[0.0, 1.0, 0.0, 0.0], [0.0, 0.25, 0.5, 0.0], [2.0, 0.0, 0.0, 1.5], [0.75, 0.0, 0.0, 0.0]];

fn chain(skip_state: Option<usize>) -> Chain {
    let mut c = Chain { states: vec![], next: vec![], phi: vec![], actions: vec![], dones: vec![] };
    for s in 0..4 {
        if Some(s) == skip_state {
            continue;
        }
        for (t, &count) in P4[s].iter().enumerate() {
            for _ in 0..count {
                let mut a = [0.0f32; 4];
                let mut b = [0.0f32; 4];
                a[s] = 1.0;
                b[t] = 1.0;
                c.states.extend_from_slice(&a);
                c.next.extend_from_slice(&b);
                c.phi.push(PHI[s][t]);
                c.actions.push(0.0);
                c.dones.push(0.0);
            }
        }
    }
    c
}

fn batch(c: &Chain) -> SfBatch<'_> {
    SfBatch {
        n: c.phi.len(),
        states: &c.states,
        actions: &c.actions,
        phi: &c.phi,
        next_states: &c.next,
        next_actions: &c.actions,
        dones: &c.dones,
    }
}

fn tabular(ridge: f64, memory: LstdMemory) -> LinearSf {
    tabular_with(ridge, memory, true)
}

fn tabular_with(ridge: f64, memory: LstdMemory, shrink_to_mean: bool) -> LinearSf {
    let cfg = LinearSfConfig {
        gamma: 0.9,
        input_indices: Some(vec![0, 1, 2, 3]),
        features: FeatureMapConfig::Identity(IdentityConfig { bias: false }),
        ridge,
        memory,
        shrink_to_mean,
        ..LinearSfConfig::default()
    };
    cfg.init(4, 1, 0).unwrap()
}

/// `(I - gamma P)^-1 r` by Gauss-Jordan elimination in f64.
fn closed_form(gamma: f64) -> [f64; 4] {
    let mut m = [[0.0f64; 5]; 4];
    for s in 0..4 {
        let mut r = 0.0;
        for t in 0..4 {
            let p = P4[s][t] as f64 / 4.0;
            m[s][t] = if s == t { 1.0 } else { 0.0 } - gamma * p;
            r += p * f64::from(PHI[s][t]);
        }
        m[s][4] = r;
    }
    for c in 0..4 {
        let piv = (c..4).max_by(|&a, &b| m[a][c].abs().total_cmp(&m[b][c].abs())).unwrap();
        m.swap(c, piv);
        for r in 0..4 {
            if r != c {
                let f = m[r][c] / m[c][c];
                let pivot_row = m[c];
                for (v, p) in m[r].iter_mut().zip(pivot_row) {
                    *v -= f * p;
                }
            }
        }
    }
    [m[0][4] / m[0][0], m[1][4] / m[1][1], m[2][4] / m[2][2], m[3][4] / m[3][3]]
}

#[test]
fn lstd_equals_the_closed_form_on_a_markov_chain() {
    let c = chain(None);
    let exact = closed_form(0.9);
    for shrink in [true, false] {
        let mut sf = tabular_with(0.0, LstdMemory::Window { len: 100 }, shrink);
        sf.update(batch(&c)).unwrap();
        let (w, psi_bar) = sf.weights();
        for s in 0..4 {
            assert_abs_diff_eq!(psi_bar + w[s], exact[s], epsilon = 1e-9);
        }
        let eye: Vec<f32> = (0..16).map(|i| if i % 5 == 0 { 1.0 } else { 0.0 }).collect();
        let mut psi = [0.0f32; 4];
        sf.predict(&eye, &[0.0; 4], &mut psi);
        for s in 0..4 {
            assert_relative_eq!(f64::from(psi[s]), exact[s], epsilon = 1e-6, max_relative = 1e-6);
        }
    }
}

#[test]
fn forgetting_on_a_stationary_stream_reaches_the_same_solution() {
    let c = chain(None);
    let exact = closed_form(0.9);
    let mut sf = tabular(0.0, LstdMemory::Forgetting { factor: 0.5, batch_size: 16 });
    assert_eq!(sf.data_request(), rsa_core::DataRequest::Minibatch { size: 16 });
    for _ in 0..5 {
        sf.update(batch(&c)).unwrap();
    }
    let (w, psi_bar) = sf.weights();
    for s in 0..4 {
        assert_abs_diff_eq!(psi_bar + w[s], exact[s], epsilon = 1e-9);
    }
}

#[test]
fn singular_lstd_is_reported_and_recoverable() {
    // State 3 never appears: its row of the LSTD matrix is zero.
    let c = chain(Some(3));
    let mut sf = tabular(0.0, LstdMemory::Window { len: 100 });
    match sf.update(batch(&c)) {
        Err(ModelError::Singular { dim: 4, ridge, .. }) => assert_eq!(ridge, 0.0),
        other => panic!("expected Singular, got {other:?}"),
    }
    assert!(sf.weights().0.iter().all(|&w| w == 0.0), "failed solve keeps the old weights");
    sf.set_ridge(1e-6);
    sf.solve_now().unwrap();
    assert!(sf.weights().0.iter().all(|w| w.is_finite()));
    let mut bad = chain(None);
    bad.phi[2] = f32::INFINITY;
    assert!(matches!(sf.update(batch(&bad)), Err(ModelError::NonFinite { index: 2, .. })));
}

/// Random-policy transitions in the corner-trap room, with a manual reset after 30 stuck steps.
/// States, actions, phi, next states, next actions.
type Transitions = (Vec<f32>, Vec<f32>, Vec<f32>, Vec<f32>, Vec<f32>);

fn trap_room_data(steps: usize) -> Transitions {
    let mut env = PointRoom::new(PointRoomConfig::with_corner_trap()).unwrap();
    let mut rng = rsa_core::stream(0, "trap-room");
    env.manual_reset(&mut rng).unwrap();
    let (mut s, mut a, mut phi, mut nx, mut na) = (vec![], vec![], vec![], vec![], vec![]);
    let mut stuck = 0;
    let mut act = [rng.random::<f32>() * 2.0 - 1.0, rng.random::<f32>() * 2.0 - 1.0];
    for _ in 0..steps {
        let before = env.observe();
        env.step(&act).unwrap();
        let after = env.observe();
        let next_act = [rng.random::<f32>() * 2.0 - 1.0, rng.random::<f32>() * 2.0 - 1.0];
        s.extend_from_slice(&before.state);
        a.extend_from_slice(&act);
        phi.push(rsa_core::l2(&after.achieved_goal, &before.achieved_goal));
        nx.extend_from_slice(&after.state);
        na.extend_from_slice(&next_act);
        act = next_act;
        stuck = if env.is_irreversible() { stuck + 1 } else { 0 };
        if stuck > 30 {
            env.manual_reset(&mut rng).unwrap();
            stuck = 0;
        }
    }
    (s, a, phi, nx, na)
}

#[test]
fn psi_in_the_trap_is_far_below_psi_in_the_open() {
    let n = 20_000;
    let (s, a, phi, nx, na) = trap_room_data(n);
    let dones = vec![0.0; n];
    let cfg = LinearSfConfig {
        input_indices: Some(vec![0, 1]),
        features: FeatureMapConfig::RbfGrid(RbfGridConfig {
            low: vec![0.0, 0.0],
            high: vec![1.0, 1.0],
            centres: vec![12, 12],
            ..RbfGridConfig::over(&[0.0, 0.0], &[5.0, 3.0], &[5, 3])
        }),
        memory: LstdMemory::Window { len: n },
        ..LinearSfConfig::default()
    };
    let mut sf = cfg.init(2, 2, 0).unwrap();
    sf.update(SfBatch {
        n,
        states: &s,
        actions: &a,
        phi: &phi,
        next_states: &nx,
        next_actions: &na,
        dones: &dones,
    })
    .unwrap();
    let probe = |sf: &mut LinearSf, x: f32, y: f32| {
        let mut out = [0.0f32];
        sf.predict(&[x, y], &[0.0, 0.0], &mut out);
        out[0]
    };
    let trap = probe(&mut sf, 0.9, 0.1);
    let open = probe(&mut sf, 0.25, 0.75);
    println!("psi: trap {trap}, open {open}");
    assert!(open > 1.0, "psi in the open {open}");
    assert!(trap < 0.2 * open, "psi in the trap {trap} vs open {open}");
}

#[test]
fn checkpoint_round_trip_is_bit_exact() {
    let n = 2_000;
    let (s, a, phi, nx, na) = trap_room_data(n);
    let dones = vec![0.0; n];
    let b =
        SfBatch { n, states: &s, actions: &a, phi: &phi, next_states: &nx, next_actions: &na, dones: &dones };
    let cfg = LinearSfConfig {
        input_indices: None,
        features: FeatureMapConfig::RandomFourier(Default::default()),
        memory: LstdMemory::Forgetting { factor: 0.9, batch_size: 256 },
        ..LinearSfConfig::default()
    };
    let mut x = cfg.init(2, 2, 5).unwrap();
    x.update(b).unwrap();
    let mut y = cfg.init(2, 2, 5).unwrap();
    y.load_state(&x.save_state().unwrap()).unwrap();
    x.update(b).unwrap();
    y.update(b).unwrap();
    let (mut px, mut py) = (vec![0.0; 100], vec![0.0; 100]);
    x.predict(&s[..200], &a[..200], &mut px);
    y.predict(&s[..200], &a[..200], &mut py);
    assert_eq!(px, py);
}
