//! [`InverseKinematics`]: the joint configuration (within the ranges and couplings) whose fingertips
//! come closest to 15 given coordinates, by damped Gauss-Newton (Levenberg-Marquardt) on the 20
//! actuated angles.

use super::kinematics::{Frame, fingertips};
use super::{HAND_ACTUATORS, HAND_FINGERTIPS, HAND_JOINTS, HandModel};
use faer::linalg::solvers::Solve;
use faer::{Mat, Side};

/// Fingertip coordinates.
const TIPS: usize = 3 * HAND_FINGERTIPS;

/// The hand seen through its 20 actuated angles `x` (each actuator's own joint, in its range; the
/// coupled joints follow): every `x` is a configuration the motors can command.
#[derive(Debug, Clone)]
pub struct InverseKinematics<'a> {
    model: &'a HandModel,
    base: Frame,
    own: [usize; HAND_ACTUATORS],
    /// Lower bound of each actuated angle (the actuator's range within its joint's).
    pub lo: [f64; HAND_ACTUATORS],
    /// Upper bound of each actuated angle.
    pub hi: [f64; HAND_ACTUATORS],
}

/// The result of [`InverseKinematics::closest`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ClosestConfiguration {
    /// The 24 joint angles (couplings applied).
    pub q: [f64; HAND_JOINTS],
    /// L2 distance of its 15 fingertip coordinates to the goal, in metres.
    pub distance: f64,
}

impl<'a> InverseKinematics<'a> {
    /// The actuated angles of `model` with the fixed base at `base`.
    pub fn new(model: &'a HandModel, base: Frame) -> Self {
        let own: [usize; HAND_ACTUATORS] = std::array::from_fn(|k| model.actuators[k].joints[0].0);
        let range = |k: usize| (model.actuators[k].range, model.joints[own[k]].range);
        let lo = std::array::from_fn(|k| range(k).0[0].max(range(k).1[0]));
        let hi = std::array::from_fn(|k| range(k).0[1].min(range(k).1[1]));
        Self { model, base, own, lo, hi }
    }

    /// The 24 joint angles of actuated angles `x` (coupled joints following).
    pub fn q(&self, x: &[f64; HAND_ACTUATORS]) -> [f64; HAND_JOINTS] {
        let mut q = [0.0; HAND_JOINTS];
        for (&j, &v) in self.own.iter().zip(x) {
            q[j] = v;
        }
        self.model.couple(&mut q);
        q
    }

    /// The actuated angles of configuration `q` (24), clipped to their bounds.
    pub fn x_of(&self, q: &[f64]) -> [f64; HAND_ACTUATORS] {
        std::array::from_fn(|k| q[self.own[k]].clamp(self.lo[k], self.hi[k]))
    }

    /// The 15 fingertip coordinates of actuated angles `x`.
    pub fn tips(&self, x: &[f64; HAND_ACTUATORS]) -> [f64; TIPS] {
        fingertips(self.model, self.base, &self.q(x))
    }

    /// d tips / d x by forward differences (stepping inwards at an upper bound).
    ///
    /// # Shapes
    /// Returns 15 rows of 20.
    pub fn jacobian(&self, x: &[f64; HAND_ACTUATORS]) -> [[f64; HAND_ACTUATORS]; TIPS] {
        let t0 = self.tips(x);
        let mut jac = [[0.0; HAND_ACTUATORS]; TIPS];
        for k in 0..HAND_ACTUATORS {
            let h = if x[k] + 1e-6 <= self.hi[k] { 1e-6 } else { -1e-6 };
            let mut xh = *x;
            xh[k] += h;
            for (row, (a, b)) in jac.iter_mut().zip(self.tips(&xh).iter().zip(&t0)) {
                row[k] = (a - b) / h;
            }
        }
        jac
    }

    /// One Levenberg-Marquardt step on the residual `r` (tips - goal) with Jacobian `jac`, damping
    /// `lambda`: angles at a bound that the gradient pushes outwards stay fixed, the result is
    /// clipped to the bounds. `r` need not come from [`Self::tips`] (the env's tips work too).
    pub fn step(
        &self,
        x: &[f64; HAND_ACTUATORS],
        r: &[f64; TIPS],
        jac: &[[f64; HAND_ACTUATORS]; TIPS],
        lambda: f64,
    ) -> [f64; HAND_ACTUATORS] {
        let grad: [f64; HAND_ACTUATORS] = std::array::from_fn(|k| (0..TIPS).map(|i| jac[i][k] * r[i]).sum());
        let pinned = |k: usize| {
            (x[k] <= self.lo[k] + 1e-12 && grad[k] > 0.0) || (x[k] >= self.hi[k] - 1e-12 && grad[k] < 0.0)
        };
        let free: Vec<usize> = (0..HAND_ACTUATORS).filter(|&k| !pinned(k)).collect();
        // The normal equations (J^T J + lambda I) d = -J^T r on the free angles: symmetric positive
        // definite for lambda > 0, so a Cholesky solve.
        let n = free.len();
        let normal = Mat::<f64>::from_fn(n, n, |a, b| {
            (0..TIPS).map(|i| jac[i][free[a]] * jac[i][free[b]]).sum::<f64>()
        }) + Mat::<f64>::identity(n, n) * faer::Scale(lambda);
        let mut d = Mat::<f64>::from_fn(n, 1, |a, _| -grad[free[a]]);
        let mut out = *x;
        if let Ok(llt) = normal.llt(Side::Lower) {
            llt.solve_in_place(d.as_mut());
            for (a, &k) in free.iter().enumerate() {
                out[k] = (x[k] + d[(a, 0)]).clamp(self.lo[k], self.hi[k]);
            }
        }
        out
    }

    /// The configuration whose fingertips are closest to `goal` (15, L2): Levenberg-Marquardt from
    /// each of `starts` (24 joint angles each; at least one), the best kept.
    pub fn closest(&self, goal: &[f64], starts: &[[f64; HAND_JOINTS]]) -> ClosestConfiguration {
        assert!(goal.len() == TIPS && !starts.is_empty(), "hand ik: goal of 15 and at least one start");
        let sq = |t: &[f64; TIPS]| t.iter().zip(goal).map(|(a, b)| (a - b) * (a - b)).sum::<f64>();
        let mut best = (self.x_of(&starts[0]), f64::INFINITY);
        for s in starts {
            let mut x = self.x_of(s);
            let mut t = self.tips(&x);
            let (mut f, mut lambda) = (sq(&t), 1e-4);
            for _ in 0..300 {
                let r: [f64; TIPS] = std::array::from_fn(|i| t[i] - goal[i]);
                let xn = self.step(&x, &r, &self.jacobian(&x), lambda);
                let tn = self.tips(&xn);
                let fnew = sq(&tn);
                if fnew < f {
                    let gain = f - fnew;
                    (x, t, f, lambda) = (xn, tn, fnew, (lambda / 3.0).max(1e-12));
                    if gain < 1e-16 {
                        break;
                    }
                } else {
                    lambda *= 4.0;
                    if lambda > 1e4 {
                        break;
                    }
                }
            }
            if f < best.1 {
                best = (x, f);
            }
        }
        ClosestConfiguration { q: self.q(&best.0), distance: best.1.sqrt() }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::hand::{HandConfig, Quat, random_configuration};

    #[test]
    fn the_fingertips_of_a_random_configuration_are_found_again() {
        let m = HandModel::new(&HandConfig::default());
        let base = Frame { pos: [0.0; 3], rot: Quat::IDENTITY };
        let ik = InverseKinematics::new(&m, base);
        let mut rng = rsa_core::stream(5, "ik");
        for _ in 0..10 {
            let goal = fingertips(&m, base, &random_configuration(&m, &mut rng));
            let start = random_configuration(&m, &mut rng);
            let found = ik.closest(&goal, &[start, crate::hand::REACH_INITIAL_POSE.map(f64::from)]);
            assert!(found.distance < 1e-3, "missed a reachable goal by {} m", found.distance);
        }
    }
}
