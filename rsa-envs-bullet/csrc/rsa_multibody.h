/* rsa_multibody.h: the C ABI of the shim's multibody layer (Featherstone btMultiBody in an rsa_world).
 *
 * A multibody is described by flat structs: a base (fixed or floating) and links, each link with
 * a parent index, a joint (revolute or fixed), mass and inertia (given, or computed from the
 * shapes and a density), a list of collision shapes (sphere, capsule, box; each with a local
 * pose), joint limits and an actuation mode (none, clamped torque, position PD motor).
 *
 * Frames: every body frame (base and links) has its origin at the body's centre of mass; shapes
 * are placed relative to it. A link's frame at q = 0 is its parent's frame rotated by
 * `frame_rot` and moved to the joint pivot plus `joint_to_com`. Quaternions are (x, y, z, w).
 *
 * State buffer of a multibody with n joints (13 + 2n reals):
 *   base position (3), base orientation quaternion (4, x y z w), joint positions q (n),
 *   base linear velocity (3, world), base angular velocity (3, world), joint velocities qdot (n).
 * Fixed joints have no coordinate: `n` counts revolute joints only, in link order.
 *
 * Every function catches all C++ exceptions and reports them as a status (enum rsa_status).
 */
#ifndef RSA_MULTIBODY_H
#define RSA_MULTIBODY_H

#include "rsa_bullet.h"

#ifdef __cplusplus
extern "C" {
#endif

/** Collision shape kinds (rsa_shape_desc.kind). */
enum rsa_shape_kind {
    /** A sphere of radius size[0]. */
    RSA_SHAPE_SPHERE = 0,
    /** A capsule of radius size[0] whose cylinder part (between the cap centres) is size[1] long, along local axis `axis`. */
    RSA_SHAPE_CAPSULE = 1,
    /** A box of half extents size[0..3]. */
    RSA_SHAPE_BOX = 2
};

/** Joint kinds (rsa_link_desc.joint). */
enum rsa_joint_kind {
    /** A hinge about `axis` (one coordinate). */
    RSA_JOINT_REVOLUTE = 0,
    /** Rigidly attached to the parent (no coordinate). */
    RSA_JOINT_FIXED = 1
};

/** Actuation of a revolute joint (rsa_link_desc.actuation). */
enum rsa_actuation {
    /** Passive joint. */
    RSA_ACT_NONE = 0,
    /** The command is a torque in N m, clamped to [-max_effort, max_effort]. */
    RSA_ACT_TORQUE = 1,
    /** The command is a position target (rad) of a joint motor row with Bullet's motor law
     *  (velocity target kp (target - q) / dt + (1 - kd) qdot) with gains kp, kd and
     *  at most max_effort N m (max impulse max_effort x dt per physics step). */
    RSA_ACT_POSITION = 2,
    /** The command is a position target (rad) of an explicit PD torque recomputed at every physics
     *  step: kp (target - q) - kd qdot (kp in N m/rad, kd in N m s/rad), clamped to
     *  [-max_effort, max_effort] (MuJoCo's position actuator with joint damping; no constraint row).
     *  With has_limits the range is soft: no limit constraint is made, and beyond the range the
     *  unclamped torque -limit_stiffness (q - bound) - limit_damping qdot is added. */
    RSA_ACT_PD = 3
};

/** One collision shape of a body, placed in the body's frame. */
typedef struct rsa_shape_desc {
    /** enum rsa_shape_kind. */
    int32_t kind;
    /** Capsules only: the local axis (0 = x, 1 = y, 2 = z) the capsule runs along. */
    int32_t axis;
    /** Sizes, see enum rsa_shape_kind. */
    rsa_real size[3];
    /** Centre of the shape in the body frame. */
    rsa_real pos[3];
    /** Orientation of the shape in the body frame (x, y, z, w). */
    rsa_real rot[4];
} rsa_shape_desc;

/** Mass properties and contact material shared by the base and links. */
typedef struct rsa_mass_desc {
    /** Mass in kg; <= 0 means density x the shapes' volume. */
    rsa_real mass;
    /** Density in kg/m^3 used when mass <= 0. */
    rsa_real density;
    /** Diagonal inertia in the body frame; all zero means computed from the shapes (the tensor of
     *  the shapes about the frame origin, off-diagonal terms dropped: align the frame with the
     *  body's principal axes). */
    rsa_real inertia[3];
    /** Contact friction coefficient (the contact uses the product with the other body's). */
    rsa_real friction;
    /** First shape of this body in the shape array. */
    int32_t shape_begin;
    /** Number of shapes (0 = no collision). */
    int32_t shape_count;
} rsa_mass_desc;

/** One link of a multibody. Links must be listed after their parent. */
typedef struct rsa_link_desc {
    /** Index of the parent link, -1 for the base. */
    int32_t parent;
    /** enum rsa_joint_kind. */
    int32_t joint;
    /** Mass, inertia, material and shapes of the link. */
    rsa_mass_desc body;
    /** Orientation of the link frame relative to the parent frame at q = 0 (x, y, z, w). */
    rsa_real frame_rot[4];
    /** Revolute joints: the hinge axis in the PARENT frame (normalised by the shim). */
    rsa_real axis[3];
    /** Vector from the parent's centre of mass to the joint pivot, in the parent frame. */
    rsa_real parent_to_joint[3];
    /** Vector from the joint pivot to this link's centre of mass, in this link's frame. */
    rsa_real joint_to_com[3];
    /** Non-zero: the joint angle is held in [lower, upper] (rad) by speculative limit rows (or, for
     *  rotor joints, by the rotor). */
    int32_t has_limits;
    /** Lower joint limit in rad. */
    rsa_real lower;
    /** Upper joint limit in rad. */
    rsa_real upper;
    /** enum rsa_actuation. */
    int32_t actuation;
    /** Torque bound in N m (torque clamp, or the PD motor's maximum torque). */
    rsa_real max_effort;
    /** PD motor position gain (Bullet's constraint ERP-style gain, in [0, 1] is typical). */
    rsa_real kp;
    /** PD motor velocity gain (Bullet's constraint gain, 1 = track the velocity target fully). */
    rsa_real kd;
    /** Viscous joint damping in N m s/rad: the torque -damping x qdot is added every physics step. */
    rsa_real damping;
    /** Rotor inertia in kg m^2 (MuJoCo's `armature`; 0 = none). Torque and passive joints: a
     *  joint-space rotor obeying A w' = torque - damping w - (torque passed to the link), which a
     *  velocity motor (at most max_effort N m, at least 1) makes the joint follow (limits held by
     *  the rotor). RSA_ACT_PD and RSA_ACT_POSITION joints: added to the link's inertia about the
     *  joint axis (no rows; the explicit PD needs it on light links). */
    rsa_real armature;
    /** RSA_ACT_PD with has_limits: stiffness of the soft limits in N m/rad. */
    rsa_real limit_stiffness;
    /** RSA_ACT_PD with has_limits: damping of the soft limits in N m s/rad. */
    rsa_real limit_damping;
} rsa_link_desc;

/** A whole multibody. */
typedef struct rsa_multibody_desc {
    /** Non-zero: the base is welded to the world. */
    int32_t fixed_base;
    /** Base mass, inertia, material and shapes. */
    rsa_mass_desc base;
    /** Initial base position (world). */
    rsa_real base_pos[3];
    /** Initial base orientation (world, x y z w). */
    rsa_real base_rot[4];
    /** Non-zero: non-adjacent links of this multibody collide with each other (adjacent never do).
     *  Zero: its colliders are kept out of each other's broadphase pairs (a filter group of their
     *  own), so they also never collide with another multibody made without self-collision. */
    int32_t self_collision;
    /** Linear damping of the multibody (Bullet's default is 0.04; 0 = none). */
    rsa_real linear_damping;
    /** Angular damping of the multibody (Bullet's default is 0.04; 0 = none). */
    rsa_real angular_damping;
    /** Links (n_links entries). */
    const rsa_link_desc *links;
    /** Number of links. */
    int32_t n_links;
    /** All shapes of base and links (indexed by rsa_mass_desc.shape_begin). */
    const rsa_shape_desc *shapes;
    /** Number of shapes. */
    int32_t n_shapes;
} rsa_multibody_desc;

/** A free rigid box (e.g. an object to manipulate). */
typedef struct rsa_box_desc {
    /** Half extents. */
    rsa_real half[3];
    /** Mass in kg (> 0). */
    rsa_real mass;
    /** Initial centre. */
    rsa_real pos[3];
    /** Initial orientation (x, y, z, w). */
    rsa_real rot[4];
    /** Friction coefficient. */
    rsa_real friction;
    /** Restitution. */
    rsa_real restitution;
    /** Contact stiffness in N/m of this box's contacts (> 0 with contact_damping > 0: a soft
     *  contact, Bullet's setContactStiffnessAndDamping; 0 and 0: Bullet's rigid contact). */
    rsa_real contact_stiffness;
    /** Contact damping in N s/m (see contact_stiffness). */
    rsa_real contact_damping;
} rsa_box_desc;

/** Creates an empty multibody world (btMultiBodyDynamicsWorld with btMultiBodyConstraintSolver)
 *  with gravity (gx, gy, gz): it hosts multibodies, static boxes and free rigid bodies. Free it
 *  with rsa_world_free. Returns NULL on failure. (rsa_world_new makes a rigid-only world, which
 *  steps rigid scenes about 25% faster and rejects multibodies.) */
rsa_world *rsa_world_new_multibody(rsa_real gx, rsa_real gy, rsa_real gz);

/** 1 if the world was made by rsa_world_new_multibody, else 0. */
int32_t rsa_world_is_multibody(const rsa_world *world);

/** Sets the constraint solver's iterations per physics step (1..=1000; Bullet's default 10) and
 *  the friction directions per contact point (1 = along the sliding velocity only, Bullet's
 *  rigid-world default; 2 = two orthogonal directions, the multibody world's default).
 *  The iterations alone: rsa_world_set_solver_iterations (rsa_bullet.h), which this calls. */
int32_t rsa_world_set_solver(rsa_world *world, int32_t iterations, int32_t friction_directions);

/** Adds a multibody to a multibody world (RSA_ERR_BAD_ARG in a rigid-only world); writes its id to `out_id`. RSA_ERR_BAD_ARG names no field:
 *  the Rust side validates descriptions before calling. */
int32_t rsa_world_add_multibody(rsa_world *world, const rsa_multibody_desc *desc, int32_t *out_id);

/** Fills the axis-aligned box [lo, hi] (3 reals each, lo <= hi) of a multibody world with a viscous
 *  medium: at every physics step each multibody body part (base or link) whose centre of mass is
 *  inside feels the force -linear x mass x v and the torque -angular x I x omega (I its principal
 *  inertia, in its own frame), and the revolute joint that moves a submerged link the torque
 *  -joint x qdot. linear, angular >= 0 in 1/s, explicit: keep them below 1 / dt; joint >= 0 in
 *  N m s/rad, implicit for joints with armature (stable at any value), explicit otherwise.
 *  Where media overlap, the first added acts. RSA_ERR_BAD_ARG for a rigid-only world or bad values. */
int32_t rsa_world_add_medium(rsa_world *world, const rsa_real *lo, const rsa_real *hi, rsa_real linear,
                             rsa_real angular, rsa_real joint);

/** Number of joint coordinates (revolute joints) of a multibody, or -1 for a bad id. */
int32_t rsa_multibody_dof(const rsa_world *world, int32_t mb);

/** Sets the stored command of every revolute joint (`n` = dof values): a torque for torque
 *  joints, a position target for PD joints, ignored for passive joints. Commands persist until
 *  changed and are applied at every physics step. */
int32_t rsa_multibody_set_commands(rsa_world *world, int32_t mb, const rsa_real *cmd, int32_t n);

/** Writes the state buffer (13 + 2 dof reals, layout in the header comment) to `out`. */
int32_t rsa_multibody_get_state(const rsa_world *world, int32_t mb, rsa_real *out, int32_t n);

/** Sets the full state from a state buffer (13 + 2 dof reals); clears forces and the cached
 *  contacts of the multibody's colliders, so what follows does not depend on earlier contacts.
 *  The quaternion is used as given (pass a unit quaternion). */
int32_t rsa_multibody_set_state(rsa_world *world, int32_t mb, const rsa_real *state, int32_t n);

/** World position of the point `local[3]` fixed in the frame of `link` (-1 = base) -> out[3]. */
int32_t rsa_multibody_link_point(const rsa_world *world, int32_t mb, int32_t link, const rsa_real *local,
                                 rsa_real *out);

/** Lowest z of the axis-aligned bounding boxes of all the multibody's colliders -> out. */
int32_t rsa_multibody_lowest_z(const rsa_world *world, int32_t mb, rsa_real *out);

/** Writes 1 to `out` if `link` (-1 = base) of the multibody has a contact point with rigid body
 *  `body` at distance <= `max_distance` after the last physics step, else 0. */
int32_t rsa_multibody_touching(const rsa_world *world, int32_t mb, int32_t link, int32_t body,
                               rsa_real max_distance, int32_t *out);

/** One control step in one call: stores `cmd` (dof values, or NULL to keep the stored commands),
 *  runs `substeps` physics steps of `dt` applying the commands (and joint damping) at each, and
 *  writes the state buffer to `out` (13 + 2 dof reals). RSA_ERR_NON_FINITE if the state became
 *  non-finite. No allocation. */
int32_t rsa_multibody_step(rsa_world *world, int32_t mb, const rsa_real *cmd, int32_t n_cmd, rsa_real dt,
                           int32_t substeps, rsa_real *out, int32_t n_out);

/** The engine's own limit: `n_steps` control steps in C++, each with fresh pseudo-random commands
 *  (xorshift seeded by `seed`) of unit * max_effort for torque joints (PD joints: a target uniform
 *  in their limits), the same physics as rsa_multibody_step without FFI call or state copy.
 *  Writes the elapsed wall time in seconds to `out_seconds`. */
int32_t rsa_multibody_bench_bare(rsa_world *world, int32_t mb, rsa_real dt, int32_t substeps, int64_t n_steps,
                                 uint64_t seed, double *out_seconds);

/** Adds a dynamic box; writes its rigid body id to `out_id`. */
int32_t rsa_world_add_box(rsa_world *world, const rsa_box_desc *desc, int32_t *out_id);

/** Full pose and velocity of a rigid body -> out[13]: position (3), orientation (4, x y z w),
 *  linear velocity (3), angular velocity (3), all in world coordinates. */
int32_t rsa_body_get_pose(const rsa_world *world, int32_t id, rsa_real *out);

/** Sets a rigid body's full pose and velocity from in[13] (layout of rsa_body_get_pose); clears
 *  its forces and cached contacts. */
int32_t rsa_body_set_pose(rsa_world *world, int32_t id, const rsa_real *in);

#ifdef __cplusplus
}
#endif

#endif /* RSA_MULTIBODY_H */
