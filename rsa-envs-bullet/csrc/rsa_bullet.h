/* rsa_bullet.h: the C ABI of the rsa Bullet shim (opaque handles, flat arrays, status ints).
 *
 * Every function catches all C++ exceptions and reports them as a status; nothing throws across
 * this boundary. `rsa_real` is the scalar type of the Bullet build linked (float, or double when
 * BT_USE_DOUBLE_PRECISION is defined); the shim must be compiled with the same defines as Bullet.
 */
#ifndef RSA_BULLET_H
#define RSA_BULLET_H

#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

#ifdef BT_USE_DOUBLE_PRECISION
typedef double rsa_real;
#else
typedef float rsa_real;
#endif

/** Status codes returned by every fallible call. */
enum rsa_status {
    RSA_OK = 0,
    /** Allocation failed (std::bad_alloc). */
    RSA_ERR_ALLOC = 1,
    /** A body id does not exist in this world. */
    RSA_ERR_BAD_BODY = 2,
    /** An argument was invalid (non-positive size, NaN, ...). */
    RSA_ERR_BAD_ARG = 3,
    /** The simulation produced a non-finite value. */
    RSA_ERR_NON_FINITE = 4,
    /** Some other C++ exception was caught. */
    RSA_ERR_EXCEPTION = 5
};

/** An opaque Bullet world (broadphase, dispatcher, solver, dynamics world and all its bodies). */
typedef struct rsa_world rsa_world;

/** Per-step parameters of a sliding point agent (see rsa_world_step_point). */
typedef struct rsa_point_params {
    /** Force in newtons per unit of action. */
    rsa_real force_scale;
    /** Linear drag coefficient c in 1/s: the force -c m v is added each substep. */
    rsa_real damping;
    /** Each horizontal velocity component is clipped to [-speed_bound, speed_bound] after every substep. */
    rsa_real speed_bound;
    /** Physics time step in seconds. */
    rsa_real dt;
    /** Physics steps per call (frame skip). */
    int32_t substeps;
} rsa_point_params;

/** Sphere-specific body options. */
typedef struct rsa_sphere_desc {
    /** Radius in metres. */
    rsa_real radius;
    /** Mass in kilograms (> 0). */
    rsa_real mass;
    /** Initial centre position (x, y, z). */
    rsa_real pos[3];
    /** Friction coefficient (the contact friction is the product of both bodies'). */
    rsa_real friction;
    /** Restitution. */
    rsa_real restitution;
    /** Non-zero: the sphere never rotates (it slides, never rolls). */
    int32_t no_rotation;
} rsa_sphere_desc;

/** Creates an empty world with gravity (gx, gy, gz). Returns NULL on failure. */
rsa_world *rsa_world_new(rsa_real gx, rsa_real gy, rsa_real gz);

/** Frees the world and everything in it. NULL is accepted. */
void rsa_world_free(rsa_world *world);

/**
 * Sets the contact breaking threshold (metres) of contacts created from now on: bodies closer than
 * this get a (speculative) contact. 0 restores Bullet's shape-relative default. Set it above the
 * largest distance a body moves in one physics step, or fast bodies sink into what they hit.
 */
int32_t rsa_world_set_contact_threshold(rsa_world *world, rsa_real threshold);

/**
 * Sets the number of solver iterations per physics step (Bullet's btContactSolverInfo
 * m_numIterations, default 10), for contacts, joint limits and motors alike. Must be in 1..=1000.
 */
int32_t rsa_world_set_solver_iterations(rsa_world *world, int32_t iterations);

/**
 * Adds a static axis-aligned box with half extents `half[3]` centred at `center[3]`.
 * Writes the new body id to `out_id`.
 */
int32_t rsa_world_add_static_box(rsa_world *world, const rsa_real *half, const rsa_real *center,
                                 rsa_real friction, rsa_real restitution, int32_t *out_id);

/** Adds a dynamic sphere; writes the new body id to `out_id`. */
int32_t rsa_world_add_sphere(rsa_world *world, const rsa_sphere_desc *desc, int32_t *out_id);

/** Number of bodies in the world. */
int32_t rsa_world_body_count(const rsa_world *world);

/**
 * Puts a body at `pos[3]` with linear velocity `lin_vel[3]`, zero rotation and angular velocity,
 * clears its forces and drops its cached contacts, so stepping afterwards does not depend on
 * the history before this call.
 */
int32_t rsa_body_set_state(rsa_world *world, int32_t id, const rsa_real *pos, const rsa_real *lin_vel);

/** Writes position (3) then linear velocity (3) of a body to `out[6]`. */
int32_t rsa_body_get_state(const rsa_world *world, int32_t id, rsa_real *out);

/** Applies a force `force[3]` at the centre of mass for the next physics step only. */
int32_t rsa_body_apply_central_force(rsa_world *world, int32_t id, const rsa_real *force);

/** Advances the world by `substeps` physics steps of `dt` seconds. */
int32_t rsa_world_step(rsa_world *world, rsa_real dt, int32_t substeps);

/**
 * One control step of a sliding point agent, in one call: for each of `params->substeps` physics
 * steps, applies the horizontal force (force_scale * action - damping * mass * v), steps the world
 * by dt and clips each horizontal velocity component to the speed bound. Writes position (3) and
 * linear velocity (3) after the last substep to `out[6]`. Returns RSA_ERR_NON_FINITE if the state
 * became non-finite.
 */
int32_t rsa_world_step_point(rsa_world *world, int32_t id, const rsa_real *action,
                             const rsa_point_params *params, rsa_real *out);

/**
 * The engine's own limit: runs `n_steps` control steps of the point agent entirely in C++ with
 * pseudo-random actions in [-1, 1]^2 (xorshift seeded by `seed`): the same substep physics as
 * rsa_world_step_point (force, world step, clip) without the FFI call, action checks or state copy.
 * Whenever the agent's height drops below `reset_below_z` (it fell into a pit) it is put back at
 * `reset_pos[3]` at rest, so the scene keeps the random walk's contacts instead of resting in a
 * pit. Writes the elapsed wall time in seconds to `out_seconds`.
 */
int32_t rsa_world_bench_bare(rsa_world *world, int32_t id, const rsa_point_params *params, int64_t n_steps,
                             uint64_t seed, const rsa_real *reset_pos, rsa_real reset_below_z,
                             double *out_seconds);

#ifdef __cplusplus
}
#endif

#endif /* RSA_BULLET_H */
