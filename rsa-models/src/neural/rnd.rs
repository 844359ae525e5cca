//! `Rnd`: random network distillation. A fixed random target network, a predictor trained to match
//! it; the bonus is the prediction error divided by a running standard deviation of that error.

use serde::{Deserialize, Serialize};

use super::adam::{Adam, AdamState};
use super::backend::{self, T3, Threads};
use super::config_error::config_error as bad;
use super::mlp::{Mlp, MlpConfig, MlpState};
use rsa_core::{Checkpoint, Explorer, ModelError, Stats};

/// Configuration of [`Rnd`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RndConfig {
    /// The fixed random target network (default: 128x128 relu).
    pub target: MlpConfig,
    /// The trained predictor (default: 128x128 relu).
    pub predictor: MlpConfig,
    /// Width of the embedding both networks output (default: 32).
    pub embedding: usize,
    /// Adam learning rate of the predictor (default: 1e-3).
    pub lr: f32,
    /// Threads for the tensor operations; 0 = rayon's global pool (default: 1).
    pub threads: usize,
}

impl Default for RndConfig {
    fn default() -> Self {
        Self {
            target: MlpConfig::new(vec![128, 128]),
            predictor: MlpConfig::new(vec![128, 128]),
            embedding: 32,
            lr: 1e-3,
            threads: 1,
        }
    }
}

impl RndConfig {
    /// Checks every field.
    pub fn validate(&self) -> Result<(), ModelError> {
        self.target.validate("rnd.target")?;
        self.predictor.validate("rnd.predictor")?;
        if self.embedding == 0 {
            return Err(bad("rnd.embedding", self.embedding, "must be at least 1"));
        }
        if !(self.lr > 0.0 && self.lr.is_finite()) {
            return Err(bad("rnd.lr", self.lr, "must be a positive finite number"));
        }
        Ok(())
    }

    /// Builds the explorer over states of length `input_dim`; `seed` fixes both networks.
    pub fn init(&self, input_dim: usize, seed: u64) -> Result<Rnd, ModelError> {
        self.validate()?;
        if input_dim == 0 {
            return Err(bad("rnd input_dim", input_dim, "must be at least 1"));
        }
        let target =
            self.target.init(input_dim, self.embedding, 1, &mut rsa_core::stream(seed, "rnd/target"));
        let predictor =
            self.predictor.init(input_dim, self.embedding, 1, &mut rsa_core::stream(seed, "rnd/predictor"));
        Ok(Rnd {
            opt: Adam::new(self.lr, predictor.params()),
            target,
            predictor,
            input_dim,
            stats: RunningMoments::default(),
            threads: Threads::new(self.threads)?,
            cfg: self.clone(),
        })
    }
}

/// Running mean and variance of the raw error (Chan et al. parallel update).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
struct RunningMoments {
    count: f64,
    mean: f64,
    m2: f64,
}

impl RunningMoments {
    fn push_batch(&mut self, xs: &[f32]) {
        if xs.is_empty() {
            return;
        }
        let n = xs.len() as f64;
        let mean = xs.iter().map(|&x| f64::from(x)).sum::<f64>() / n;
        let m2 = xs.iter().map(|&x| (f64::from(x) - mean).powi(2)).sum::<f64>();
        let total = self.count + n;
        let delta = mean - self.mean;
        self.mean += delta * n / total;
        self.m2 += m2 + delta * delta * self.count * n / total;
        self.count = total;
    }

    fn std(&self) -> f64 {
        if self.count < 2.0 { 1.0 } else { (self.m2 / self.count).sqrt().max(1e-8) }
    }
}

/// Random network distillation.
#[derive(Clone)]
pub struct Rnd {
    cfg: RndConfig,
    target: Mlp,
    predictor: Mlp,
    opt: Adam,
    input_dim: usize,
    stats: RunningMoments,
    threads: Threads,
}

#[derive(Serialize, Deserialize)]
struct RndState {
    predictor: MlpState,
    target: MlpState,
    opt: AdamState,
    stats: RunningMoments,
}

impl Rnd {
    /// The configuration.
    pub fn config(&self) -> &RndConfig {
        &self.cfg
    }

    /// Per-row squared prediction error `||f(s) - f_hat(s)||^2 / embedding` and the residual.
    fn error(&self, states: &[f32], n: usize, keep: bool) -> (T3, T3, Option<super::mlp::MlpCache>) {
        let x = backend::tensor(states, [1, n, self.input_dim]);
        let (f, _) = self.target.forward(x.clone(), false);
        let (f_hat, cache) = self.predictor.forward(x, keep);
        let diff = f_hat - f;
        let err = diff.clone().square().mean_dim(2);
        (err, diff, cache)
    }
}

impl Explorer for Rnd {
    fn input_dim(&self) -> usize {
        self.input_dim
    }

    #[track_caller]
    fn bonus(&mut self, states: &[f32], out: &mut [f32]) {
        let n = out.len();
        assert_eq!(states.len(), n * self.input_dim, "rnd.bonus: states must be n x input_dim");
        if n == 0 {
            return;
        }
        let std = self.stats.std() as f32;
        let this = &*self;
        this.threads.run(|| {
            let (err, _, _) = this.error(states, n, false);
            backend::copy_to(err.div_scalar(std), out);
        });
    }

    #[track_caller]
    fn update(&mut self, states: &[f32]) -> Result<Stats, ModelError> {
        let n = states.len() / self.input_dim;
        assert_eq!(states.len(), n * self.input_dim, "rnd.update: states must be n x input_dim");
        if n == 0 {
            return Err(ModelError::NotEnoughData { what: "rnd.update", have: 0, need: 1 });
        }
        if let Some(i) = states.iter().position(|v| !v.is_finite()) {
            return Err(ModelError::NonFinite {
                what: "rnd.update states",
                index: i,
                value: f64::from(states[i]),
            });
        }
        let threads = self.threads.clone();
        threads.run(|| {
            let (err, diff, cache) = self.error(states, n, true);
            let cache = cache.ok_or(ModelError::Backend("rnd cache missing".into()))?;
            let errs = backend::to_vec(&err);
            self.stats.push_batch(&errs);
            let loss = errs.iter().map(|&e| f64::from(e)).sum::<f64>() / n as f64;
            // L = mean_b mean_k diff^2 / 2 -> dL/dpred = diff / (n * embedding).
            let dy = diff.div_scalar((n * self.cfg.embedding) as f32);
            let (grads, _) = self.predictor.backward(cache, dy, true, false);
            self.opt.step(self.predictor.params_mut(), grads);
            Ok(Stats::new().with("losses/rnd", loss).with("charts/rnd_error_std", self.stats.std()))
        })
    }
}

impl Checkpoint for Rnd {
    fn save_state(&self) -> Result<Vec<u8>, ModelError> {
        rsa_core::to_bytes(&RndState {
            predictor: self.predictor.state(),
            target: self.target.state(),
            opt: self.opt.state(),
            stats: self.stats.clone(),
        })
    }
    fn load_state(&mut self, bytes: &[u8]) -> Result<(), ModelError> {
        let s: RndState = rsa_core::from_bytes(bytes)?;
        self.predictor.load(&s.predictor)?;
        self.target.load(&s.target)?;
        self.opt.load(&s.opt)?;
        self.stats = s.stats;
        Ok(())
    }
}
