//! `Sac`: the SAC update (critic, actor, temperature, Polyak targets) and the act path.

use serde::{Deserialize, Serialize};

use super::config::{SacConfig, Temperature};
use super::squash;
use crate::neural::adam::{Adam, AdamState};
use crate::neural::backend::{self, T3, Threads};
use crate::neural::mlp::{HostMlp, Mlp, MlpState};
use rsa_core::{ActMode, Checkpoint, Learner, ModelError, Policy, Rng, Stats, TransitionBatch};

/// Up to this many rows, acting runs on the host mirror (no tensors, no allocation); above it the
/// batched tensor path is faster.
const HOST_ROWS: usize = 8;

/// Soft actor-critic, goal-conditioned: actor `pi(a | s, g)`, twin critics `Q_k(s, g, a)` (one
/// ensemble, one batched matmul per layer), Polyak targets, learnt temperature. Acts in `[-1, 1]^A`.
#[derive(Clone)]
pub struct Sac {
    cfg: SacConfig,
    state_dim: usize,
    goal_dim: usize,
    action_dim: usize,
    actor: Mlp,
    critic: Mlp,
    critic_target: Mlp,
    actor_opt: Adam,
    critic_opt: Adam,
    log_alpha: f32,
    alpha_adam: ScalarAdam,
    target_entropy: f32,
    /// Noise of the updates.
    rng: Rng,
    /// Noise of exploratory actions (separate, so acting never shifts the updates' draws).
    act_rng: Rng,
    updates: u64,
    threads: Threads,
    host_actor: HostMlp,
    host_stale: bool,
    row_in: Vec<f32>,
    row_out: Vec<f32>,
    scratch_sg: Vec<f32>,
    scratch_next: Vec<f32>,
    scratch_eps: Vec<f32>,
}

/// Adam on the scalar `log alpha`.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
struct ScalarAdam {
    t: u64,
    m: f64,
    v: f64,
}

impl ScalarAdam {
    fn step(&mut self, x: &mut f32, g: f64, lr: f32) {
        self.t += 1;
        self.m = 0.9 * self.m + 0.1 * g;
        self.v = 0.999 * self.v + 0.001 * g * g;
        let mh = self.m / (1.0 - 0.9f64.powi(self.t as i32));
        let vh = self.v / (1.0 - 0.999f64.powi(self.t as i32));
        *x -= (f64::from(lr) * mh / (vh.sqrt() + 1e-8)) as f32;
    }
}

#[derive(Serialize, Deserialize)]
struct SacState {
    actor: MlpState,
    critic: MlpState,
    critic_target: MlpState,
    actor_opt: AdamState,
    critic_opt: AdamState,
    log_alpha: f32,
    alpha_adam: ScalarAdam,
    rng: Rng,
    act_rng: Rng,
    updates: u64,
}

impl Sac {
    pub(crate) fn new(
        cfg: SacConfig,
        state_dim: usize,
        goal_dim: usize,
        action_dim: usize,
        seed: u64,
    ) -> Result<Self, ModelError> {
        let mut init = rsa_core::stream(seed, "sac/init");
        let obs = state_dim + goal_dim;
        let actor = cfg.actor.init(obs, 2 * action_dim, 1, &mut init);
        let critic = cfg.critic.init(obs + action_dim, 1, 2, &mut init);
        let critic_target = critic.clone();
        let (log_alpha, target_entropy) = match cfg.temperature {
            Temperature::Auto { initial, target_entropy } => {
                (initial.ln(), target_entropy.unwrap_or(-(action_dim as f32)))
            }
            Temperature::Fixed { value } => (value.max(f32::MIN_POSITIVE).ln(), 0.0),
        };
        let threads = Threads::new(cfg.threads)?;
        Ok(Self {
            actor_opt: Adam::new(cfg.actor_lr, actor.params()),
            critic_opt: Adam::new(cfg.critic_lr, critic.params()),
            host_actor: actor.host(0),
            actor,
            critic,
            critic_target,
            log_alpha,
            alpha_adam: ScalarAdam::default(),
            target_entropy,
            rng: rsa_core::stream(seed, "sac/update"),
            act_rng: rsa_core::stream(seed, "sac/act"),
            updates: 0,
            threads,
            host_stale: false,
            row_in: vec![0.0; obs],
            row_out: vec![0.0; 2 * action_dim],
            scratch_sg: Vec::new(),
            scratch_next: Vec::new(),
            scratch_eps: Vec::new(),
            cfg,
            state_dim,
            goal_dim,
            action_dim,
        })
    }

    /// The configuration this learner was built from.
    pub fn config(&self) -> &SacConfig {
        &self.cfg
    }

    /// Gradient updates per env step the driving agent should run.
    pub fn updates_per_step(&self) -> usize {
        self.cfg.updates_per_step
    }

    /// The current temperature `alpha`.
    pub fn alpha(&self) -> f32 {
        self.log_alpha.exp()
    }

    /// Multiply-adds of one update at batch size `n` (matmuls only; for FLOP accounting).
    pub fn macs_per_update(&self, n: usize) -> u64 {
        let a = self.actor.macs_per_row() as u64;
        let c = self.critic.macs_per_row() as u64 * 2;
        // Critic step: actor fwd (target), target critics fwd, critics fwd + full backward (2x).
        // Actor step: actor fwd + backward (2x), critics fwd + input-only backward (1x).
        let per_row = a + c + c * 3 + a * 3 + c * 2;
        per_row * n as u64
    }

    /// Number of updates done so far.
    pub fn updates(&self) -> u64 {
        self.updates
    }

    /// Concatenates `[s, g]` rows (and optionally `a`) into `out`.
    fn concat_rows(parts: &[(&[f32], usize)], n: usize, out: &mut Vec<f32>) {
        out.clear();
        for i in 0..n {
            for (data, w) in parts {
                out.extend_from_slice(&data[i * w..(i + 1) * w]);
            }
        }
    }

    fn fill_normal(rng: &mut Rng, out: &mut Vec<f32>, len: usize) {
        out.clear();
        out.extend((0..len).map(|_| rsa_core::normal(rng)));
    }

    fn update_inner(&mut self, b: &TransitionBatch) -> Result<Stats, ModelError> {
        let (n, sd, gd, ad) = (b.n, self.state_dim, self.goal_dim, self.action_dim);
        assert_eq!(b.dims.state, sd, "sac.update: batch state dim");
        assert_eq!(b.dims.goal, gd, "sac.update: batch goal dim");
        assert_eq!(b.dims.action, ad, "sac.update: batch action dim");
        if let Some(i) = b.rewards.iter().position(|r| !r.is_finite()) {
            return Err(ModelError::NonFinite {
                what: "sac.update rewards",
                index: i,
                value: f64::from(b.rewards[i]),
            });
        }
        let alpha = self.alpha();
        let obs = sd + gd;

        Self::concat_rows(&[(&b.states, sd), (&b.goals, gd)], n, &mut self.scratch_sg);
        let sg = backend::tensor(&self.scratch_sg, [1, n, obs]);
        Self::concat_rows(&[(&b.next_states, sd), (&b.goals, gd)], n, &mut self.scratch_next);
        let sg_next = backend::tensor(&self.scratch_next, [1, n, obs]);
        let actions = backend::tensor(&b.actions, [1, n, ad]);
        let rewards = backend::tensor(&b.rewards, [1, n, 1]);
        let not_done = backend::tensor(&b.dones, [1, n, 1]).neg().add_scalar(1.0);
        Self::fill_normal(&mut self.rng, &mut self.scratch_eps, 2 * n * ad);
        let eps_next = backend::tensor(&self.scratch_eps[..n * ad], [1, n, ad]);
        let eps_now = backend::tensor(&self.scratch_eps[n * ad..], [1, n, ad]);
        let (lo, hi) = (self.cfg.log_std_min, self.cfg.log_std_max);

        // Critic target (no gradient anywhere): y = r + gamma (1 - d) (min_k Q'_k(s', a') - alpha ln pi(a'|s')).
        let (head_next, _) = self.actor.forward(sg_next.clone(), false);
        let next = squash::sample(head_next, eps_next, lo, hi);
        let (q_next, _) = self.critic_target.forward(T3::cat(vec![sg_next, next.action], 2), false);
        let soft_v = q_next.min_dim(0) - next.log_prob.mul_scalar(alpha);
        let y = rewards + not_done * soft_v.mul_scalar(self.cfg.gamma);

        // Critic step: L = 1/2 sum_k mean_b (Q_k - y)^2.
        let (q, cache) = self.critic.forward(T3::cat(vec![sg.clone(), actions], 2), true);
        let td = q - y;
        let critic_loss = td.clone().square().sum().into_scalar::<f32>() * 0.5 / n as f32;
        let cache = cache.ok_or(ModelError::Backend("critic cache missing".into()))?;
        let (grads, _) = self.critic.backward(cache, td.div_scalar(n as f32), true, false);
        self.critic_opt.step(self.critic.params_mut(), grads);

        // Actor step: L = mean_b (alpha ln pi(a|s) - min_k Q_k(s, a)), a reparameterised.
        let (head, actor_cache) = self.actor.forward(sg.clone(), true);
        let pi = squash::sample(head, eps_now, lo, hi);
        let (q_pi, q_cache) = self.critic.forward(T3::cat(vec![sg, pi.action.clone()], 2), true);
        let q0 = q_pi.clone().narrow(0, 0, 1);
        let q1 = q_pi.clone().narrow(0, 1, 1);
        let pick0 = q0.clone().lower_equal(q1.clone()).float();
        let q_min = q0.min_pair(q1);
        let dq = T3::cat(vec![pick0.clone(), pick0.neg().add_scalar(1.0)], 0);
        let q_cache = q_cache.ok_or(ModelError::Backend("critic cache missing".into()))?;
        let (_, dx) = self.critic.backward(q_cache, dq, false, true);
        let dx = dx.ok_or(ModelError::Backend("critic input gradient missing".into()))?;
        let dq_da = dx.sum_dim(0).narrow(2, obs, ad);
        let d_head = pi.head_grad(dq_da, alpha);
        let actor_cache = actor_cache.ok_or(ModelError::Backend("actor cache missing".into()))?;
        let (actor_grads, _) = self.actor.backward(actor_cache, d_head, true, false);
        self.actor_opt.step(self.actor.params_mut(), actor_grads);
        let log_prob_mean = pi.log_prob.clone().mean().into_scalar::<f32>();
        let q_pi_mean = q_min.mean().into_scalar::<f32>();
        let actor_loss = alpha * log_prob_mean - q_pi_mean;

        // Temperature step: L = -mean_b log_alpha (ln pi + target_entropy).
        let mut alpha_loss = 0.0;
        if matches!(self.cfg.temperature, Temperature::Auto { .. }) {
            let g = -(f64::from(log_prob_mean) + f64::from(self.target_entropy));
            alpha_loss = -(self.log_alpha * (log_prob_mean + self.target_entropy));
            self.alpha_adam.step(&mut self.log_alpha, g, self.cfg.alpha_lr);
        }

        self.critic_target.soft_update(&self.critic, self.cfg.tau);
        self.updates += 1;
        self.host_stale = true;
        if !critic_loss.is_finite() {
            return Err(ModelError::NonFinite {
                what: "sac critic loss",
                index: 0,
                value: f64::from(critic_loss),
            });
        }
        Ok(Stats::new()
            .with("losses/critic", f64::from(critic_loss))
            .with("losses/actor", f64::from(actor_loss))
            .with("losses/alpha", f64::from(alpha_loss))
            .with("charts/alpha", f64::from(self.alpha()))
            .with("charts/entropy", -f64::from(log_prob_mean))
            .with("charts/q_pi", f64::from(q_pi_mean)))
    }

    /// Batched acting through the tensor path (large `n`, e.g. next actions for a minibatch).
    fn act_tensor(&mut self, states: &[f32], goals: &[f32], mode: ActMode, actions: &mut [f32]) {
        let (sd, gd, ad) = (self.state_dim, self.goal_dim, self.action_dim);
        let n = actions.len() / ad;
        Self::concat_rows(&[(states, sd), (goals, gd)], n, &mut self.scratch_sg);
        let x = backend::tensor(&self.scratch_sg, [1, n, sd + gd]);
        let eps = match mode {
            ActMode::Greedy => backend::zeros([1, n, ad]),
            ActMode::Explore => {
                Self::fill_normal(&mut self.act_rng, &mut self.scratch_eps, n * ad);
                backend::tensor(&self.scratch_eps, [1, n, ad])
            }
        };
        let (lo, hi) = (self.cfg.log_std_min, self.cfg.log_std_max);
        let threads = self.threads.clone();
        let actor = &self.actor;
        threads.run(|| {
            let (head, _) = actor.forward(x, false);
            backend::copy_to(squash::sample(head, eps, lo, hi).action, actions);
        });
    }

    fn act_rows(&mut self, states: &[f32], goals: &[f32], mode: ActMode, actions: &mut [f32]) {
        let (sd, gd, ad) = (self.state_dim, self.goal_dim, self.action_dim);
        let n = actions.len() / ad;
        if n > HOST_ROWS {
            return self.act_tensor(states, goals, mode, actions);
        }
        if self.host_stale {
            self.host_actor.refresh(&self.actor, 0);
            self.host_stale = false;
        }
        let (lo, hi) = (self.cfg.log_std_min, self.cfg.log_std_max);
        for i in 0..n {
            self.row_in[..sd].copy_from_slice(&states[i * sd..(i + 1) * sd]);
            self.row_in[sd..].copy_from_slice(&goals[i * gd..(i + 1) * gd]);
            self.host_actor.forward_row(&self.row_in, &mut self.row_out);
            for j in 0..ad {
                let mean = self.row_out[j];
                let u = match mode {
                    ActMode::Greedy => mean,
                    ActMode::Explore => {
                        let std = self.row_out[ad + j].clamp(lo, hi).exp();
                        mean + std * rsa_core::normal(&mut self.act_rng)
                    }
                };
                actions[i * ad + j] = u.tanh();
            }
        }
    }
}

impl Policy for Sac {
    fn state_dim(&self) -> usize {
        self.state_dim
    }
    fn goal_dim(&self) -> usize {
        self.goal_dim
    }
    fn action_dim(&self) -> usize {
        self.action_dim
    }

    #[track_caller]
    fn act_batch(&mut self, states: &[f32], goals: &[f32], mode: ActMode, actions: &mut [f32]) {
        let n = actions.len() / self.action_dim;
        assert_eq!(states.len(), n * self.state_dim, "sac.act_batch: states must be n x state_dim");
        assert_eq!(goals.len(), n * self.goal_dim, "sac.act_batch: goals must be n x goal_dim");
        self.act_rows(states, goals, mode, actions);
    }
}

impl Learner for Sac {
    fn update(&mut self, batch: &TransitionBatch) -> Result<Stats, ModelError> {
        let threads = self.threads.clone();
        threads.run(|| self.update_inner(batch))
    }

    fn batch_size(&self) -> usize {
        self.cfg.batch_size
    }

    #[track_caller]
    fn q_value(
        &mut self,
        states: &[f32],
        goals: &[f32],
        actions: &[f32],
        out: &mut [f32],
    ) -> Result<(), ModelError> {
        let (sd, gd, ad) = (self.state_dim, self.goal_dim, self.action_dim);
        let n = out.len();
        assert_eq!(states.len(), n * sd, "sac.q_value: states must be n x state_dim");
        assert_eq!(goals.len(), n * gd, "sac.q_value: goals must be n x goal_dim");
        assert_eq!(actions.len(), n * ad, "sac.q_value: actions must be n x action_dim");
        let mut x = Vec::with_capacity(n * (sd + gd + ad));
        Self::concat_rows(&[(states, sd), (goals, gd), (actions, ad)], n, &mut x);
        let threads = self.threads.clone();
        let critic = &self.critic;
        threads.run(|| {
            let (q, _) = critic.forward(backend::tensor_from_vec(x, [1, n, sd + gd + ad]), false);
            backend::copy_to(q.min_dim(0), out);
        });
        Ok(())
    }
}

impl Checkpoint for Sac {
    fn save_state(&self) -> Result<Vec<u8>, ModelError> {
        rsa_core::to_bytes(&SacState {
            actor: self.actor.state(),
            critic: self.critic.state(),
            critic_target: self.critic_target.state(),
            actor_opt: self.actor_opt.state(),
            critic_opt: self.critic_opt.state(),
            log_alpha: self.log_alpha,
            alpha_adam: self.alpha_adam.clone(),
            rng: self.rng.clone(),
            act_rng: self.act_rng.clone(),
            updates: self.updates,
        })
    }

    fn load_state(&mut self, bytes: &[u8]) -> Result<(), ModelError> {
        let s: SacState = rsa_core::from_bytes(bytes)?;
        self.actor.load(&s.actor)?;
        self.critic.load(&s.critic)?;
        self.critic_target.load(&s.critic_target)?;
        self.actor_opt.load(&s.actor_opt)?;
        self.critic_opt.load(&s.critic_opt)?;
        self.log_alpha = s.log_alpha;
        self.alpha_adam = s.alpha_adam;
        self.rng = s.rng;
        self.act_rng = s.act_rng;
        self.updates = s.updates;
        self.host_stale = true;
        Ok(())
    }
}
