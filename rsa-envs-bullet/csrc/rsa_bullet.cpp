// rsa_bullet.cpp: the C++ side of the rsa Bullet shim. Every entry point catches all exceptions.
#include "rsa_bullet.h"
#include "rsa_world.hpp"

#include <chrono>

using rsa_detail::finite3;
using rsa_detail::finite_n;

extern "C" {

rsa_world *rsa_world_new(rsa_real gx, rsa_real gy, rsa_real gz) {
    try {
        auto *w = new rsa_world(false);
        w->world.setGravity(btVector3(gx, gy, gz));
        return w;
    } catch (...) {
        return nullptr;
    }
}

void rsa_world_free(rsa_world *world) {
    try {
        delete world;
    } catch (...) {
    }
}

int32_t rsa_world_set_contact_threshold(rsa_world *world, rsa_real threshold) {
    return guarded([&]() -> int32_t {
        if (!world || !std::isfinite(threshold) || threshold < 0) return RSA_ERR_BAD_ARG;
        world->dispatcher.threshold = threshold;
        return RSA_OK;
    });
}

int32_t rsa_world_set_solver_iterations(rsa_world *world, int32_t iterations) {
    return guarded([&]() -> int32_t {
        if (!world || iterations < 1 || iterations > 1000) return RSA_ERR_BAD_ARG;
        world->world.getSolverInfo().m_numIterations = iterations;
        return RSA_OK;
    });
}

int32_t rsa_world_add_static_box(rsa_world *world, const rsa_real *half, const rsa_real *center,
                                 rsa_real friction, rsa_real restitution, int32_t *out_id) {
    return guarded([&]() -> int32_t {
        if (!world || !half || !center || !out_id) return RSA_ERR_BAD_ARG;
        if (!finite_n(half, 3) || !finite_n(center, 3)) return RSA_ERR_BAD_ARG;
        if (half[0] <= 0 || half[1] <= 0 || half[2] <= 0) return RSA_ERR_BAD_ARG;
        auto shape = std::make_unique<btBoxShape>(btVector3(half[0], half[1], half[2]));
        btTransform t;
        t.setIdentity();
        t.setOrigin(btVector3(center[0], center[1], center[2]));
        btRigidBody::btRigidBodyConstructionInfo info(0, nullptr, shape.get(), btVector3(0, 0, 0));
        info.m_startWorldTransform = t;
        info.m_friction = friction;
        info.m_restitution = restitution;
        auto body = std::make_unique<btRigidBody>(info);
        *out_id = world->add(std::move(shape), std::move(body));
        return RSA_OK;
    });
}

int32_t rsa_world_add_sphere(rsa_world *world, const rsa_sphere_desc *desc, int32_t *out_id) {
    return guarded([&]() -> int32_t {
        if (!world || !desc || !out_id) return RSA_ERR_BAD_ARG;
        if (!(desc->radius > 0) || !(desc->mass > 0) || !finite_n(desc->pos, 3)) return RSA_ERR_BAD_ARG;
        auto shape = std::make_unique<btSphereShape>(desc->radius);
        btVector3 inertia(0, 0, 0);
        shape->calculateLocalInertia(desc->mass, inertia);
        btTransform t;
        t.setIdentity();
        t.setOrigin(btVector3(desc->pos[0], desc->pos[1], desc->pos[2]));
        btRigidBody::btRigidBodyConstructionInfo info(desc->mass, nullptr, shape.get(), inertia);
        info.m_startWorldTransform = t;
        info.m_friction = desc->friction;
        info.m_restitution = desc->restitution;
        auto body = std::make_unique<btRigidBody>(info);
        if (desc->no_rotation) {
            body->setAngularFactor(btVector3(0, 0, 0));
            // No rotation: the gyroscopic term is zero, skip computing it.
            body->setFlags(body->getFlags() & ~BT_ENABLE_GYROSCOPIC_FORCE_IMPLICIT_BODY);
        }
        // A sleeping body ignores applied forces; the agent must always respond.
        body->setActivationState(DISABLE_DEACTIVATION);
        *out_id = world->add(std::move(shape), std::move(body));
        return RSA_OK;
    });
}

int32_t rsa_world_body_count(const rsa_world *world) {
    if (!world) return 0;
    return static_cast<int32_t>(world->bodies.size());
}

int32_t rsa_body_set_state(rsa_world *world, int32_t id, const rsa_real *pos, const rsa_real *lin_vel) {
    return guarded([&]() -> int32_t {
        if (!world || !pos || !lin_vel) return RSA_ERR_BAD_ARG;
        btRigidBody *b = world->body(id);
        if (!b) return RSA_ERR_BAD_BODY;
        if (!finite_n(pos, 3) || !finite_n(lin_vel, 3)) return RSA_ERR_BAD_ARG;
        btTransform t;
        t.setIdentity();
        t.setOrigin(btVector3(pos[0], pos[1], pos[2]));
        teleport(world, b, t, btVector3(lin_vel[0], lin_vel[1], lin_vel[2]), btVector3(0, 0, 0));
        return RSA_OK;
    });
}

int32_t rsa_body_get_state(const rsa_world *world, int32_t id, rsa_real *out) {
    return guarded([&]() -> int32_t {
        if (!world || !out) return RSA_ERR_BAD_ARG;
        const btRigidBody *b = world->body(id);
        if (!b) return RSA_ERR_BAD_BODY;
        const btVector3 &p = b->getWorldTransform().getOrigin();
        const btVector3 &v = b->getLinearVelocity();
        out[0] = p.x();
        out[1] = p.y();
        out[2] = p.z();
        out[3] = v.x();
        out[4] = v.y();
        out[5] = v.z();
        return RSA_OK;
    });
}

int32_t rsa_body_apply_central_force(rsa_world *world, int32_t id, const rsa_real *force) {
    return guarded([&]() -> int32_t {
        if (!world || !force) return RSA_ERR_BAD_ARG;
        btRigidBody *b = world->body(id);
        if (!b) return RSA_ERR_BAD_BODY;
        if (!finite_n(force, 3)) return RSA_ERR_BAD_ARG;
        b->applyCentralForce(btVector3(force[0], force[1], force[2]));
        return RSA_OK;
    });
}

int32_t rsa_world_step(rsa_world *world, rsa_real dt, int32_t substeps) {
    return guarded([&]() -> int32_t {
        if (!world || !(dt > 0) || substeps < 0) return RSA_ERR_BAD_ARG;
        for (int32_t k = 0; k < substeps; ++k) world->world.stepSimulation(dt, 0, dt);
        return RSA_OK;
    });
}

int32_t rsa_world_step_point(rsa_world *world, int32_t id, const rsa_real *action,
                             const rsa_point_params *params, rsa_real *out) {
    return guarded([&]() -> int32_t {
        if (!world || !action || !params || !out) return RSA_ERR_BAD_ARG;
        btRigidBody *b = world->body(id);
        if (!b) return RSA_ERR_BAD_BODY;
        if (!finite_n(action, 2) || !(params->dt > 0) || params->substeps < 0) return RSA_ERR_BAD_ARG;
        const rsa_real mass = b->getMass();
        const rsa_real fx = params->force_scale * action[0];
        const rsa_real fy = params->force_scale * action[1];
        const rsa_real c = params->damping * mass;
        const rsa_real bound = params->speed_bound;
        for (int32_t k = 0; k < params->substeps; ++k) {
            const btVector3 &v0 = b->getLinearVelocity();
            b->applyCentralForce(btVector3(fx - c * v0.x(), fy - c * v0.y(), 0));
            world->world.stepSimulation(params->dt, 0, params->dt);
            btVector3 v = b->getLinearVelocity();
            v.setX(btClamped(v.x(), -bound, bound));
            v.setY(btClamped(v.y(), -bound, bound));
            b->setLinearVelocity(v);
        }
        const btVector3 &p = b->getWorldTransform().getOrigin();
        const btVector3 &v = b->getLinearVelocity();
        out[0] = p.x();
        out[1] = p.y();
        out[2] = p.z();
        out[3] = v.x();
        out[4] = v.y();
        out[5] = v.z();
        if (!finite3(p) || !finite3(v)) return RSA_ERR_NON_FINITE;
        return RSA_OK;
    });
}

int32_t rsa_world_bench_bare(rsa_world *world, int32_t id, const rsa_point_params *params, int64_t n_steps,
                             uint64_t seed, const rsa_real *reset_pos, rsa_real reset_below_z,
                             double *out_seconds) {
    return guarded([&]() -> int32_t {
        if (!world || !params || !out_seconds || !reset_pos || n_steps < 0) return RSA_ERR_BAD_ARG;
        const rsa_real zero[3] = {0, 0, 0};
        btRigidBody *b = world->body(id);
        if (!b) return RSA_ERR_BAD_BODY;
        const rsa_real c = params->damping * b->getMass();
        const rsa_real bound = params->speed_bound;
        uint64_t s = seed | 1;
        auto next_unit = [&s]() -> rsa_real {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            return static_cast<rsa_real>(static_cast<double>(s >> 11) * (2.0 / 9007199254740992.0) - 1.0);
        };
        const auto t0 = std::chrono::steady_clock::now();
        for (int64_t i = 0; i < n_steps; ++i) {
            const rsa_real fx = params->force_scale * next_unit();
            const rsa_real fy = params->force_scale * next_unit();
            for (int32_t k = 0; k < params->substeps; ++k) {
                const btVector3 &v0 = b->getLinearVelocity();
                b->applyCentralForce(btVector3(fx - c * v0.x(), fy - c * v0.y(), 0));
                world->world.stepSimulation(params->dt, 0, params->dt);
                btVector3 v = b->getLinearVelocity();
                v.setX(btClamped(v.x(), -bound, bound));
                v.setY(btClamped(v.y(), -bound, bound));
                b->setLinearVelocity(v);
            }
            if (b->getWorldTransform().getOrigin().z() < reset_below_z) {
                const int32_t status = rsa_body_set_state(world, id, reset_pos, zero);
                if (status != RSA_OK) return status;
            }
        }
        const auto t1 = std::chrono::steady_clock::now();
        *out_seconds = std::chrono::duration<double>(t1 - t0).count();
        return RSA_OK;
    });
}

}  // extern "C"
