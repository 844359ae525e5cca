//! Fixed-seed values recorded from the burn implementations before burn left the crate (burn
//! 0.22.1 flex, commit `71892a1`: the burn-tensor SAC reference update and the burn MLP SIE, MLP SF
//! and RND). The host MLP models must reproduce them on the same seeds and data within float
//! tolerance: same initial draws, same losses step by step, same predictions after the updates.
//! `cargo test --release -p rsa-models --test neural_recorded -- --ignored --nocapture` prints the
//! current values in the form of the tables below.

/// Named `neural` so that `cargo test -p rsa-models neural` selects these tests.
mod neural {
    use rsa_core::{
        Checkpoint, Explorer, Learner, PairBatch, ReachabilityEstimator, SfBatch, SuccessorFeatures,
        TransitionBatch, TransitionDims,
    };
    use rsa_models::neural::{MlpConfig, MlpSfConfig, MlpSieConfig, RndConfig, SacConfig};

    const STEPS: usize = 10;

    /// The batches of the former host-vs-burn SAC agreement test.
    fn sac_batch(n: usize, seed: u64) -> TransitionBatch {
        let dims = TransitionDims { state: 3, goal: 2, action: 2 };
        let mut b = TransitionBatch::new(n, dims);
        let mut rng = rsa_core::stream(seed, "agree");
        for v in b.states.iter_mut().chain(b.next_states.iter_mut()).chain(b.goals.iter_mut()) {
            *v = rsa_core::uniform(&mut rng, -1.0, 1.0);
        }
        for v in b.actions.iter_mut() {
            *v = rsa_core::uniform(&mut rng, -1.0, 1.0);
        }
        for (i, r) in b.rewards.iter_mut().enumerate() {
            *r = if i % 3 == 0 { 0.0 } else { -1.0 };
        }
        for (i, d) in b.dones.iter_mut().enumerate() {
            *d = if i % 5 == 0 { 1.0 } else { 0.0 };
        }
        b
    }

    /// SAC (32x32, batch 64, seed 11): critic and actor loss of each update, then `ln alpha`.
    fn sac_values(layer_norm: bool) -> Vec<f64> {
        let net = MlpConfig::new(vec![32, 32]).with_layer_norm(layer_norm);
        let cfg = SacConfig { actor: net.clone(), critic: net, batch_size: 64, ..SacConfig::default() };
        let mut sac = cfg.init(3, 2, 2, 11).expect("sac");
        let mut out = Vec::new();
        for step in 0..STEPS as u64 {
            let st = sac.update(&sac_batch(64, step)).expect("update");
            out.push(st.get("losses/critic").expect("critic loss"));
            out.push(st.get("losses/actor").expect("actor loss"));
        }
        out.push(f64::from(sac.alpha().ln()));
        out
    }

    fn uniform(rng: &mut rsa_core::Rng, n: usize, lo: f32, hi: f32) -> Vec<f32> {
        (0..n).map(|_| rsa_core::uniform(rng, lo, hi)).collect()
    }

    /// Four probe rows of width `w`.
    fn probe(w: usize) -> Vec<f32> {
        (0..4 * w).map(|i| ((i as f32) * 0.37).sin()).collect()
    }

    /// MLP SIE (32x32, lr 3e-3, seed 3) on 64 pairs of `[0, 1]^2`, labels `||s - g|| < 0.4`: the
    /// BCE of each fit, then `I` on four probe pairs.
    fn sie_values(layer_norm: bool) -> Vec<f64> {
        let cfg = MlpSieConfig {
            net: MlpConfig::new(vec![32, 32]).with_layer_norm(layer_norm),
            lr: 3e-3,
            ..MlpSieConfig::default()
        };
        let mut sie = cfg.init(2, 2, 3).expect("sie");
        let mut rng = rsa_core::stream(3, "recorded/sie");
        let n = 64;
        let (s, g) = (uniform(&mut rng, 2 * n, 0.0, 1.0), uniform(&mut rng, 2 * n, 0.0, 1.0));
        let e: Vec<f32> = (0..n)
            .map(|i| f32::from(u8::from(rsa_core::l2(&s[2 * i..2 * i + 2], &g[2 * i..2 * i + 2]) < 0.4)))
            .collect();
        let mut out = Vec::new();
        for _ in 0..STEPS {
            let st = sie.fit(PairBatch { n, states: &s, goals: &g, labels: &e }).expect("fit");
            out.push(st.get("losses/sie_bce").expect("bce"));
        }
        let mut p = [0.0; 4];
        let goals: Vec<f32> = probe(2).into_iter().rev().collect();
        sie.predict(&probe(2), &goals, &mut p);
        out.extend(p.iter().map(|&v| f64::from(v)));
        out
    }

    /// MLP SF (32x32, lr 3e-3, gamma 0.9, tau 0.05, seed 4) on 64 random transitions: the TD loss
    /// of each update, then `psi` on four probe rows.
    fn sf_values() -> Vec<f64> {
        let cfg = MlpSfConfig {
            net: MlpConfig::new(vec![32, 32]),
            lr: 3e-3,
            gamma: 0.9,
            tau: 0.05,
            ..MlpSfConfig::default()
        };
        let mut sf = cfg.init(3, 2, 4).expect("sf");
        let mut rng = rsa_core::stream(4, "recorded/sf");
        let n = 64;
        let (s, s2) = (uniform(&mut rng, 3 * n, -1.0, 1.0), uniform(&mut rng, 3 * n, -1.0, 1.0));
        let (a, a2) = (uniform(&mut rng, 2 * n, -1.0, 1.0), uniform(&mut rng, 2 * n, -1.0, 1.0));
        let phi = uniform(&mut rng, n, 0.0, 1.0);
        let dones: Vec<f32> = (0..n).map(|i| if i % 5 == 0 { 1.0 } else { 0.0 }).collect();
        let b = SfBatch {
            n,
            states: &s,
            actions: &a,
            phi: &phi,
            next_states: &s2,
            next_actions: &a2,
            dones: &dones,
        };
        let mut out = Vec::new();
        for _ in 0..STEPS {
            out.push(sf.update(b).expect("update").get("losses/sf_td").expect("td"));
        }
        let mut p = [0.0; 4];
        sf.predict(&probe(3), &probe(2), &mut p);
        out.extend(p.iter().map(|&v| f64::from(v)));
        out
    }

    /// RND (defaults: 128x128 -> 32, lr 1e-3, seed 5) on 64 states of `[0, 1]^3`: the loss and the
    /// error's running std of each update, then the bonus on four probe rows.
    fn rnd_values() -> Vec<f64> {
        let mut rnd = RndConfig::default().init(3, 5).expect("rnd");
        let mut rng = rsa_core::stream(5, "recorded/rnd");
        let s = uniform(&mut rng, 3 * 64, 0.0, 1.0);
        let mut out = Vec::new();
        for _ in 0..STEPS {
            let st = rnd.update(&s).expect("update");
            out.push(st.get("losses/rnd").expect("loss"));
            out.push(st.get("charts/rnd_error_std").expect("std"));
        }
        let mut p = [0.0; 4];
        rnd.bonus(&probe(3), &mut p);
        out.extend(p.iter().map(|&v| f64::from(v)));
        // A checkpoint round trip keeps the values (the format is the burn models' too).
        let mut copy = RndConfig::default().init(3, 6).expect("rnd");
        copy.load_state(&rnd.save_state().expect("save")).expect("load");
        let mut q = [0.0; 4];
        copy.bonus(&probe(3), &mut q);
        assert_eq!(p, q);
        out
    }

    #[track_caller]
    fn assert_close(what: &str, got: &[f64], recorded: &[f64], rel: f64) {
        assert_eq!(got.len(), recorded.len(), "{what}: number of values");
        for (i, (g, r)) in got.iter().zip(recorded).enumerate() {
            assert!((g - r).abs() <= rel * (1e-3 + r.abs()), "{what}[{i}]: {g} vs recorded {r}");
        }
    }

    #[test]
    fn sac_reproduces_the_burn_reference() {
        assert_close("sac", &sac_values(false), &SAC, 1e-4);
        assert_close("sac layer norm", &sac_values(true), &SAC_LN, 1e-4);
    }

    #[test]
    fn mlp_sie_reproduces_the_burn_model() {
        assert_close("sie", &sie_values(false), &SIE, 1e-4);
        assert_close("sie layer norm", &sie_values(true), &SIE_LN, 1e-4);
    }

    #[test]
    fn mlp_sf_reproduces_the_burn_model() {
        assert_close("sf", &sf_values(), &SF, 1e-4);
    }

    #[test]
    fn rnd_reproduces_the_burn_model() {
        assert_close("rnd", &rnd_values(), &RND, 1e-4);
    }

    #[test]
    #[ignore = "prints the current values as tables"]
    fn print_values() {
        for (name, v) in [
            ("SAC", sac_values(false)),
            ("SAC_LN", sac_values(true)),
            ("SIE", sie_values(false)),
            ("SIE_LN", sie_values(true)),
            ("SF", sf_values()),
            ("RND", rnd_values()),
        ] {
            let body: Vec<String> = v.iter().map(|x| format!("{x:e}")).collect();
            println!("    const {name}: [f64; {}] = [{}];", v.len(), body.join(", "));
        }
    }

    // Recorded on commit 71892a1 (burn 0.22.1 flex, release test profile): `SAC*` from the
    // burn-tensor reference update (`sac/reference.rs`, copied from the host learner at init and
    // fed the same noise and batches), the others from the burn `MlpSie`, `MlpSf` and `Rnd`.
    const SAC: [f64; 21] = [
        6.428537368774414e-1,
        -1.2917969226837158e0,
        6.771654486656189e-1,
        -1.308306097984314e0,
        6.299753785133362e-1,
        -1.2348591089248657e0,
        5.594934225082397e-1,
        -1.3325742483139038e0,
        5.980384349822998e-1,
        -1.2819164991378784e0,
        6.084852814674377e-1,
        -1.3832381963729858e0,
        6.411420702934265e-1,
        -1.3737585544586182e0,
        5.794363617897034e-1,
        -1.3888134956359863e0,
        5.872743129730225e-1,
        -1.2988996505737305e0,
        5.824135541915894e-1,
        -1.3244712352752686e0,
        -3.0015588272362947e-3,
    ];
    const SAC_LN: [f64; 21] = [
        1.529066562652588e0,
        -9.637242555618286e-1,
        1.5385531187057495e0,
        -8.52011501789093e-1,
        1.3047120571136475e0,
        -9.161883592605591e-1,
        9.945056438446045e-1,
        -1.0286775827407837e0,
        9.957322478294373e-1,
        -8.762995600700378e-1,
        1.1117236614227295e0,
        -1.2750808000564575e0,
        1.0269514322280884e0,
        -1.2019779682159424e0,
        1.2513636350631714e0,
        -1.2675751447677612e0,
        1.257274866104126e0,
        -1.1430389881134033e0,
        1.177753210067749e0,
        -1.0186797380447388e0,
        -3.0045262537896633e-3,
    ];
    const SIE: [f64; 14] = [
        6.805016398429871e-1,
        6.784460544586182e-1,
        6.766606569290161e-1,
        6.751323938369751e-1,
        6.73749566078186e-1,
        6.725735664367676e-1,
        6.715333461761475e-1,
        6.705445647239685e-1,
        6.696399450302124e-1,
        6.688433885574341e-1,
        3.8983994722366333e-1,
        3.972679674625397e-1,
        4.173060953617096e-1,
        4.245339035987854e-1,
    ];
    const SIE_LN: [f64; 14] = [
        7.112141847610474e-1,
        6.846706867218018e-1,
        6.726863384246826e-1,
        6.707286834716797e-1,
        6.709206104278564e-1,
        6.690839529037476e-1,
        6.653685569763184e-1,
        6.608057022094727e-1,
        6.568971872329712e-1,
        6.54258131980896e-1,
        3.50286066532135e-1,
        3.96923691034317e-1,
        4.452288746833801e-1,
        5.106388926506042e-1,
    ];
    const SF: [f64; 14] = [
        1.799629032611847e-1,
        1.587541103363037e-1,
        1.3954898715019226e-1,
        1.2221461534500122e-1,
        1.0652372986078262e-1,
        9.24331471323967e-2,
        7.996708154678345e-2,
        6.947889178991318e-2,
        6.079629063606262e-2,
        5.410706624388695e-2,
        4.6388909220695496e-1,
        6.616129279136658e-1,
        5.824440121650696e-1,
        5.721246600151062e-1,
    ];
    const RND: [f64; 24] = [
        1.5216871950542554e-2,
        1.664758656561511e-3,
        1.073223669664003e-2,
        2.6301913699862144e-3,
        7.377711313893087e-3,
        3.4232850329444556e-3,
        4.940063416142948e-3,
        4.000450959942697e-3,
        3.309085361252073e-3,
        4.373555601143547e-3,
        2.3534149640909163e-3,
        4.574598013188876e-3,
        1.8744889057416003e-3,
        4.649827854430866e-3,
        1.6722446089261211e-3,
        4.644570536741426e-3,
        1.5879879865678959e-3,
        4.594320067316298e-3,
        1.5110191498024506e-3,
        4.523324589257024e-3,
        3.222210705280304e-1,
        8.503823280334473e-1,
        2.794354557991028e-1,
        1.6408720016479492e0,
    ];
}
