//! LinearRnd: novelty is high where the predictor never saw data, typed errors, checkpoints.

use rand::RngExt;
use rsa_core::{Checkpoint, Explorer, ModelError};
use rsa_models::linear::LinearRndConfig;

fn points(n: usize, x0: f32, x1: f32, rng: &mut rsa_core::Rng) -> Vec<f32> {
    (0..n).flat_map(|_| [x0 + (x1 - x0) * rng.random::<f32>(), 3.0 * rng.random::<f32>(), 0.0, 0.0]).collect()
}

#[test]
fn bonus_on_unvisited_regions_exceeds_visited() {
    let mut rng = rsa_core::stream(0, "rnd");
    let mut rnd = LinearRndConfig::default().init(4, 0).unwrap();
    for _ in 0..20 {
        rnd.update(&points(256, 0.0, 2.5, &mut rng)).unwrap();
    }
    let (seen, unseen) = (points(1000, 0.0, 2.5, &mut rng), points(1000, 2.5, 5.0, &mut rng));
    let (mut bs, mut bu) = (vec![0.0; 1000], vec![0.0; 1000]);
    rnd.bonus(&seen, &mut bs);
    rnd.bonus(&unseen, &mut bu);
    let (ms, mu) = (bs.iter().sum::<f32>() / 1000.0, bu.iter().sum::<f32>() / 1000.0);
    println!("mean bonus: visited {ms}, unvisited {mu}");
    assert!(mu > 5.0 * ms, "unvisited {mu} vs visited {ms}");
    // Far from the data (x in [4, 5]) is more novel than the data's edge.
    let far = points(500, 4.0, 5.0, &mut rng);
    let mut bf = vec![0.0; 500];
    rnd.bonus(&far, &mut bf);
    assert!(bf.iter().sum::<f32>() / 500.0 > ms * 5.0);
}

#[test]
fn errors_are_typed_and_checkpoints_exact() {
    let mut rng = rsa_core::stream(1, "rnd");
    let cfg = LinearRndConfig { solve_every: 2, ..LinearRndConfig::default() };
    let mut a = cfg.init(4, 3).unwrap();
    let mut bad = points(8, 0.0, 1.0, &mut rng);
    bad[5] = f32::NAN;
    assert!(matches!(a.update(&bad), Err(ModelError::NonFinite { index: 5, .. })));
    assert!(matches!(a.update(&[]), Err(ModelError::NotEnoughData { .. })));
    let data = points(300, 0.0, 3.0, &mut rng);
    a.update(&data).unwrap();
    let mut b = cfg.init(4, 3).unwrap();
    b.load_state(&a.save_state().unwrap()).unwrap();
    for _ in 0..3 {
        a.update(&data).unwrap();
        b.update(&data).unwrap();
    }
    let (mut x, mut y) = (vec![0.0; 300], vec![0.0; 300]);
    a.bonus(&data, &mut x);
    b.bonus(&data, &mut y);
    assert_eq!(x, y);
    assert!(
        matches!(LinearRndConfig { ridge: 0.0, ..cfg }.init(4, 0), Err(ModelError::InvalidConfig { field, .. }) if field == "ridge")
    );
}
