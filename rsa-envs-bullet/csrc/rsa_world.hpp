// rsa_world.hpp: the C++ definition of rsa_world shared by the shim's translation units (not read by bindgen).
#ifndef RSA_WORLD_HPP
#define RSA_WORLD_HPP

#include "rsa_bullet.h"

#include <BulletCollision/CollisionDispatch/btSphereBoxCollisionAlgorithm.h>
#include <BulletDynamics/Featherstone/btMultiBody.h>
#include <BulletDynamics/Featherstone/btMultiBodyConstraintSolver.h>
#include <BulletDynamics/Featherstone/btMultiBodyDynamicsWorld.h>
#include <BulletDynamics/Featherstone/btMultiBodyJointLimitConstraint.h>
#include <BulletDynamics/Featherstone/btMultiBodyJointMotor.h>
#include <BulletDynamics/Featherstone/btMultiBodyLinkCollider.h>
#include <btBulletDynamicsCommon.h>

#include <cmath>
#include <memory>
#include <new>
#include <vector>

namespace rsa_detail {

// Bullet's default pools hold 4096 manifolds and 4096 collision algorithms (about 4 MB to
// allocate and zero per world); a maze scene needs a handful, and a pool overflow falls back to
// the heap, so small pools make building a world (every reset) about 1 ms cheaper.
inline btDefaultCollisionConstructionInfo small_pools() {
    btDefaultCollisionConstructionInfo info;
    info.m_defaultMaxPersistentManifoldPoolSize = 64;
    info.m_defaultMaxCollisionAlgorithmPoolSize = 64;
    return info;
}

inline bool finite3(const btVector3 &v) { return std::isfinite(v.x()) && std::isfinite(v.y()) && std::isfinite(v.z()); }

inline bool finite_n(const rsa_real *p, int n) {
    for (int i = 0; i < n; ++i) {
        if (!std::isfinite(p[i])) return false;
    }
    return true;
}

// A dispatcher that gives every new contact manifold a fixed breaking threshold. Bullet's default
// is relative to the shape (0.02 x the sphere's angular motion disc, about 2 mm here), so a
// sphere moving 3 cm per physics step finds a wall only after it has sunk into it; a threshold
// above the largest motion per step turns every approach into a speculative contact, which the
// solver stops exactly at the surface.
struct ThresholdDispatcher : public btCollisionDispatcher {
    explicit ThresholdDispatcher(btCollisionConfiguration *config) : btCollisionDispatcher(config) {}

    btPersistentManifold *getNewManifold(const btCollisionObject *b0, const btCollisionObject *b1) override {
        btPersistentManifold *m = btCollisionDispatcher::getNewManifold(b0, b1);
        if (m && threshold > 0) m->setContactBreakingThreshold(threshold);
        return m;
    }

    btScalar threshold = 0;
};

// A viscous medium filling an axis-aligned box (a tar pit): every multibody body part (base or
// link) whose centre of mass lies inside feels the drag force -linear x mass x v and the torque
// -angular x (its principal inertia) x omega, and the joint that moves a submerged link the
// viscous torque -joint x qdot. The drags are mass-proportional, like Bullet's own multibody
// damping, and explicit, so linear x dt and angular x dt must stay below 1 (the Rust side
// validates); the joint torque is integrated implicitly (see apply_commands), so any `joint` is
// stable.
struct Medium {
    btVector3 lo;
    btVector3 hi;
    btScalar linear;
    btScalar angular;
    btScalar joint;

    bool contains(const btVector3 &p) const {
        return p.x() >= lo.x() && p.x() <= hi.x() && p.y() >= lo.y() && p.y() <= hi.y() && p.z() >= lo.z() &&
               p.z() <= hi.z();
    }
};

}  // namespace rsa_detail

class JointVelocityMotor;  // rsa_multibody.cpp

namespace rsa_detail {

// One multibody in a world, with everything it owns besides the shapes (those live in
// rsa_world::shapes) and its per-joint actuation data.
struct MultiBody {
    std::unique_ptr<btMultiBody> body;
    std::vector<std::unique_ptr<btMultiBodyLinkCollider>> colliders;
    // Per collider: false for the empty stand-in of a link without shapes.
    std::vector<bool> collides;
    std::vector<std::unique_ptr<btMultiBodyConstraint>> constraints;
    // Per revolute joint (dof order): the link index, actuation, bound, damping, stored command
    // and motor (PD joints only; owned by `constraints`).
    std::vector<int32_t> dof_link;
    std::vector<int32_t> actuation;
    std::vector<btScalar> max_effort;
    std::vector<btScalar> kp;
    std::vector<btScalar> kd;
    std::vector<btScalar> damping;
    // Soft-limit gains of RSA_ACT_PD joints with limits (0 otherwise).
    std::vector<btScalar> limit_k;
    std::vector<btScalar> limit_c;
    std::vector<btScalar> lower;
    std::vector<btScalar> upper;
    std::vector<btScalar> command;
    std::vector<JointVelocityMotor *> motor;
    // Rotor inertia of rotor joints (0 = none; PD and position joints add theirs to the link) and the torque the rotor transmitted to the
    // link in the last physics step (see apply_commands in rsa_multibody.cpp).
    std::vector<btScalar> armature;
    std::vector<btScalar> transmitted;
    std::vector<bool> limited;
    // Scratch space of forwardKinematics / updateCollisionObjectWorldTransforms (no allocation per step).
    btAlignedObjectArray<btQuaternion> scratch_q;
    btAlignedObjectArray<btVector3> scratch_v;
    // Link velocities in their own frames (index 0 = base) for the media's drag (no allocation per step).
    btAlignedObjectArray<btVector3> drag_omega;
    btAlignedObjectArray<btVector3> drag_vel;
    // Per revolute joint (dof order): the viscous damping the media add this physics step (N m s/rad).
    std::vector<btScalar> medium_damping;

    int32_t dof() const { return static_cast<int32_t>(dof_link.size()); }
    int32_t state_len() const { return 13 + 2 * dof(); }
};

}  // namespace rsa_detail

struct rsa_world {
    btDefaultCollisionConfiguration config;
    // Bullet's default configuration sends sphere-box pairs through GJK; the analytic
    // sphere-box algorithm gives the same single contact several times faster.
    btSphereBoxCollisionAlgorithm::CreateFunc sphere_box;
    btSphereBoxCollisionAlgorithm::CreateFunc box_sphere;
    rsa_detail::ThresholdDispatcher dispatcher;
    btDbvtBroadphase broadphase;
    // A rigid-body world (btDiscreteDynamicsWorld + sequential impulses), or a multibody world
    // (btMultiBodyDynamicsWorld + btMultiBodyConstraintSolver) that also hosts Featherstone
    // multibodies. The multibody world costs about 25% more per step on a rigid-only scene
    // (measured on the point maze), so rigid-only tasks keep the plain one.
    std::unique_ptr<btSequentialImpulseConstraintSolver> solver;
    std::unique_ptr<btDiscreteDynamicsWorld> world_ptr;
    // Non-null for a multibody world (the same object as `world`).
    btMultiBodyDynamicsWorld *mb_world;
    btDiscreteDynamicsWorld &world;
    std::vector<std::unique_ptr<btCollisionShape>> shapes;
    std::vector<std::unique_ptr<btRigidBody>> bodies;
    std::vector<std::unique_ptr<rsa_detail::MultiBody>> multibodies;
    // Viscous media acting on the multibodies (rsa_world_add_medium).
    std::vector<rsa_detail::Medium> media;

    explicit rsa_world(bool multibody)
        : config(rsa_detail::small_pools()),
          dispatcher(&config),
          solver(multibody ? new btMultiBodyConstraintSolver() : new btSequentialImpulseConstraintSolver()),
          world_ptr(multibody ? new btMultiBodyDynamicsWorld(&dispatcher, &broadphase,
                                                             static_cast<btMultiBodyConstraintSolver *>(solver.get()),
                                                             &config)
                              : new btDiscreteDynamicsWorld(&dispatcher, &broadphase, solver.get(), &config)),
          mb_world(multibody ? static_cast<btMultiBodyDynamicsWorld *>(world_ptr.get()) : nullptr),
          world(*world_ptr) {
        // Static boxes never move: skip their AABB update every step.
        world.setForceUpdateAllAabbs(false);
        box_sphere.m_swapped = true;
        dispatcher.registerCollisionCreateFunc(SPHERE_SHAPE_PROXYTYPE, BOX_SHAPE_PROXYTYPE, &sphere_box);
        dispatcher.registerCollisionCreateFunc(BOX_SHAPE_PROXYTYPE, SPHERE_SHAPE_PROXYTYPE, &box_sphere);
    }

    ~rsa_world() {
        // Everything must leave the world before the world (and the objects) are destroyed.
        for (auto it = multibodies.rbegin(); it != multibodies.rend(); ++it) {
            rsa_detail::MultiBody &m = **it;
            for (auto &c : m.constraints) mb_world->removeMultiBodyConstraint(c.get());
            for (auto &c : m.colliders) mb_world->removeCollisionObject(c.get());
            mb_world->removeMultiBody(m.body.get());
        }
        for (auto it = bodies.rbegin(); it != bodies.rend(); ++it) world.removeRigidBody(it->get());
    }

    btRigidBody *body(int32_t id) const {
        if (id < 0 || static_cast<size_t>(id) >= bodies.size()) return nullptr;
        return bodies[static_cast<size_t>(id)].get();
    }

    rsa_detail::MultiBody *multibody(int32_t id) const {
        if (id < 0 || static_cast<size_t>(id) >= multibodies.size()) return nullptr;
        return multibodies[static_cast<size_t>(id)].get();
    }

    int32_t add(std::unique_ptr<btCollisionShape> shape, std::unique_ptr<btRigidBody> body) {
        btRigidBody *raw = body.get();
        shapes.push_back(std::move(shape));
        bodies.push_back(std::move(body));
        world.addRigidBody(raw);
        return static_cast<int32_t>(bodies.size() - 1);
    }
};

// Puts rigid body `b` of `world` at `t` moving at `v` / `w` (current and interpolation state),
// with no pending forces and no cached contact pairs: a reset independent of the history.
inline void teleport(rsa_world *world, btRigidBody *b, const btTransform &t, const btVector3 &v,
                     const btVector3 &w) {
    b->setWorldTransform(t);
    b->setInterpolationWorldTransform(t);
    b->setLinearVelocity(v);
    b->setAngularVelocity(w);
    b->setInterpolationLinearVelocity(v);
    b->setInterpolationAngularVelocity(w);
    b->clearForces();
    if (b->getBroadphaseHandle()) {
        world->broadphase.getOverlappingPairCache()->cleanProxyFromPairs(b->getBroadphaseHandle(),
                                                                         &world->dispatcher);
    }
    world->world.updateSingleAabb(b);
}

// Runs `f`, turning any exception into a status code.
template <typename F>
inline int32_t guarded(F &&f) {
    try {
        return f();
    } catch (const std::bad_alloc &) {
        return RSA_ERR_ALLOC;
    } catch (...) {
        return RSA_ERR_EXCEPTION;
    }
}

#endif  // RSA_WORLD_HPP
