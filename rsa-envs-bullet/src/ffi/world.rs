//! [`World`]: the RAII owner of one Bullet dynamics world and all its bodies.

use super::BodyId;
use super::bindings as sys;
use crate::Error;
use std::ptr::NonNull;

/// The scalar type of the linked Bullet build (`f32`, or `f64` with the `float64` feature).
pub type Real = sys::rsa_real;

/// A shim status code other than success.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Status {
    /// The C++ side could not allocate.
    Alloc,
    /// A body id does not belong to this world.
    BadBody,
    /// An argument was rejected (non-positive size, non-finite value, ...).
    BadArg,
    /// The simulation produced a non-finite position or velocity.
    NonFinite,
    /// Some other C++ exception was caught at the boundary.
    Exception,
    /// A code this crate does not know (a shim/crate version mismatch).
    Unknown(i32),
}

impl std::fmt::Display for Status {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Status::Alloc => write!(f, "out of memory"),
            Status::BadBody => write!(f, "unknown body id"),
            Status::BadArg => write!(f, "invalid argument"),
            Status::NonFinite => write!(f, "non-finite simulation state"),
            Status::Exception => write!(f, "C++ exception"),
            Status::Unknown(c) => write!(f, "unknown status {c}"),
        }
    }
}

/// The one place where shim status codes become `Result`s.
pub(super) fn check(call: &'static str, code: i32) -> Result<(), Error> {
    let status = match code {
        c if c == sys::RSA_OK as i32 => return Ok(()),
        c if c == sys::RSA_ERR_ALLOC as i32 => Status::Alloc,
        c if c == sys::RSA_ERR_BAD_BODY as i32 => Status::BadBody,
        c if c == sys::RSA_ERR_BAD_ARG as i32 => Status::BadArg,
        c if c == sys::RSA_ERR_NON_FINITE as i32 => Status::NonFinite,
        c if c == sys::RSA_ERR_EXCEPTION as i32 => Status::Exception,
        c => Status::Unknown(c),
    };
    Err(Error::Bullet { call, status })
}

/// Position and linear velocity of a body.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct BodyState {
    /// Centre of mass (x, y, z) in metres.
    pub pos: [Real; 3],
    /// Linear velocity (x, y, z) in m/s.
    pub vel: [Real; 3],
}

/// Narrows a Bullet scalar to `f32` (a no-op on the single-precision build).
#[allow(clippy::unnecessary_cast)] // `Real` is `f32` or `f64` depending on the build
pub fn real_to_f32(v: Real) -> f32 {
    v as f32
}

impl BodyState {
    /// Position as `f32`.
    pub fn pos_f32(&self) -> [f32; 3] {
        self.pos.map(real_to_f32)
    }

    /// Velocity as `f32`.
    pub fn vel_f32(&self) -> [f32; 3] {
        self.vel.map(real_to_f32)
    }

    fn from_flat(flat: &[Real; 6]) -> Self {
        Self { pos: [flat[0], flat[1], flat[2]], vel: [flat[3], flat[4], flat[5]] }
    }
}

/// A dynamic sphere to add with [`World::add_sphere`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SphereDesc {
    /// Radius in metres (> 0).
    pub radius: Real,
    /// Mass in kilograms (> 0).
    pub mass: Real,
    /// Initial centre.
    pub pos: [Real; 3],
    /// Friction coefficient (contacts use the product of both bodies' coefficients).
    pub friction: Real,
    /// Restitution (0 = no bounce).
    pub restitution: Real,
    /// The sphere never rotates: it slides instead of rolling.
    pub no_rotation: bool,
}

/// Per-control-step physics of a sliding point agent ([`World::step_point`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PointParams {
    /// Newtons per unit of action.
    pub force_scale: Real,
    /// Linear drag `c` in 1/s: the force `-c m v` is added every physics step.
    pub damping: Real,
    /// Each horizontal velocity component is clipped to `[-speed_bound, speed_bound]` after every physics step.
    pub speed_bound: Real,
    /// Physics time step in seconds.
    pub dt: Real,
    /// Physics steps per control step (frame skip).
    pub substeps: i32,
}

impl PointParams {
    fn raw(&self) -> sys::rsa_point_params {
        sys::rsa_point_params {
            force_scale: self.force_scale,
            damping: self.damping,
            speed_bound: self.speed_bound,
            dt: self.dt,
            substeps: self.substeps,
        }
    }
}

/// One Bullet dynamics world (collision configuration, dispatcher, broadphase, solver, bodies),
/// freed with everything in it on drop. One per env instance.
#[derive(Debug)]
pub struct World {
    raw: NonNull<sys::rsa_world>,
}

// SAFETY: a `World` exclusively owns its C++ objects: every `rsa_world` has its own collision
// configuration, dispatcher, broadphase, solver, shapes and bodies, and no pointer to them escapes
// this type, so moving it to another thread moves all of it, and no two worlds share an object.
// Bullet's process-wide state on the shim's paths is (a) settings and callbacks (contact callbacks,
// profiler hooks, `gDisableDeactivation`, ...), which are only read, never set by the shim, and (b)
// statistics counters such as `gNumSplitImpulseRecoveries`, plain ints that the solver increments
// and nothing reads: worlds stepping on two threads race on those counters only, which cannot
// change any world's state. A multibody world adds its multibodies, link colliders and
// constraints, all owned by the same `rsa_world` (Bullet's Featherstone globals such as
// `gJointFeedbackInWorldSpace` are settings the shim never sets). `World` is not `Sync`: mutation goes through `&mut self`, and `&self`
// methods only read body state.
unsafe impl Send for World {}

impl World {
    /// The raw world pointer, for the shim calls of this module's siblings. Valid while `self`
    /// lives; mutation through it needs `&mut self`.
    pub(super) fn raw(&self) -> *mut sys::rsa_world {
        self.raw.as_ptr()
    }

    /// An empty rigid-body world with gravity `g` (m/s^2) (static boxes, spheres, boxes; no
    /// multibodies: see [`World::new_multibody`]).
    pub fn new(gravity: [Real; 3]) -> Result<Self, Error> {
        // SAFETY: `rsa_world_new` takes plain scalars and returns an owned pointer or NULL; it
        // never throws (the shim catches everything).
        let ptr = unsafe { sys::rsa_world_new(gravity[0], gravity[1], gravity[2]) };
        match NonNull::new(ptr) {
            Some(raw) => Ok(Self { raw }),
            None => Err(Error::Bullet { call: "rsa_world_new", status: Status::Alloc }),
        }
    }

    /// An empty multibody world with gravity `g` (m/s^2): it hosts Featherstone multibodies
    /// ([`World::add_multibody`]) beside static boxes and free rigid bodies. [`World::new`] makes
    /// a rigid-only world, about 25% cheaper per step on rigid scenes.
    pub fn new_multibody(gravity: [Real; 3]) -> Result<Self, Error> {
        // SAFETY: as in `new`: plain scalars in, an owned pointer or NULL out, nothing thrown.
        let ptr = unsafe { sys::rsa_world_new_multibody(gravity[0], gravity[1], gravity[2]) };
        match NonNull::new(ptr) {
            Some(raw) => Ok(Self { raw }),
            None => Err(Error::Bullet { call: "rsa_world_new_multibody", status: Status::Alloc }),
        }
    }

    /// True for a world made by [`World::new_multibody`].
    pub fn is_multibody(&self) -> bool {
        // SAFETY: live world; the call only reads a pointer of it.
        unsafe { sys::rsa_world_is_multibody(self.raw.as_ptr()) != 0 }
    }

    /// Constraint solver iterations per physics step (1..=1000; Bullet's default 10) and
    /// friction directions per contact point (1 = along the sliding velocity only, 2 = two
    /// orthogonal directions: the multibody world's default).
    pub fn set_solver(&mut self, iterations: u32, friction_directions: u32) -> Result<(), Error> {
        let it = i32::try_from(iterations).unwrap_or(i32::MAX);
        let fd = i32::try_from(friction_directions).unwrap_or(i32::MAX);
        // SAFETY: live, exclusively borrowed world; scalars only.
        let code = unsafe { sys::rsa_world_set_solver(self.raw.as_ptr(), it, fd) };
        check("rsa_world_set_solver", code)
    }

    /// Contacts created from now on are kept (speculatively) while bodies are closer than
    /// `threshold` metres; keep it above the largest motion per physics step. 0 = Bullet's default.
    pub fn set_contact_threshold(&mut self, threshold: Real) -> Result<(), Error> {
        // SAFETY: live, exclusively borrowed world; scalar argument.
        let code = unsafe { sys::rsa_world_set_contact_threshold(self.raw.as_ptr(), threshold) };
        check("rsa_world_set_contact_threshold", code)
    }

    /// Solver iterations per physics step (Bullet's default 10) for contacts, limits and motors;
    /// `iterations` must be in 1..=1000.
    pub fn set_solver_iterations(&mut self, iterations: u32) -> Result<(), Error> {
        let n = i32::try_from(iterations).unwrap_or(i32::MAX);
        // SAFETY: live, exclusively borrowed world; scalar argument.
        let code = unsafe { sys::rsa_world_set_solver_iterations(self.raw.as_ptr(), n) };
        check("rsa_world_set_solver_iterations", code)
    }

    /// Adds a static axis-aligned box of half extents `half` centred at `center`.
    pub fn add_static_box(
        &mut self,
        half: [Real; 3],
        center: [Real; 3],
        friction: Real,
        restitution: Real,
    ) -> Result<BodyId, Error> {
        let mut id = -1;
        // SAFETY: `self.raw` is a live world we own exclusively (`&mut self`); `half` and `center`
        // point to 3 readable reals and `id` to a writable int for the duration of the call.
        let code = unsafe {
            sys::rsa_world_add_static_box(
                self.raw.as_ptr(),
                half.as_ptr(),
                center.as_ptr(),
                friction,
                restitution,
                &mut id,
            )
        };
        check("rsa_world_add_static_box", code)?;
        Ok(BodyId(id))
    }

    /// Adds a dynamic sphere.
    pub fn add_sphere(&mut self, desc: &SphereDesc) -> Result<BodyId, Error> {
        let raw_desc = sys::rsa_sphere_desc {
            radius: desc.radius,
            mass: desc.mass,
            pos: desc.pos,
            friction: desc.friction,
            restitution: desc.restitution,
            no_rotation: i32::from(desc.no_rotation),
        };
        let mut id = -1;
        // SAFETY: live, exclusively borrowed world; `raw_desc` and `id` are valid for the call.
        let code = unsafe { sys::rsa_world_add_sphere(self.raw.as_ptr(), &raw_desc, &mut id) };
        check("rsa_world_add_sphere", code)?;
        Ok(BodyId(id))
    }

    /// Number of bodies (static and dynamic).
    pub fn body_count(&self) -> usize {
        // SAFETY: live world; the call only reads the body vector's length.
        let n = unsafe { sys::rsa_world_body_count(self.raw.as_ptr()) };
        usize::try_from(n).unwrap_or(0)
    }

    /// Teleports a body: position, linear velocity, zero rotation, forces and cached contacts cleared.
    pub fn set_body_state(&mut self, id: BodyId, state: &BodyState) -> Result<(), Error> {
        // SAFETY: live, exclusively borrowed world; both arrays hold 3 reals.
        let code = unsafe {
            sys::rsa_body_set_state(self.raw.as_ptr(), id.0, state.pos.as_ptr(), state.vel.as_ptr())
        };
        check("rsa_body_set_state", code)
    }

    /// Position and linear velocity of a body.
    pub fn body_state(&self, id: BodyId) -> Result<BodyState, Error> {
        let mut flat: [Real; 6] = [0.0; 6];
        // SAFETY: live world (read only); `flat` has room for the 6 reals written.
        let code = unsafe { sys::rsa_body_get_state(self.raw.as_ptr(), id.0, flat.as_mut_ptr()) };
        check("rsa_body_get_state", code)?;
        Ok(BodyState::from_flat(&flat))
    }

    /// Applies a force at the centre of mass for the next physics step only.
    pub fn apply_central_force(&mut self, id: BodyId, force: [Real; 3]) -> Result<(), Error> {
        // SAFETY: live, exclusively borrowed world; `force` holds 3 reals.
        let code = unsafe { sys::rsa_body_apply_central_force(self.raw.as_ptr(), id.0, force.as_ptr()) };
        check("rsa_body_apply_central_force", code)
    }

    /// Advances the world by `substeps` fixed physics steps of `dt` seconds.
    pub fn step(&mut self, dt: Real, substeps: i32) -> Result<(), Error> {
        // SAFETY: live, exclusively borrowed world; scalars only.
        let code = unsafe { sys::rsa_world_step(self.raw.as_ptr(), dt, substeps) };
        check("rsa_world_step", code)
    }

    /// One control step of a sliding point agent in a single FFI call (force, physics steps, speed
    /// clip); writes the agent's state after the step into `out`. A non-finite result is
    /// [`Status::NonFinite`] (with `out` holding the bad values).
    pub fn step_point(
        &mut self,
        id: BodyId,
        action: [Real; 2],
        params: &PointParams,
        out: &mut BodyState,
    ) -> Result<(), Error> {
        let raw_params = params.raw();
        let mut flat: [Real; 6] = [0.0; 6];
        // SAFETY: live, exclusively borrowed world; `action` holds 2 reals, `raw_params` is a valid
        // struct, `flat` has room for 6 reals; all live for the call.
        let code = unsafe {
            sys::rsa_world_step_point(
                self.raw.as_ptr(),
                id.0,
                action.as_ptr(),
                &raw_params,
                flat.as_mut_ptr(),
            )
        };
        *out = BodyState::from_flat(&flat);
        check("rsa_world_step_point", code)
    }

    /// The engine's own limit: `n_steps` control steps of [`World::step_point`]'s physics looped in
    /// C++ with pseudo-random actions, the body put back at `reset_pos` (at rest) whenever its
    /// height drops below `reset_below_z`; returns the elapsed seconds.
    pub fn bench_bare(
        &mut self,
        id: BodyId,
        params: &PointParams,
        n_steps: u64,
        seed: u64,
        reset_pos: [Real; 3],
        reset_below_z: Real,
    ) -> Result<f64, Error> {
        let raw_params = params.raw();
        let n = i64::try_from(n_steps).unwrap_or(i64::MAX);
        let mut secs = 0.0f64;
        // SAFETY: live, exclusively borrowed world; `raw_params`, the 3 reals of `reset_pos` and
        // `secs` are valid for the call.
        let code = unsafe {
            sys::rsa_world_bench_bare(
                self.raw.as_ptr(),
                id.0,
                &raw_params,
                n,
                seed,
                reset_pos.as_ptr(),
                reset_below_z,
                &mut secs,
            )
        };
        check("rsa_world_bench_bare", code)?;
        Ok(secs)
    }
}

impl Drop for World {
    fn drop(&mut self) {
        // SAFETY: `self.raw` came from `rsa_world_new`, is owned by this value only and is freed
        // exactly once, here; no body id or pointer into it outlives `self`.
        unsafe { sys::rsa_world_free(self.raw.as_ptr()) }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_abs_diff_eq;

    fn floor_world() -> (World, BodyId) {
        let mut w = World::new([0.0, 0.0, -9.81]).expect("world");
        w.add_static_box([5.0, 5.0, 0.5], [0.0, 0.0, -0.5], 0.5, 0.0).expect("floor");
        let s = w
            .add_sphere(&SphereDesc {
                radius: 0.1,
                mass: 1.0,
                pos: [0.0, 0.0, 1.0],
                friction: 0.0,
                restitution: 0.0,
                no_rotation: true,
            })
            .expect("sphere");
        (w, s)
    }

    #[test]
    fn sphere_falls_and_rests_on_the_floor() {
        let (mut w, s) = floor_world();
        assert_eq!(w.body_count(), 2);
        w.step(0.01, 200).expect("step");
        let st = w.body_state(s).expect("state");
        assert_abs_diff_eq!(st.pos[2], 0.1, epsilon = 0.01); // rests at z = radius
        assert_abs_diff_eq!(st.vel[2], 0.0, epsilon = 0.05);
    }

    #[test]
    fn foreign_ids_and_bad_args_are_errors_not_crashes() {
        let (mut w, _) = floor_world();
        let bad = BodyId(99);
        assert!(matches!(w.body_state(bad), Err(Error::Bullet { status: Status::BadBody, .. })));
        assert!(matches!(
            w.add_static_box([-1.0, 1.0, 1.0], [0.0; 3], 0.5, 0.0),
            Err(Error::Bullet { status: Status::BadArg, .. })
        ));
        assert!(matches!(
            w.apply_central_force(BodyId(1), [Real::NAN, 0.0, 0.0]),
            Err(Error::Bullet { status: Status::BadArg, .. })
        ));
        assert!(matches!(w.step(-1.0, 1), Err(Error::Bullet { status: Status::BadArg, .. })));
    }

    #[test]
    fn worlds_are_send_and_independent() {
        fn assert_send<T: Send>() {}
        assert_send::<World>();
        let handles: Vec<_> = (0..2)
            .map(|_| {
                std::thread::spawn(|| {
                    let (mut w, s) = floor_world();
                    w.step(0.01, 100).expect("step");
                    w.body_state(s).expect("state")
                })
            })
            .collect();
        let states: Vec<_> = handles.into_iter().map(|h| h.join().expect("thread")).collect();
        assert_eq!(states[0], states[1]);
    }
}
