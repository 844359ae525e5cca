//! `MlpSf`: successor features `psi^{pi_r}(s, a)` of the reset policy, learnt by TD with a
//! Polyak-averaged target network; next actions `a'` come from the reset policy (paper Eq. 4).

use serde::{Deserialize, Serialize};

use super::adam::{Adam, AdamState};
use super::backend::{self, Threads};
use super::config_error::config_error as bad;
use super::mlp::{Mlp, MlpConfig, MlpState};
use super::sie::concat2;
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
    /// Threads for the tensor operations; 0 = rayon's global pool (default: 1).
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
        let net = self.net.init(state_dim + action_dim, 1, 1, &mut rng);
        Ok(MlpSf {
            opt: Adam::new(self.lr, net.params()),
            target: net.clone(),
            net,
            state_dim,
            action_dim,
            threads: Threads::new(self.threads)?,
            cfg: self.clone(),
            scratch: Vec::new(),
        })
    }
}

/// `psi(s, a)`: an MLP trained by TD(0) towards `phi + gamma (1 - d) psi_target(s', a')`.
#[derive(Clone)]
pub struct MlpSf {
    cfg: MlpSfConfig,
    net: Mlp,
    target: Mlp,
    opt: Adam,
    state_dim: usize,
    action_dim: usize,
    threads: Threads,
    scratch: Vec<f32>,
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
        concat2(states, sd, actions, ad, n, &mut self.scratch);
        let x = backend::tensor(&self.scratch, [1, n, sd + ad]);
        let net = &self.net;
        self.threads.run(|| backend::copy_to(net.forward(x, false).0, out));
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
        concat2(b.states, sd, b.actions, ad, n, &mut self.scratch);
        let x = backend::tensor(&self.scratch, [1, n, sd + ad]);
        concat2(b.next_states, sd, b.next_actions, ad, n, &mut self.scratch);
        let x_next = backend::tensor(&self.scratch, [1, n, sd + ad]);
        let phi = backend::tensor(b.phi, [1, n, 1]);
        let not_done = backend::tensor(b.dones, [1, n, 1]).neg().add_scalar(1.0);
        let threads = self.threads.clone();
        threads.run(|| {
            let (psi_next, _) = self.target.forward(x_next, false);
            let y = phi + not_done * psi_next.mul_scalar(self.cfg.gamma);
            let (psi, cache) = self.net.forward(x, true);
            let cache = cache.ok_or(ModelError::Backend("sf cache missing".into()))?;
            let td = psi - y;
            let loss = td.clone().square().mean().into_scalar::<f32>() * 0.5;
            let (grads, _) = self.net.backward(cache, td.div_scalar(n as f32), true, false);
            self.opt.step(self.net.params_mut(), grads);
            self.target.soft_update(&self.net, self.cfg.tau);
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
