//! `MlpSie`: the state information estimator `I(s, g) = sigmoid(f([s, g]))` fitted by binary
//! cross-entropy (paper Eq. 3), one Adam step per `fit` on a minibatch.

use serde::{Deserialize, Serialize};

use super::adam::{Adam, AdamState};
use super::config_error::config_error as bad;
use super::host_mlp::{HostMlp, HostTrace};
use super::mlp::{MlpConfig, MlpState};
use super::threads::Threads;
use rsa_core::{Checkpoint, DataRequest, ModelError, PairBatch, ReachabilityEstimator, Stats};

/// Configuration of [`MlpSie`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct MlpSieConfig {
    /// The network on `[s, g]` (default: 256x256 relu).
    pub net: MlpConfig,
    /// Adam learning rate (default: 1e-3).
    pub lr: f32,
    /// Minibatch size asked for at each `fit` (default: 256).
    pub batch_size: usize,
    /// Threads for the matrix products; 0 = rayon's global pool (default: 1).
    pub threads: usize,
}

impl Default for MlpSieConfig {
    fn default() -> Self {
        Self { net: MlpConfig::default(), lr: 1e-3, batch_size: 256, threads: 1 }
    }
}

impl MlpSieConfig {
    /// Checks every field.
    pub fn validate(&self) -> Result<(), ModelError> {
        self.net.validate("sie.net")?;
        if !(self.lr > 0.0 && self.lr.is_finite()) {
            return Err(bad("sie.lr", self.lr, "must be a positive finite number"));
        }
        if self.batch_size == 0 {
            return Err(bad("sie.batch_size", self.batch_size, "must be at least 1"));
        }
        Ok(())
    }

    /// Builds the estimator; `seed` fixes the initial weights.
    pub fn init(&self, state_dim: usize, goal_dim: usize, seed: u64) -> Result<MlpSie, ModelError> {
        self.validate()?;
        if state_dim + goal_dim == 0 {
            return Err(bad("sie dims", state_dim + goal_dim, "state_dim + goal_dim must be at least 1"));
        }
        let mut rng = rsa_core::stream(seed, "sie/init");
        let net = self.net.init_host(state_dim + goal_dim, 1, 1, &mut rng);
        Ok(MlpSie {
            opt: Adam::new(self.lr, net.params()),
            scratch: Box::new(Scratch { grads: net.zeros_like(), ..Scratch::default() }),
            net,
            state_dim,
            goal_dim,
            threads: Threads::new(self.threads)?,
            cfg: self.clone(),
        })
    }
}

/// `I(s, g)`: an MLP with a sigmoid output trained by binary cross-entropy.
#[derive(Clone)]
pub struct MlpSie {
    cfg: MlpSieConfig,
    net: HostMlp,
    opt: Adam,
    state_dim: usize,
    goal_dim: usize,
    threads: Threads,
    scratch: Box<Scratch>,
}

/// The buffers of `fit` and `predict`, sized on first use.
#[derive(Clone, Default)]
struct Scratch {
    /// `[s, g]` rows, `[n, S + G]`.
    x: Vec<f32>,
    /// `dL/dz`, `[n]`.
    dz: Vec<f32>,
    trace: HostTrace,
    grads: Vec<Vec<f32>>,
}

/// `1 / (1 + e^-z)`, without overflow for either sign.
fn sigmoid(z: f32) -> f32 {
    if z >= 0.0 {
        1.0 / (1.0 + (-z).exp())
    } else {
        let e = z.exp();
        e / (1.0 + e)
    }
}

/// `ln(1 + e^z)`, without overflow for either sign.
fn softplus(z: f32) -> f32 {
    z.max(0.0) + (-z.abs()).exp().ln_1p()
}

#[derive(Serialize, Deserialize)]
struct SieState {
    net: MlpState,
    opt: AdamState,
}

/// `[s, g]` rows.
pub(crate) fn concat2(a: &[f32], wa: usize, b: &[f32], wb: usize, n: usize, out: &mut Vec<f32>) {
    out.clear();
    for i in 0..n {
        out.extend_from_slice(&a[i * wa..(i + 1) * wa]);
        out.extend_from_slice(&b[i * wb..(i + 1) * wb]);
    }
}

impl MlpSie {
    /// The configuration.
    pub fn config(&self) -> &MlpSieConfig {
        &self.cfg
    }
}

impl ReachabilityEstimator for MlpSie {
    fn state_dim(&self) -> usize {
        self.state_dim
    }
    fn goal_dim(&self) -> usize {
        self.goal_dim
    }

    #[track_caller]
    fn predict(&mut self, states: &[f32], goals: &[f32], out: &mut [f32]) {
        let (sd, gd, n) = (self.state_dim, self.goal_dim, out.len());
        assert_eq!(states.len(), n * sd, "sie.predict: states must be n x state_dim");
        assert_eq!(goals.len(), n * gd, "sie.predict: goals must be n x goal_dim");
        if n == 0 {
            return;
        }
        let (net, w) = (&self.net, &mut *self.scratch);
        concat2(states, sd, goals, gd, n, &mut w.x);
        self.threads.run_par(|par| {
            let z = net.forward(&w.x, 1, n, &mut w.trace, par);
            out.iter_mut().zip(z).for_each(|(o, &z)| *o = sigmoid(z));
        });
    }

    #[track_caller]
    fn fit(&mut self, data: PairBatch<'_>) -> Result<Stats, ModelError> {
        let (sd, gd, n) = (self.state_dim, self.goal_dim, data.n);
        assert_eq!(data.states.len(), n * sd, "sie.fit: states must be n x state_dim");
        assert_eq!(data.goals.len(), n * gd, "sie.fit: goals must be n x goal_dim");
        assert_eq!(data.labels.len(), n, "sie.fit: one label per pair");
        if n == 0 {
            return Err(ModelError::NotEnoughData { what: "sie.fit", have: 0, need: 1 });
        }
        if let Some(i) = data.labels.iter().position(|e| !(0.0..=1.0).contains(e)) {
            return Err(ModelError::NonFinite {
                what: "sie.fit labels (must be in [0, 1])",
                index: i,
                value: f64::from(data.labels[i]),
            });
        }
        let (net, opt, w) = (&mut self.net, &mut self.opt, &mut *self.scratch);
        concat2(data.states, sd, data.goals, gd, n, &mut w.x);
        self.threads.run_par(|par| {
            let z = net.forward(&w.x, 1, n, &mut w.trace, par);
            // BCE with logits: softplus(z) - e z; d/dz = sigmoid(z) - e.
            let mut sum = 0.0f64;
            w.dz.clear();
            for (&z, &e) in z.iter().zip(data.labels) {
                sum += f64::from(softplus(z) - z * e);
                w.dz.push((sigmoid(z) - e) / n as f32);
            }
            let loss = (sum / n as f64) as f32;
            let step = opt.begin_step();
            net.backward(
                &mut w.trace,
                &w.dz,
                Some(&mut w.grads),
                None,
                par,
                Some(&mut |i, p, g| opt.update_param(step, i, p, g, None)),
            );
            if !loss.is_finite() {
                return Err(ModelError::NonFinite { what: "sie loss", index: 0, value: f64::from(loss) });
            }
            Ok(Stats::new().with("losses/sie_bce", f64::from(loss)))
        })
    }

    fn data_request(&self) -> DataRequest {
        DataRequest::Minibatch { size: self.cfg.batch_size }
    }
}

impl Checkpoint for MlpSie {
    fn save_state(&self) -> Result<Vec<u8>, ModelError> {
        rsa_core::to_bytes(&SieState { net: self.net.state(), opt: self.opt.state() })
    }
    fn load_state(&mut self, bytes: &[u8]) -> Result<(), ModelError> {
        let s: SieState = rsa_core::from_bytes(bytes)?;
        self.net.load(&s.net)?;
        self.opt.load(&s.opt)
    }
}
