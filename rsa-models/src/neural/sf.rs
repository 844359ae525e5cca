//! `MlpSf`: successor features `psi^{pi_r}(s, a)` of the reset policy, learnt by TD with a
//! Polyak-averaged target network; next actions `a'` come from the reset policy (paper Eq. 4).

use serde::{Deserialize, Serialize};

use super::adam::{Adam, AdamState};
use super::config_error::config_error as bad;
use super::host_mlp::{HostMlp, HostTrace};
use super::mlp::{MlpConfig, MlpState};
use super::sie::concat2;
use super::threads::Threads;
use rsa_core::{Checkpoint, DataRequest, ModelError, SfBatch, Stats, SuccessorFeatures};

/// Configuration of [`MlpSf`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct MlpSfConfig {
    /// The network on `[s, a]` (default: 256x256 relu).
    pub net: MlpConfig,
    /// Adam learning rate (default: 3e-4).
    pub lr: f32,
    /// Discount of the successor features (default: 0.99).
    pub gamma: f32,
    /// Polyak coefficient of the target network (default: 0.005).
    pub tau: f32,
    /// Minibatch size asked for at each update (default: 256).
    pub batch_size: usize,
    /// Threads for the matrix products; 0 = rayon's global pool (default: 1).
    pub threads: usize,
}

impl Default for MlpSfConfig {
    fn default() -> Self {
        Self { net: MlpConfig::default(), lr: 3e-4, gamma: 0.99, tau: 0.005, batch_size: 256, threads: 1 }
    }
}

impl MlpSfConfig {
    /// Checks every field.
    pub fn validate(&self) -> Result<(), ModelError> {
        self.net.validate("sf.net")?;
        if !(self.lr > 0.0 && self.lr.is_finite()) {
            return Err(bad("sf.lr", self.lr, "must be a positive finite number"));
        }
        if !(0.0..1.0).contains(&self.gamma) {
            return Err(bad("sf.gamma", self.gamma, "must lie in [0, 1)"));
        }
        if !(self.tau > 0.0 && self.tau <= 1.0) {
            return Err(bad("sf.tau", self.tau, "must lie in (0, 1]"));
        }
        if self.batch_size == 0 {
            return Err(bad("sf.batch_size", self.batch_size, "must be at least 1"));
        }
        Ok(())
    }

    /// Builds the model; `seed` fixes the initial weights.
    pub fn init(&self, state_dim: usize, action_dim: usize, seed: u64) -> Result<MlpSf, ModelError> {
        self.validate()?;
        if state_dim + action_dim == 0 {
            return Err(bad("sf dims", state_dim + action_dim, "state_dim + action_dim must be at least 1"));
        }
        let mut rng = rsa_core::stream(seed, "sf/init");
        let net = self.net.init_host(state_dim + action_dim, 1, 1, &mut rng);
        Ok(MlpSf {
            opt: Adam::new(self.lr, net.params()),
            scratch: Box::new(Scratch { grads: net.zeros_like(), ..Scratch::default() }),
            target: net.clone(),
            net,
            state_dim,
            action_dim,
            threads: Threads::new(self.threads)?,
            cfg: self.clone(),
        })
    }
}

/// `psi(s, a)`: an MLP trained by TD(0) towards `phi + gamma (1 - d) psi_target(s', a')`.
#[derive(Clone)]
pub struct MlpSf {
    cfg: MlpSfConfig,
    net: HostMlp,
    target: HostMlp,
    opt: Adam,
    state_dim: usize,
    action_dim: usize,
    threads: Threads,
    scratch: Box<Scratch>,
}

/// The buffers of `update` and `predict`, sized on first use.
#[derive(Clone, Default)]
struct Scratch {
    /// `[s, a]` rows, `[n, S + A]`.
    x: Vec<f32>,
    /// `[s', a']` rows, `[n, S + A]`.
    x_next: Vec<f32>,
    /// TD targets `y`, then `dL/dpsi = (psi - y) / n`, `[n]`.
    td: Vec<f32>,
    trace: HostTrace,
    target_trace: HostTrace,
    grads: Vec<Vec<f32>>,
}

#[derive(Serialize, Deserialize)]
struct SfState {
    net: MlpState,
    target: MlpState,
    opt: AdamState,
}

impl MlpSf {
    /// The configuration.
    pub fn config(&self) -> &MlpSfConfig {
        &self.cfg
    }
}

impl SuccessorFeatures for MlpSf {
    fn state_dim(&self) -> usize {
        self.state_dim
    }
    fn action_dim(&self) -> usize {
        self.action_dim
    }

    #[track_caller]
    fn predict(&mut self, states: &[f32], actions: &[f32], out: &mut [f32]) {
        let (sd, ad, n) = (self.state_dim, self.action_dim, out.len());
        assert_eq!(states.len(), n * sd, "sf.predict: states must be n x state_dim");
        assert_eq!(actions.len(), n * ad, "sf.predict: actions must be n x action_dim");
        if n == 0 {
            return;
        }
        let (net, w) = (&self.net, &mut *self.scratch);
        concat2(states, sd, actions, ad, n, &mut w.x);
        self.threads.run_par(|par| out.copy_from_slice(net.forward(&w.x, 1, n, &mut w.trace, par)));
    }

    #[track_caller]
    fn update(&mut self, b: SfBatch<'_>) -> Result<Stats, ModelError> {
        let (sd, ad, n) = (self.state_dim, self.action_dim, b.n);
        assert_eq!(b.states.len(), n * sd, "sf.update: states must be n x state_dim");
        assert_eq!(b.next_states.len(), n * sd, "sf.update: next_states must be n x state_dim");
        assert_eq!(b.actions.len(), n * ad, "sf.update: actions must be n x action_dim");
        assert_eq!(b.next_actions.len(), n * ad, "sf.update: next_actions must be n x action_dim");
        assert_eq!(b.phi.len(), n, "sf.update: one phi per transition");
        assert_eq!(b.dones.len(), n, "sf.update: one done per transition");
        if n == 0 {
            return Err(ModelError::NotEnoughData { what: "sf.update", have: 0, need: 1 });
        }
        if let Some(i) = b.phi.iter().position(|p| !p.is_finite()) {
            return Err(ModelError::NonFinite {
                what: "sf.update phi",
                index: i,
                value: f64::from(b.phi[i]),
            });
        }
        let (gamma, tau) = (self.cfg.gamma, self.cfg.tau);
        let (net, target, opt, w) = (&mut self.net, &mut self.target, &mut self.opt, &mut *self.scratch);
        concat2(b.states, sd, b.actions, ad, n, &mut w.x);
        concat2(b.next_states, sd, b.next_actions, ad, n, &mut w.x_next);
        self.threads.run_par(|par| {
            // TD(0) target y = phi + gamma (1 - d) psi_target(s', a'), then td = psi(s, a) - y.
            let psi_next = target.forward(&w.x_next, 1, n, &mut w.target_trace, par);
            w.td.clear();
            w.td.extend((0..n).map(|i| b.phi[i] + (1.0 - b.dones[i]) * (psi_next[i] * gamma)));
            let psi = net.forward(&w.x, 1, n, &mut w.trace, par);
            let mut sq = 0.0f64;
            for (td, &p) in w.td.iter_mut().zip(psi) {
                let d = p - *td;
                sq += f64::from(d) * f64::from(d);
                *td = d / n as f32;
            }
            let loss = (0.5 * sq / n as f64) as f32;
            // Adam runs layer by layer inside the backward pass; the target's Polyak step
            // `target <- (1 - tau) target + tau psi` shares that pass (the target is not read again).
            let step = opt.begin_step();
            net.backward(
                &mut w.trace,
                &w.td,
                Some(&mut w.grads),
                None,
                par,
                Some(&mut |i, p, g| {
                    opt.update_param(step, i, p, g, Some((&mut target.params_mut()[i], tau)))
                }),
            );
            if !loss.is_finite() {
                return Err(ModelError::NonFinite { what: "sf TD loss", index: 0, value: f64::from(loss) });
            }
            Ok(Stats::new().with("losses/sf_td", f64::from(loss)))
        })
    }

    fn data_request(&self) -> DataRequest {
        DataRequest::Minibatch { size: self.cfg.batch_size }
    }
}

impl Checkpoint for MlpSf {
    fn save_state(&self) -> Result<Vec<u8>, ModelError> {
        rsa_core::to_bytes(&SfState {
            net: self.net.state(),
            target: self.target.state(),
            opt: self.opt.state(),
        })
    }
    fn load_state(&mut self, bytes: &[u8]) -> Result<(), ModelError> {
        let s: SfState = rsa_core::from_bytes(bytes)?;
        self.net.load(&s.net)?;
        self.target.load(&s.target)?;
        self.opt.load(&s.opt)
    }
}
