//! The SAC update on burn tensors (the implementation before the host kernel), kept as an oracle:
//! the agreement test checks the host update against it, and the benchmark times both in one run.

use crate::neural::adam::Adam;
use crate::neural::backend::{self, T3, Threads};
use crate::neural::mlp::Mlp;
use rsa_core::{ModelError, Rng, TransitionBatch};

use super::Sac;
use super::config::{SacConfig, Temperature};
use super::scalar_adam::ScalarAdam;
use super::squash::{HALF_LN_2PI, SQUASH_EPS};

/// A copy of a [`Sac`]'s networks, optimisers and update noise that updates through burn tensors.
#[derive(Clone)]
pub(crate) struct ReferenceSac {
    cfg: SacConfig,
    dims: (usize, usize, usize),
    pub(crate) actor: Mlp,
    pub(crate) critic: Mlp,
    pub(crate) critic_target: Mlp,
    actor_opt: Adam,
    critic_opt: Adam,
    pub(crate) log_alpha: f32,
    alpha_adam: ScalarAdam,
    target_entropy: f32,
    rng: Rng,
    threads: Threads,
}

impl ReferenceSac {
    /// Copies `sac` (parameters, Adam moments, temperature, update RNG).
    pub(crate) fn from_sac(sac: &Sac) -> Result<Self, ModelError> {
        let parts = sac.reference_parts();
        let cfg = parts.cfg.clone();
        let (sd, gd, ad) = parts.dims;
        let mut init = rsa_core::stream(0, "sac/reference");
        let mut actor = cfg.actor.init(sd + gd, 2 * ad, 1, &mut init);
        let mut critic = cfg.critic.init(sd + gd + ad, 1, 2, &mut init);
        actor.load(&parts.actor)?;
        critic.load(&parts.critic)?;
        let mut critic_target = critic.clone();
        critic_target.load(&parts.critic_target)?;
        let mut actor_opt = Adam::new(cfg.actor_lr, actor.params());
        let mut critic_opt = Adam::new(cfg.critic_lr, critic.params());
        actor_opt.load(&parts.actor_opt)?;
        critic_opt.load(&parts.critic_opt)?;
        Ok(Self {
            threads: Threads::new(cfg.threads)?,
            cfg,
            dims: parts.dims,
            actor,
            critic,
            critic_target,
            actor_opt,
            critic_opt,
            log_alpha: parts.log_alpha,
            alpha_adam: parts.alpha_adam,
            target_entropy: parts.target_entropy,
            rng: parts.rng,
        })
    }

    /// One SAC update; returns `(critic loss, actor loss)`.
    pub(crate) fn update(&mut self, b: &TransitionBatch) -> Result<(f32, f32), ModelError> {
        let threads = self.threads.clone();
        threads.run(|| self.update_inner(b))
    }

    fn update_inner(&mut self, b: &TransitionBatch) -> Result<(f32, f32), ModelError> {
        let (sd, gd, ad) = self.dims;
        let n = b.n;
        let alpha = self.log_alpha.exp();
        let obs = sd + gd;
        let mut sg = Vec::new();
        Sac::concat_rows(&[(&b.states, sd), (&b.goals, gd)], n, &mut sg);
        let sg = backend::tensor(&sg, [1, n, obs]);
        let mut sg_next = Vec::new();
        Sac::concat_rows(&[(&b.next_states, sd), (&b.goals, gd)], n, &mut sg_next);
        let sg_next = backend::tensor(&sg_next, [1, n, obs]);
        let actions = backend::tensor(&b.actions, [1, n, ad]);
        let rewards = backend::tensor(&b.rewards, [1, n, 1]);
        let not_done = backend::tensor(&b.dones, [1, n, 1]).neg().add_scalar(1.0);
        let eps: Vec<f32> = (0..2 * n * ad).map(|_| rsa_core::normal(&mut self.rng)).collect();
        let eps_next = backend::tensor(&eps[..n * ad], [1, n, ad]);
        let eps_now = backend::tensor(&eps[n * ad..], [1, n, ad]);
        let (lo, hi) = (self.cfg.log_std_min, self.cfg.log_std_max);

        let (head_next, _) = self.actor.forward(sg_next.clone(), false);
        let next = sample(head_next, eps_next, lo, hi);
        let (q_next, _) = self.critic_target.forward(T3::cat(vec![sg_next, next.action], 2), false);
        let soft_v = q_next.min_dim(0) - next.log_prob.mul_scalar(alpha);
        let y = rewards + not_done * soft_v.mul_scalar(self.cfg.gamma);

        let (q, cache) = self.critic.forward(T3::cat(vec![sg.clone(), actions], 2), true);
        let td = q - y;
        let critic_loss = td.clone().square().sum().into_scalar::<f32>() * 0.5 / n as f32;
        let cache = cache.ok_or(ModelError::Backend("critic cache missing".into()))?;
        let (grads, _) = self.critic.backward(cache, td.div_scalar(n as f32), true, false);
        self.critic_opt.step(self.critic.params_mut(), grads);

        let (head, actor_cache) = self.actor.forward(sg.clone(), true);
        let pi = sample(head, eps_now, lo, hi);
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

        if matches!(self.cfg.temperature, Temperature::Auto { .. }) {
            let g = -(f64::from(log_prob_mean) + f64::from(self.target_entropy));
            self.alpha_adam.step(&mut self.log_alpha, g, self.cfg.alpha_lr);
        }
        self.critic_target.soft_update(&self.critic, self.cfg.tau);
        Ok((critic_loss, alpha * log_prob_mean - q_pi_mean))
    }
}

/// A sampled batch of squashed actions on tensors (see [`super::squash::Squashed`]).
struct TensorSquashed {
    action: T3,
    log_prob: T3,
    eps: T3,
    std: T3,
    in_range: T3,
}

fn sample(head: T3, eps: T3, log_std_min: f32, log_std_max: f32) -> TensorSquashed {
    let a_dim = head.dims()[2] / 2;
    let mean = head.clone().narrow(2, 0, a_dim);
    let log_std_raw = head.narrow(2, a_dim, a_dim);
    let in_range = log_std_raw
        .clone()
        .greater_equal_elem(log_std_min)
        .float()
        .mul(log_std_raw.clone().lower_equal_elem(log_std_max).float());
    let log_std = log_std_raw.clamp(log_std_min, log_std_max);
    let std = log_std.clone().exp();
    let action = (mean + std.clone() * eps.clone()).tanh();
    let gauss = (eps.clone().square().mul_scalar(-0.5) - log_std).sub_scalar(HALF_LN_2PI);
    let squash = action.clone().square().neg().add_scalar(1.0 + SQUASH_EPS).log();
    let log_prob = (gauss - squash).sum_dim(2);
    TensorSquashed { action, log_prob, eps, std, in_range }
}

impl TensorSquashed {
    fn head_grad(&self, dq_da: T3, alpha: f32) -> T3 {
        let n = self.action.dims()[1] as f32;
        let a2 = self.action.clone().square();
        let one_minus = a2.clone().neg().add_scalar(1.0);
        let d_squash =
            (self.action.clone().mul_scalar(2.0) * one_minus.clone()) / a2.neg().add_scalar(1.0 + SQUASH_EPS);
        let du = (d_squash.mul_scalar(alpha) - dq_da * one_minus).div_scalar(n);
        let dlog_std = ((du.clone() * self.eps.clone() * self.std.clone()).sub_scalar(alpha / n))
            * self.in_range.clone();
        T3::cat(vec![du, dlog_std], 2)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::neural::MlpConfig;
    use crate::neural::backend;
    use rsa_core::{Learner, TransitionDims};

    fn batch(n: usize, seed: u64) -> TransitionBatch {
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

    /// Largest `|a - b| / (1e-3 + |b|)` over all parameters.
    fn worst(host: &[Vec<f32>], burn: &Mlp) -> f32 {
        host.iter()
            .zip(burn.params())
            .flat_map(|(h, t)| {
                let t = backend::to_vec(t);
                h.iter().zip(t).map(|(a, b)| (a - b).abs() / (1e-3 + b.abs())).collect::<Vec<_>>()
            })
            .fold(0.0, f32::max)
    }

    #[test]
    fn host_update_agrees_with_the_burn_reference() {
        for layer_norm in [false, true] {
            let net = MlpConfig::new(vec![32, 32]).with_layer_norm(layer_norm);
            let cfg = SacConfig { actor: net.clone(), critic: net, batch_size: 64, ..SacConfig::default() };
            let mut sac = cfg.init(3, 2, 2, 11).expect("sac");
            let mut reference = ReferenceSac::from_sac(&sac).expect("reference");
            for step in 0..10 {
                let b = batch(64, step);
                let stats = sac.update(&b).expect("host update");
                let (critic_loss, actor_loss) = reference.update(&b).expect("reference update");
                let (hc, ha) =
                    (stats.get("losses/critic").expect("c"), stats.get("losses/actor").expect("a"));
                assert!(
                    (hc - f64::from(critic_loss)).abs() <= 1e-4 * (1.0 + hc.abs()),
                    "step {step}: critic loss {hc} vs {critic_loss}"
                );
                assert!(
                    (ha - f64::from(actor_loss)).abs() <= 1e-4 * (1.0 + ha.abs()),
                    "step {step}: actor loss {ha} vs {actor_loss}"
                );
            }
            let [actor, critic, target] = sac.params();
            for (what, h, t) in [
                ("actor", actor, &reference.actor),
                ("critic", critic, &reference.critic),
                ("target", target, &reference.critic_target),
            ] {
                let w = worst(h, t);
                assert!(w < 1e-3, "layer_norm {layer_norm}: {what} parameters differ by {w} (relative)");
            }
            assert!((sac.alpha().ln() - reference.log_alpha).abs() < 1e-5);
        }
    }
}
