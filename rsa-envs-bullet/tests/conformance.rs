//! The core conformance kit on both point maze tasks, at 20 Hz (default) and GR's 100 Hz.

use rsa_core::testing::{EnvCheck, check_env};
use rsa_envs_bullet::{PointMazeConfig, PointMazeFactory};

#[test]
fn point_imaze_passes_check_env() {
    for k in [5, 1] {
        let f = PointMazeFactory::new("point-imaze", PointMazeConfig::default().with_frame_skip(k))
            .expect("factory");
        check_env(&f, &EnvCheck::default()).unwrap_or_else(|e| panic!("frame_skip {k}: {e}"));
    }
}

#[test]
fn point_imaze_trap_passes_check_env() {
    for k in [5, 1] {
        let f = PointMazeFactory::new("point-imaze-trap", PointMazeConfig::trap_default().with_frame_skip(k))
            .expect("factory");
        check_env(&f, &EnvCheck { steps: 3000, ..EnvCheck::default() })
            .unwrap_or_else(|e| panic!("frame_skip {k}: {e}"));
    }
}
