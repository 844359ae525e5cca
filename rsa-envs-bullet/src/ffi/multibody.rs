//! The multibody calls of [`World`]: add, command, step, read and set state, query points and contacts.

use super::bindings as sys;
use super::world::check;
use super::{BodyId, Link, MediumDrag, MultiBodyDesc, MultiBodyId, MultiBodyState, Real, World};
use crate::Error;

impl World {
    /// Adds a Featherstone multibody (validated first: errors name the bad item). Joints start at
    /// q = 0, or at the nearest limit when 0 is outside their limits; PD targets start there too.
    pub fn add_multibody(&mut self, desc: &MultiBodyDesc) -> Result<MultiBodyId, Error> {
        if !self.is_multibody() {
            return Err(Error::MultiBody {
                item: "world".into(),
                detail: "a rigid-only world (World::new) cannot host multibodies; make it with World::new_multibody"
                    .into(),
            });
        }
        desc.validate()?;
        let (mut links, mut shapes) = (Vec::new(), Vec::new());
        let raw_desc = desc.flatten(&mut links, &mut shapes);
        let mut id = -1;
        // SAFETY: live, exclusively borrowed world; `raw_desc` points into `links` and `shapes`,
        // which live (unmoved) until the end of this function, with the counts it states; `id` is
        // a writable int. The shim copies what it keeps.
        let code = unsafe { sys::rsa_world_add_multibody(self.raw(), &raw_desc, &mut id) };
        check("rsa_world_add_multibody", code)?;
        Ok(MultiBodyId(id))
    }

    /// Fills the axis-aligned box `[lo, hi]` with a viscous medium (a tar pit): at every physics
    /// step of [`World::step_multibody`] each body part of the stepped multibody whose centre of
    /// mass is inside feels the drag force
    /// `-drag.linear x mass x v` and torque `-drag.angular x I x omega` (1/s, explicit: keep both
    /// below `1 / dt`), and the joint that moves a submerged link the torque `-drag.joint x qdot`
    /// (N m s/rad; implicit for joints with armature, so stable at any value). Where media
    /// overlap, the first added acts.
    pub fn add_medium(&mut self, lo: [Real; 3], hi: [Real; 3], drag: MediumDrag) -> Result<(), Error> {
        let MediumDrag { linear, angular, joint } = drag;
        let ok = lo.iter().chain(&hi).all(|v| v.is_finite())
            && lo.iter().zip(&hi).all(|(l, h)| l <= h)
            && [linear, angular, joint].iter().all(|c| c.is_finite() && *c >= 0.0);
        if !self.is_multibody() || !ok {
            return Err(Error::MultiBody {
                item: "medium".into(),
                detail: format!(
                    "needs a multibody world, a box lo <= hi of finite values and drags >= 0 \
                     (got lo {lo:?}, hi {hi:?}, {drag:?})"
                ),
            });
        }
        // SAFETY: live, exclusively borrowed world; `lo` and `hi` hold 3 readable reals each for
        // the call; the shim copies them.
        let code = unsafe {
            sys::rsa_world_add_medium(self.raw(), lo.as_ptr(), hi.as_ptr(), linear, angular, joint)
        };
        check("rsa_world_add_medium", code)
    }

    /// Number of joint coordinates of a multibody.
    pub fn multibody_dof(&self, mb: MultiBodyId) -> Result<usize, Error> {
        // SAFETY: live world; the call only reads.
        let n = unsafe { sys::rsa_multibody_dof(self.raw(), mb.0) };
        usize::try_from(n)
            .map_err(|_| Error::Bullet { call: "rsa_multibody_dof", status: super::Status::BadBody })
    }

    /// Stores one command per joint coordinate: a torque (N m) for torque joints, a position
    /// target (rad) for PD joints, ignored for passive joints. Commands persist and are applied
    /// at every physics step until changed.
    pub fn set_joint_commands(&mut self, mb: MultiBodyId, cmd: &[Real]) -> Result<(), Error> {
        let n = i32::try_from(cmd.len()).unwrap_or(i32::MAX);
        // SAFETY: live, exclusively borrowed world; `cmd` holds `n` readable reals.
        let code = unsafe { sys::rsa_multibody_set_commands(self.raw(), mb.0, cmd.as_ptr(), n) };
        check("rsa_multibody_set_commands", code)
    }

    /// Joint torques (N m) for torque-actuated joints; see [`World::set_joint_commands`].
    pub fn set_joint_torques(&mut self, mb: MultiBodyId, torques: &[Real]) -> Result<(), Error> {
        self.set_joint_commands(mb, torques)
    }

    /// Joint position targets (rad) for PD-actuated joints; see [`World::set_joint_commands`].
    pub fn set_joint_targets(&mut self, mb: MultiBodyId, targets: &[Real]) -> Result<(), Error> {
        self.set_joint_commands(mb, targets)
    }

    /// Reads the full state into `out` (whose dof must match).
    pub fn multibody_state(&self, mb: MultiBodyId, out: &mut MultiBodyState) -> Result<(), Error> {
        let buf = out.as_mut_slice();
        let n = i32::try_from(buf.len()).unwrap_or(i32::MAX);
        // SAFETY: live world (read only); `buf` has room for `n` reals.
        let code = unsafe { sys::rsa_multibody_get_state(self.raw(), mb.0, buf.as_mut_ptr(), n) };
        check("rsa_multibody_get_state", code)
    }

    /// Sets the full state (for resets); forces and the multibody's cached contacts are cleared.
    /// The quaternion is used as given.
    pub fn set_multibody_state(&mut self, mb: MultiBodyId, state: &MultiBodyState) -> Result<(), Error> {
        let buf = state.as_slice();
        let n = i32::try_from(buf.len()).unwrap_or(i32::MAX);
        // SAFETY: live, exclusively borrowed world; `buf` holds `n` readable reals.
        let code = unsafe { sys::rsa_multibody_set_state(self.raw(), mb.0, buf.as_ptr(), n) };
        check("rsa_multibody_set_state", code)
    }

    /// World position of the point `local` fixed in the frame of `link` (a fingertip, a foot).
    pub fn link_point(&self, mb: MultiBodyId, link: Link, local: [Real; 3]) -> Result<[Real; 3], Error> {
        let mut out: [Real; 3] = [0.0; 3];
        // SAFETY: live world (read only); `local` holds 3 reals, `out` has room for 3.
        let code = unsafe {
            sys::rsa_multibody_link_point(self.raw(), mb.0, link.raw(), local.as_ptr(), out.as_mut_ptr())
        };
        check("rsa_multibody_link_point", code)?;
        Ok(out)
    }

    /// Lowest z of the bounding boxes of all the multibody's collision shapes.
    pub fn multibody_lowest_z(&self, mb: MultiBodyId) -> Result<Real, Error> {
        let mut z: Real = 0.0;
        // SAFETY: live world (read only); `z` is writable.
        let code = unsafe { sys::rsa_multibody_lowest_z(self.raw(), mb.0, &mut z) };
        check("rsa_multibody_lowest_z", code)?;
        Ok(z)
    }

    /// True if `link` of the multibody had a contact point with rigid body `body` at distance
    /// `<= max_distance` (negative = penetrating) after the last physics step.
    pub fn touching(
        &self,
        mb: MultiBodyId,
        link: Link,
        body: BodyId,
        max_distance: Real,
    ) -> Result<bool, Error> {
        let mut out = 0;
        // SAFETY: live world (read only); `out` is writable.
        let code = unsafe {
            sys::rsa_multibody_touching(self.raw(), mb.0, link.raw(), body.0, max_distance, &mut out)
        };
        check("rsa_multibody_touching", code)?;
        Ok(out != 0)
    }

    /// One control step in one FFI call: stores `cmd` (one per joint coordinate; `None` keeps
    /// the stored commands), runs `substeps` physics steps of `dt` and writes the state to `out`.
    /// No allocation. A non-finite result is [`Status::NonFinite`](super::Status::NonFinite),
    /// with `out` holding the bad values.
    pub fn step_multibody(
        &mut self,
        mb: MultiBodyId,
        cmd: Option<&[Real]>,
        dt: Real,
        substeps: i32,
        out: &mut MultiBodyState,
    ) -> Result<(), Error> {
        let (ptr, n_cmd) = match cmd {
            Some(c) => (c.as_ptr(), i32::try_from(c.len()).unwrap_or(i32::MAX)),
            None => (std::ptr::null(), 0),
        };
        let buf = out.as_mut_slice();
        let n_out = i32::try_from(buf.len()).unwrap_or(i32::MAX);
        // SAFETY: live, exclusively borrowed world; `ptr` is NULL or points to `n_cmd` reals;
        // `buf` has room for `n_out` reals; all live for the call.
        let code = unsafe {
            sys::rsa_multibody_step(self.raw(), mb.0, ptr, n_cmd, dt, substeps, buf.as_mut_ptr(), n_out)
        };
        check("rsa_multibody_step", code)
    }

    /// The engine's own limit: `n_steps` control steps of [`World::step_multibody`]'s physics in
    /// C++ with pseudo-random commands (torque joints: uniform in their bound; PD joints: a target
    /// uniform in their limits); returns the elapsed seconds. The stored commands are overwritten.
    pub fn bench_multibody_bare(
        &mut self,
        mb: MultiBodyId,
        dt: Real,
        substeps: i32,
        n_steps: u64,
        seed: u64,
    ) -> Result<f64, Error> {
        let n = i64::try_from(n_steps).unwrap_or(i64::MAX);
        let mut secs = 0.0f64;
        // SAFETY: live, exclusively borrowed world; `secs` is writable.
        let code =
            unsafe { sys::rsa_multibody_bench_bare(self.raw(), mb.0, dt, substeps, n, seed, &mut secs) };
        check("rsa_multibody_bench_bare", code)?;
        Ok(secs)
    }
}
