//! MLP SIE, MLP SF and RND: learning on known targets, conformance and checkpoint round trips.

/// Named `neural` so that `cargo test -p rsa-models neural` selects these tests.
mod neural {
    use rsa_core::testing::{check_estimator, check_explorer, check_successor_features};
    use rsa_core::{Checkpoint, Explorer, PairBatch, ReachabilityEstimator, SfBatch, SuccessorFeatures};
    use rsa_models::linear::{FeatureMapConfig, IdentityConfig, LinearSfConfig, LstdMemory};
    use rsa_models::neural::{MlpConfig, MlpSfConfig, MlpSieConfig, RndConfig};

    fn sie_cfg() -> MlpSieConfig {
        MlpSieConfig {
            net: MlpConfig::new(vec![64, 64]),
            lr: 3e-3,
            batch_size: 256,
            ..MlpSieConfig::default()
        }
    }

    /// The known reachability function: `g` is reachable from `s` when within 0.4.
    fn reachable(s: &[f32], g: &[f32]) -> f32 {
        if rsa_core::l2(s, g) < 0.4 { 1.0 } else { 0.0 }
    }

    fn pairs(rng: &mut rsa_core::Rng, n: usize) -> (Vec<f32>, Vec<f32>, Vec<f32>) {
        let s: Vec<f32> = (0..2 * n).map(|_| rsa_core::uniform(rng, 0.0, 1.0)).collect();
        let g: Vec<f32> = (0..2 * n).map(|_| rsa_core::uniform(rng, 0.0, 1.0)).collect();
        let e = (0..n).map(|i| reachable(&s[2 * i..2 * i + 2], &g[2 * i..2 * i + 2])).collect();
        (s, g, e)
    }

    #[test]
    fn mlp_sie_learns_a_known_reachability_function() {
        let mut sie = sie_cfg().init(2, 2, 0).expect("init");
        let mut rng = rsa_core::stream(0, "sie-data");
        let n = 256;
        for _ in 0..1500 {
            let (s, g, e) = pairs(&mut rng, n);
            let st = sie.fit(PairBatch { n, states: &s, goals: &g, labels: &e }).expect("fit");
            assert!(st.get("losses/sie_bce").is_some_and(f64::is_finite));
        }
        let (s, g, e) = pairs(&mut rng, 2000);
        let mut p = vec![0.0; 2000];
        sie.predict(&s, &g, &mut p);
        assert!(p.iter().all(|v| (0.0..=1.0).contains(v)));
        let correct = p.iter().zip(&e).filter(|(p, e)| (**p > 0.5) == (**e > 0.5)).count();
        let acc = correct as f64 / 2000.0;
        eprintln!("MLP SIE accuracy {acc:.3}");
        assert!(acc >= 0.93, "accuracy {acc}");
        // Far pairs are confidently unreachable, identical pairs confidently reachable.
        let mut q = [0.0; 2];
        sie.predict(&[0.5, 0.5, 0.05, 0.05], &[0.5, 0.5, 0.95, 0.95], &mut q);
        assert!(q[0] > 0.8 && q[1] < 0.2, "{q:?}");
    }

    #[test]
    fn mlp_sie_conformance_and_round_trip() {
        check_estimator(&|seed| Box::new(sie_cfg().init(3, 2, seed).expect("init"))).expect("conformance");
        let mut a = sie_cfg().init(2, 2, 1).expect("init");
        let mut rng = rsa_core::stream(1, "sie-rt");
        let (s, g, e) = pairs(&mut rng, 64);
        a.fit(PairBatch { n: 64, states: &s, goals: &g, labels: &e }).expect("fit");
        let bytes = a.save_state().expect("save");
        let mut b = sie_cfg().init(2, 2, 9).expect("init");
        b.load_state(&bytes).expect("load");
        let (mut pa, mut pb) = (vec![0.0; 64], vec![0.0; 64]);
        a.predict(&s, &g, &mut pa);
        b.predict(&s, &g, &mut pb);
        assert_eq!(pa, pb);
        let (la, lb) = (
            a.fit(PairBatch { n: 64, states: &s, goals: &g, labels: &e }).expect("fit"),
            b.fit(PairBatch { n: 64, states: &s, goals: &g, labels: &e }).expect("fit"),
        );
        assert_eq!(la, lb);
        assert_eq!(a.save_state().expect("save"), b.save_state().expect("save"));
    }

    /// Chain of `N` one-hot states: `i -> i + 1`, the last absorbing; `phi = 1` while moving, else 0.
    const N: usize = 5;
    const GAMMA: f32 = 0.9;

    /// `(I - gamma P)^-1 phi` by Gaussian elimination.
    fn closed_form() -> Vec<f64> {
        let mut m = vec![vec![0.0f64; N + 1]; N];
        for (i, row) in m.iter_mut().enumerate() {
            let next = (i + 1).min(N - 1);
            row[i] += 1.0;
            row[next] -= f64::from(GAMMA);
            row[N] = if i + 1 < N { 1.0 } else { 0.0 };
        }
        for c in 0..N {
            let piv = m[c][c];
            for v in m[c].iter_mut() {
                *v /= piv;
            }
            for r in 0..N {
                if r != c {
                    let f = m[r][c];
                    let row_c = m[c].clone();
                    for (v, pc) in m[r].iter_mut().zip(&row_c) {
                        *v -= f * pc;
                    }
                }
            }
        }
        m.iter().map(|row| row[N]).collect()
    }

    fn sf_cfg() -> MlpSfConfig {
        MlpSfConfig {
            net: MlpConfig::new(vec![32]),
            lr: 3e-3,
            gamma: GAMMA,
            tau: 0.05,
            batch_size: 64,
            threads: 1,
        }
    }

    #[test]
    fn mlp_sf_matches_the_closed_form_on_a_chain() {
        let mut sf = sf_cfg().init(N, 1, 0).expect("init");
        let reps = 8;
        let n = N * reps;
        let (mut s, mut s2, mut phi) = (vec![0.0; n * N], vec![0.0; n * N], vec![0.0; n]);
        for r in 0..reps {
            for i in 0..N {
                let row = r * N + i;
                s[row * N + i] = 1.0;
                s2[row * N + (i + 1).min(N - 1)] = 1.0;
                phi[row] = if i + 1 < N { 1.0 } else { 0.0 };
            }
        }
        let zeros = vec![0.0; n];
        for _ in 0..3000 {
            let b = SfBatch {
                n,
                states: &s,
                actions: &zeros,
                phi: &phi,
                next_states: &s2,
                next_actions: &zeros,
                dones: &zeros,
            };
            sf.update(b).expect("update");
        }
        let truth = closed_form();
        let mut eye = vec![0.0; N * N];
        for i in 0..N {
            eye[i * N + i] = 1.0;
        }
        let mut psi = vec![0.0; N];
        sf.predict(&eye, &[0.0; N], &mut psi);
        eprintln!("psi {psi:?} vs closed form {truth:?}");
        for i in 0..N {
            assert!((f64::from(psi[i]) - truth[i]).abs() < 0.1, "psi[{i}] = {} vs {}", psi[i], truth[i]);
        }
        // LinearSf (LSTD, tabular identity features) on the same transitions agrees.
        let lin_cfg = LinearSfConfig {
            gamma: f64::from(GAMMA),
            input_indices: Some((0..N).collect()),
            features: FeatureMapConfig::Identity(IdentityConfig { bias: false }),
            ridge: 0.0,
            memory: LstdMemory::Window { len: 1000 },
            shrink_to_mean: false,
            ..LinearSfConfig::default()
        };
        let mut lin = lin_cfg.init(N, 1, 0).expect("linear sf");
        let b = SfBatch {
            n,
            states: &s,
            actions: &zeros,
            phi: &phi,
            next_states: &s2,
            next_actions: &zeros,
            dones: &zeros,
        };
        lin.update(b).expect("lstd");
        let mut psi_lin = vec![0.0; N];
        lin.predict(&eye, &[0.0; N], &mut psi_lin);
        for i in 0..N {
            assert!((psi[i] - psi_lin[i]).abs() < 0.1, "psi[{i}] = {} vs LinearSf {}", psi[i], psi_lin[i]);
        }
        // The absorbing (irreversible) state is the one with psi near zero.
        assert!(psi[N - 1] < 0.1 * psi[0]);
    }

    #[test]
    fn mlp_sf_conformance_and_round_trip() {
        check_successor_features(&|seed| Box::new(sf_cfg().init(3, 2, seed).expect("init")))
            .expect("conformance");
        let mut a = sf_cfg().init(2, 1, 1).expect("init");
        let s = [0.1, 0.2, 0.3, 0.4];
        let act = [0.5, -0.5];
        let b = SfBatch {
            n: 2,
            states: &s,
            actions: &act,
            phi: &[0.1, 0.2],
            next_states: &s,
            next_actions: &act,
            dones: &[0.0, 1.0],
        };
        a.update(b).expect("update");
        let bytes = a.save_state().expect("save");
        let mut c = sf_cfg().init(2, 1, 2).expect("init");
        c.load_state(&bytes).expect("load");
        assert_eq!(a.update(b).expect("u"), c.update(b).expect("u"));
        let (mut pa, mut pc) = ([0.0; 2], [0.0; 2]);
        a.predict(&s, &act, &mut pa);
        c.predict(&s, &act, &mut pc);
        assert_eq!(pa, pc);
    }

    #[test]
    fn rnd_bonus_drops_on_visited_states_and_stays_high_elsewhere() {
        let mut rnd = RndConfig::default().init(2, 0).expect("init");
        let mut rng = rsa_core::stream(0, "rnd-data");
        let mut region = |lo: f32, hi: f32, n: usize| -> Vec<f32> {
            (0..2 * n).map(|_| rsa_core::uniform(&mut rng, lo, hi)).collect()
        };
        let visited_probe = region(0.0, 0.3, 200);
        let far_probe = region(0.7, 1.0, 200);
        let mut before = vec![0.0; 200];
        for _ in 0..600 {
            let batch = region(0.0, 0.3, 128);
            rnd.update(&batch).expect("update");
        }
        let (mut vis, mut far) = (vec![0.0; 200], vec![0.0; 200]);
        rnd.bonus(&visited_probe, &mut vis);
        rnd.bonus(&far_probe, &mut far);
        let mean = |v: &[f32]| v.iter().map(|&x| f64::from(x)).sum::<f64>() / v.len() as f64;
        let fresh = RndConfig::default().init(2, 0).expect("init");
        let mut fresh = fresh;
        fresh.bonus(&visited_probe, &mut before);
        let (mv, mf) = (mean(&vis), mean(&far));
        eprintln!("RND bonus visited {mv:.4}, unvisited {mf:.4}");
        assert!(mv < 0.25 * mf, "visited {mv} vs unvisited {mf}");
        assert!(vis.iter().chain(&far).all(|v| v.is_finite() && *v >= 0.0));
    }

    #[test]
    fn rnd_conformance_and_round_trip() {
        check_explorer(&|seed| Box::new(RndConfig::default().init(3, seed).expect("init")))
            .expect("conformance");
        let mut a = RndConfig::default().init(2, 1).expect("init");
        let s = [0.1, 0.2, 0.3, 0.4, 0.9, 0.1];
        a.update(&s).expect("update");
        let bytes = a.save_state().expect("save");
        let mut c = RndConfig::default().init(2, 2).expect("init");
        c.load_state(&bytes).expect("load");
        let (mut ba, mut bc) = ([0.0; 3], [0.0; 3]);
        a.bonus(&s, &mut ba);
        c.bonus(&s, &mut bc);
        assert_eq!(ba, bc);
        assert_eq!(a.update(&s).expect("u"), c.update(&s).expect("u"));
    }
}
