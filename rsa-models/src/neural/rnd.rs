//! `Rnd`: random network distillation. A fixed random target network, a predictor trained to match
//! it; the bonus is the prediction error divided by a running standard deviation of that error.

use serde::{Deserialize, Serialize};

use faer::Par;

use super::adam::{Adam, AdamState};
use super::config_error::config_error as bad;
use super::host_mlp::{HostMlp, HostTrace};
use super::mlp::{MlpConfig, MlpState};
use super::threads::Threads;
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
    /// Threads for the matrix products; 0 = rayon's global pool (default: 1).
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
            self.target.init_host(input_dim, self.embedding, 1, &mut rsa_core::stream(seed, "rnd/target"));
        let predictor = self.predictor.init_host(
            input_dim,
            self.embedding,
            1,
            &mut rsa_core::stream(seed, "rnd/predictor"),
        );
        Ok(Rnd {
            opt: Adam::new(self.lr, predictor.params()),
            scratch: Box::new(Scratch { grads: predictor.zeros_like(), ..Scratch::default() }),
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
    target: HostMlp,
    predictor: HostMlp,
    opt: Adam,
    input_dim: usize,
    stats: RunningMoments,
    threads: Threads,
    scratch: Box<Scratch>,
}

/// The buffers of `update` and `bonus`, sized on first use.
#[derive(Clone, Default)]
struct Scratch {
    /// Per-row errors, `[n]`.
    err: Vec<f32>,
    /// `f_hat(s) - f(s)`, then `dL/df_hat`, `[n, embedding]`.
    diff: Vec<f32>,
    trace: HostTrace,
    target_trace: HostTrace,
    grads: Vec<Vec<f32>>,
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

    /// Per-row squared prediction error `||f(s) - f_hat(s)||^2 / embedding` into `w.err`, the
    /// residual `f_hat(s) - f(s)` into `w.diff`; the predictor's forward pass stays in `w.trace`.
    fn error(target: &HostMlp, predictor: &HostMlp, states: &[f32], n: usize, w: &mut Scratch, par: Par) {
        let f = target.forward(states, 1, n, &mut w.target_trace, par);
        let f_hat = predictor.forward(states, 1, n, &mut w.trace, par);
        w.diff.clear();
        w.diff.extend(f_hat.iter().zip(f).map(|(a, b)| a - b));
        let e = w.diff.len() / n.max(1);
        w.err.clear();
        w.err.extend(w.diff.chunks_exact(e).map(|r| r.iter().map(|d| d * d).sum::<f32>() / e as f32));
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
        let (target, predictor, w) = (&self.target, &self.predictor, &mut *self.scratch);
        self.threads.run_par(|par| {
            Self::error(target, predictor, states, n, w, par);
            out.iter_mut().zip(&w.err).for_each(|(o, e)| *o = e / std);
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
        let denom = (n * self.cfg.embedding) as f32;
        let (target, predictor, opt, w) =
            (&self.target, &mut self.predictor, &mut self.opt, &mut *self.scratch);
        let stats = &mut self.stats;
        self.threads.run_par(|par| {
            Self::error(target, predictor, states, n, w, par);
            stats.push_batch(&w.err);
            let loss = w.err.iter().map(|&e| f64::from(e)).sum::<f64>() / n as f64;
            // L = mean_b mean_k diff^2 / 2 -> dL/dpred = diff / (n * embedding).
            w.diff.iter_mut().for_each(|d| *d /= denom);
            let step = opt.begin_step();
            predictor.backward(
                &mut w.trace,
                &w.diff,
                Some(&mut w.grads),
                None,
                par,
                Some(&mut |i, p, g| opt.update_param(step, i, p, g, None)),
            );
            Ok(Stats::new().with("losses/rnd", loss).with("charts/rnd_error_std", stats.std()))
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
