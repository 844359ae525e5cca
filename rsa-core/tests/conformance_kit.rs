//! The conformance kit accepts the toy tasks and built-ins and rejects broken plugins.

use rsa_core::builtin::{CountExplorerConfig, UniformPolicyConfig};
use rsa_core::testing::*;
use rsa_core::{Explorer, Learner, Policy, ReachabilityEstimator};

#[test]
fn toy_rooms_pass_check_env() {
    for cfg in [PointRoomConfig::default(), PointRoomConfig::with_corner_trap()] {
        let f = PointRoomFactory::new(cfg).unwrap();
        check_env(&f, &EnvCheck::default()).unwrap();
    }
}

#[test]
fn check_env_rejects_each_breakage() {
    for (b, check) in [
        (Breakage::EscapableTrap, "irreversibility"),
        (Breakage::Nondeterministic, "determinism"),
        (Breakage::WrongDims, "dims"),
        (Breakage::AcceptsNan, "non_finite_action"),
    ] {
        let err = check_env(
            &BrokenEnvFactory::new(b),
            &EnvCheck { steps: 3000, resets: 30, ..EnvCheck::default() },
        )
        .expect_err(&format!("{b:?} passed the kit"));
        assert_eq!(err.check, check, "{b:?}: {err}");
    }
}

#[test]
fn check_estimator_rejects_each_breakage() {
    for (b, check) in [(Breakage::OutOfRange, "range"), (Breakage::BatchDependent, "batch_vs_single")] {
        let err = check_estimator(&|_| -> Box<dyn ReachabilityEstimator> {
            Box::new(BrokenEstimator::new(b, 2, 2))
        })
        .expect_err(&format!("{b:?} passed the kit"));
        assert_eq!(err.check, check, "{b:?}: {err}");
    }
}

#[test]
fn builtins_pass_their_checks() {
    check_learner(&|seed| -> Box<dyn Learner> {
        Box::new(UniformPolicyConfig::default().init(4, 2, 2, seed))
    })
    .unwrap();
    check_policy(&|seed| -> Box<dyn Policy> { Box::new(UniformPolicyConfig::default().init(4, 2, 2, seed)) })
        .unwrap();
    check_explorer(&|_| -> Box<dyn Explorer> { Box::new(CountExplorerConfig::default().init(4).unwrap()) })
        .unwrap();
}

#[test]
fn count_explorer_bonus_drops_where_visited() {
    let mut ex = CountExplorerConfig::default().init(2).unwrap();
    let visited = [0.1f32, 0.1];
    for _ in 0..50 {
        ex.update(&visited).unwrap();
    }
    let mut b = [0.0; 2];
    ex.bonus(&[0.1, 0.1, 0.9, 0.9], &mut b);
    assert!(b[0] < 0.2 && b[1] == 1.0, "bonus visited {} unvisited {}", b[0], b[1]);
}

#[test]
fn trap_room_is_irreversible_inside_trap_only() {
    use rsa_core::Env;
    let mut room = PointRoom::new(PointRoomConfig::with_corner_trap()).unwrap();
    room.set_state(&[0.7, 0.1]).unwrap();
    assert!(!room.is_irreversible());
    room.step(&[1.0, 0.0]).unwrap();
    assert!(room.is_irreversible());
    let before = room.observe();
    for _ in 0..100 {
        room.step(&[-1.0, 1.0]).unwrap();
    }
    assert_eq!(room.observe(), before);
    assert!(room.is_irreversible());
}
