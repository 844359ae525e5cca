// rsa_multibody.cpp: Featherstone multibodies (and free rigid boxes) in an rsa_world.
// Every entry point catches all exceptions (see rsa_multibody.h for the ABI).
#include "rsa_multibody.h"
#include "rsa_world.hpp"

#include <algorithm>
#include <chrono>

using rsa_detail::finite_n;
using rsa_detail::MultiBody;
using rsa_detail::Medium;

// Joint-space constraint rows on one multibody. Bullet's joint motor and limit constraints
// name the multibody as both body A and body B (B with a zero Jacobian), so every row computes
// the multibody's response to a unit impulse twice; with no body B here (the other side is the
// solver's fixed body) each row computes it once: the ant's 8 rotor rows cost half.
class JointConstraint : public btMultiBodyConstraint {
public:
    JointConstraint(btMultiBody *body, int link, int rows, bool unilateral, int type)
        : btMultiBodyConstraint(body, nullptr, link, -1, rows, unilateral, type) {}

    void finalizeMultiDof() override {
        allocateJacobiansMultiDof();
        const int offset = 6 + m_bodyA->getLink(m_linkA).m_dofOffset;
        // Row 0 measures +qdot, row 1 (limits only) -qdot.
        for (int r = 0; r < m_numRows; ++r) jacobianA(r)[offset] = r == 0 ? 1 : -1;
        m_numDofsFinalized = m_jacSizeBoth;
    }

    int getIslandIdA() const override {
        if (const btMultiBodyLinkCollider *col = m_bodyA->getBaseCollider()) return col->getIslandTag();
        for (int i = 0; i < m_bodyA->getNumLinks(); ++i) {
            if (const btMultiBodyLinkCollider *col = m_bodyA->getLink(i).m_collider) return col->getIslandTag();
        }
        return -1;
    }

    int getIslandIdB() const override { return -1; }

    void debugDraw(btIDebugDraw *) override {}

protected:
    // Appends row `r` with impulse bounds [lo, hi] aiming at joint-space velocity `desired`
    // (along the row's sign); returns the row and writes the current row velocity to `rel_vel`.
    btMultiBodySolverConstraint &add_row(btMultiBodyConstraintArray &rows, btMultiBodyJacobianData &data,
                                         const btContactSolverInfo &info, int r, btScalar lo, btScalar hi,
                                         btScalar desired, btScalar &rel_vel) {
        if (m_numDofsFinalized != m_jacSizeBoth) finalizeMultiDof();
        btMultiBodySolverConstraint &c = rows.expandNonInitializing();
        c.m_orgConstraint = this;
        c.m_orgDofIndex = r;
        c.m_solverBodyIdA = data.m_fixedBodyId;
        c.m_solverBodyIdB = data.m_fixedBodyId;
        const btVector3 zero(0, 0, 0);
        rel_vel = fillMultiBodyConstraint(c, data, jacobianA(r), nullptr, zero, zero, zero, zero, 0, info, lo, hi, true,
                                          1, false, desired);
        c.m_contactNormal1.setZero();
        c.m_contactNormal2.setZero();
        c.m_relpos1CrossNormal.setZero();
        c.m_relpos2CrossNormal.setZero();
        return c;
    }
};

// Drives a joint's velocity to a target with a bounded impulse: the rotor of an armature joint
// and the PD motor (targets set by apply_commands every physics step).
class JointVelocityMotor : public JointConstraint {
public:
    JointVelocityMotor(btMultiBody *body, int link)
        : JointConstraint(body, link, 1, false, MULTIBODY_CONSTRAINT_1DOF_JOINT_MOTOR) {}

    void set(btScalar target_velocity, btScalar max_impulse) {
        m_target = target_velocity;
        m_maxAppliedImpulse = max_impulse;
    }

    void createConstraintRows(btMultiBodyConstraintArray &rows, btMultiBodyJacobianData &data,
                              const btContactSolverInfo &info) override {
        btScalar rel_vel = 0;
        add_row(rows, data, info, 0, -m_maxAppliedImpulse, m_maxAppliedImpulse, m_target, rel_vel);
    }

private:
    btScalar m_target = 0;
};

// Joint limits with speculative rows. Bullet 3.24's btMultiBodyJointLimitConstraint creates a row
// only once the joint is past its limit and, with split impulses on (the default), corrects the
// position only beyond 0.04 rad, so a large torque drives a joint far through its limit (17
// degrees at the ant's 150 N m, measured). Here a row exists whenever the joint can reach the
// limit within about one step, allowing exactly the approach speed that closes the gap (as
// Bullet's speculative contacts do); past the limit the same row adds an ERP position correction
// (Featherstone bodies do not support split impulses).
class SpeculativeJointLimit : public JointConstraint {
public:
    SpeculativeJointLimit(btMultiBody *body, int link, btScalar lower, btScalar upper)
        : JointConstraint(body, link, 2, true, MULTIBODY_CONSTRAINT_LIMIT), m_lower(lower), m_upper(upper) {
        m_maxAppliedImpulse = 1e4;
    }

    void createConstraintRows(btMultiBodyConstraintArray &rows, btMultiBodyJacobianData &data,
                              const btContactSolverInfo &info) override {
        const btScalar q = m_bodyA->getJointPos(m_linkA);
        const btScalar reach = 2 * btFabs(m_bodyA->getJointVel(m_linkA)) * info.m_timeStep + btScalar(0.02);
        const btScalar gaps[2] = {q - m_lower, m_upper - q};
        for (int r = 0; r < 2; ++r) {
            const btScalar gap = gaps[r];
            if (gap > reach) continue;
            btScalar rel_vel = 0;
            btMultiBodySolverConstraint &c = add_row(rows, data, info, r, 0, m_maxAppliedImpulse, 0, rel_vel);
            // Approaching is allowed up to closing the gap this step; past the limit, push back.
            btScalar velocity_error = -rel_vel;
            if (gap > 0) velocity_error -= gap / info.m_timeStep;
            const btScalar position_error = gap < 0 ? -gap * info.m_erp / info.m_timeStep : 0;
            c.m_rhs = (position_error + velocity_error) * c.m_jacDiagABInv;
            c.m_rhsPenetration = 0;
        }
    }

private:
    btScalar m_lower, m_upper;
};

namespace {

constexpr btScalar kPi = btScalar(3.14159265358979323846);
// Broadphase filter group of the colliders of a multibody made without self-collision (above
// Bullet's own groups, Default 1 .. Character 32); their mask excludes it.
constexpr int kNoSelfCollisionGroup = 1 << 6;

btVector3 vec3(const rsa_real *p) { return btVector3(p[0], p[1], p[2]); }
btQuaternion quat(const rsa_real *p) { return btQuaternion(p[0], p[1], p[2], p[3]); }

// Mass properties of one shape of unit density: volume and the diagonal inertia per unit mass
// about its own centre, in its own frame.
struct UnitShape {
    btScalar volume;
    btVector3 inertia_per_mass;
};

bool unit_shape(const rsa_shape_desc &s, UnitShape &out) {
    const btScalar a = s.size[0], b = s.size[1], c = s.size[2];
    switch (s.kind) {
        case RSA_SHAPE_SPHERE: {
            if (!(a > 0)) return false;
            const btScalar i = btScalar(0.4) * a * a;
            out = {btScalar(4.0 / 3.0) * kPi * a * a * a, btVector3(i, i, i)};
            return true;
        }
        case RSA_SHAPE_CAPSULE: {
            if (!(a > 0) || !(b >= 0) || s.axis < 0 || s.axis > 2) return false;
            const btScalar r = a, h = b;
            const btScalar vc = kPi * r * r * h, vs = btScalar(4.0 / 3.0) * kPi * r * r * r;
            const btScalar v = vc + vs;
            // Cylinder plus two hemispheres (parallel-axis term of each hemisphere's centroid).
            const btScalar i_axis = (vc * r * r / 2 + vs * btScalar(0.4) * r * r) / v;
            const btScalar i_perp =
                (vc * (r * r / 4 + h * h / 12) + vs * (btScalar(0.4) * r * r + h * h / 4 + btScalar(0.375) * h * r)) /
                v;
            btVector3 i(i_perp, i_perp, i_perp);
            i[s.axis] = i_axis;
            out = {v, i};
            return true;
        }
        case RSA_SHAPE_BOX: {
            if (!(a > 0) || !(b > 0) || !(c > 0)) return false;
            out = {8 * a * b * c, btVector3(b * b + c * c, a * a + c * c, a * a + b * b) / 3};
            return true;
        }
        default:
            return false;
    }
}

bool finite_shape(const rsa_shape_desc &s) { return finite_n(s.size, 3) && finite_n(s.pos, 3) && finite_n(s.rot, 4); }

// Mass and diagonal inertia of a body: given, or from its shapes (density, or a given mass spread
// uniformly over them), the inertia tensor about the frame origin with off-diagonal terms dropped.
bool mass_properties(const rsa_mass_desc &d, const rsa_shape_desc *shapes, btScalar &mass, btVector3 &inertia) {
    if (!std::isfinite(d.mass) || !std::isfinite(d.density) || !finite_n(d.inertia, 3)) return false;
    const bool inertia_given = d.inertia[0] > 0 || d.inertia[1] > 0 || d.inertia[2] > 0;
    btScalar volume = 0;
    btMatrix3x3 tensor(0, 0, 0, 0, 0, 0, 0, 0, 0);  // per unit density
    for (int32_t k = 0; k < d.shape_count; ++k) {
        const rsa_shape_desc &s = shapes[d.shape_begin + k];
        UnitShape u{};
        if (!finite_shape(s) || !unit_shape(s, u)) return false;
        const btMatrix3x3 rot(quat(s.rot).normalized());
        btMatrix3x3 local(0, 0, 0, 0, 0, 0, 0, 0, 0);
        for (int i = 0; i < 3; ++i) local[i][i] = u.inertia_per_mass[i] * u.volume;
        const btMatrix3x3 about_centre = rot * local * rot.transpose();
        const btVector3 p = vec3(s.pos);
        btMatrix3x3 shift(0, 0, 0, 0, 0, 0, 0, 0, 0);
        for (int i = 0; i < 3; ++i) {
            for (int j = 0; j < 3; ++j) shift[i][j] = u.volume * ((i == j ? p.length2() : 0) - p[i] * p[j]);
        }
        for (int i = 0; i < 3; ++i) tensor[i] = tensor[i] + about_centre[i] + shift[i];
        volume += u.volume;
    }
    if (d.mass > 0) {
        mass = d.mass;
    } else if (d.density > 0 && volume > 0) {
        mass = d.density * volume;
    } else {
        return false;
    }
    if (inertia_given) {
        inertia = vec3(d.inertia);
    } else if (volume > 0) {
        const btScalar rho = mass / volume;
        inertia = btVector3(tensor[0][0], tensor[1][1], tensor[2][2]) * rho;
    } else {
        return false;
    }
    return inertia.x() >= 0 && inertia.y() >= 0 && inertia.z() >= 0;
}

// The collision shape of a body (NULL without shapes); all shapes go to world->shapes.
btCollisionShape *make_shape(rsa_world *w, const rsa_mass_desc &d, const rsa_shape_desc *shapes) {
    if (d.shape_count == 0) return nullptr;
    auto child = [&](const rsa_shape_desc &s) -> btCollisionShape * {
        std::unique_ptr<btCollisionShape> shape;
        switch (s.kind) {
            case RSA_SHAPE_SPHERE:
                shape = std::make_unique<btSphereShape>(s.size[0]);
                break;
            case RSA_SHAPE_CAPSULE:
                if (s.axis == 0) shape = std::make_unique<btCapsuleShapeX>(s.size[0], s.size[1]);
                else if (s.axis == 1) shape = std::make_unique<btCapsuleShape>(s.size[0], s.size[1]);
                else shape = std::make_unique<btCapsuleShapeZ>(s.size[0], s.size[1]);
                break;
            default:
                shape = std::make_unique<btBoxShape>(btVector3(s.size[0], s.size[1], s.size[2]));
                break;
        }
        btCollisionShape *raw = shape.get();
        w->shapes.push_back(std::move(shape));
        return raw;
    };
    const rsa_shape_desc &first = shapes[d.shape_begin];
    const bool at_origin = first.pos[0] == 0 && first.pos[1] == 0 && first.pos[2] == 0 && first.rot[0] == 0 &&
                           first.rot[1] == 0 && first.rot[2] == 0;
    // A single shape at the frame origin needs no compound (cheaper collision).
    if (d.shape_count == 1 && at_origin) return child(first);
    auto compound = std::make_unique<btCompoundShape>(false, d.shape_count);
    for (int32_t k = 0; k < d.shape_count; ++k) {
        const rsa_shape_desc &s = shapes[d.shape_begin + k];
        btTransform t(quat(s.rot).normalized(), vec3(s.pos));
        compound->addChildShape(t, child(s));
    }
    btCollisionShape *raw = compound.get();
    w->shapes.push_back(std::move(compound));
    return raw;
}

// Whether a revolute joint's armature is a joint-space rotor (torque and passive joints with
// armature > 0; see apply_commands). Target-driven joints (PD, position) add theirs to the link.
bool rotor_joint(const rsa_link_desc &l) {
    return (l.actuation == RSA_ACT_TORQUE || l.actuation == RSA_ACT_NONE) && l.armature > 0;
}

bool shape_range_ok(const rsa_mass_desc &d, int32_t n_shapes) {
    return d.shape_count >= 0 && d.shape_begin >= 0 && d.shape_begin + d.shape_count <= n_shapes;
}

void refresh_transforms(MultiBody &m) {
    m.body->forwardKinematics(m.scratch_q, m.scratch_v);
    m.body->updateCollisionObjectWorldTransforms(m.scratch_q, m.scratch_v);
}

// Applies the stored commands and joint damping for one physics step.
//
// Armature (MuJoCo's reflected rotor inertia A) of a torque or passive joint (rotor_joint) is
// modelled in joint space as a rotor rigidly driving its joint: the rotor obeys
// A w' = tau - damping w - tau_link, where tau_link is the torque it transmitted to the link in the
// previous physics step (the motor's impulse / dt), and a velocity motor (kd 1, at most
// `max_effort` N m) makes the joint follow the rotor's velocity.
// Bullet has no joint-space armature; adding A to the link's own inertia instead made the whole
// body's rotation rotor-dominated and the sequential-impulse solve of coupled joint limits
// diverge (limits overshot by 17 degrees at 150 N m, measured). PD and position joints are
// driven to a target instead: their armature is part of the link's inertia (the hand's light
// fingers with an explicit PD and soft limits, no rows at all, need it for stability) and their
// m.armature is 0, so they take the plain path below.
void apply_commands(MultiBody &m, btScalar dt) {
    btMultiBody *mb = m.body.get();
    for (int32_t d = 0; d < m.dof(); ++d) {
        const int link = m.dof_link[d];
        const btScalar qd = mb->getJointVel(link);
        if (m.armature[d] > 0) {
            btScalar tau = 0;
            if (m.actuation[d] == RSA_ACT_TORQUE) tau = btClamped(m.command[d], -m.max_effort[d], m.max_effort[d]);
            // The media's viscous torque -b qdot is implicit: the rotor speed w solves
            // A (w - qd) / dt = tau - damping qd - transmitted - b w.
            const btScalar b = m.medium_damping.empty() ? 0 : m.medium_damping[d];
            btScalar w = (qd + dt * (tau - m.damping[d] * qd - m.transmitted[d]) / m.armature[d]) /
                         (1 + dt * b / m.armature[d]);
            // The rotor is the joint: it stops at the joint's limits too (so motor and limit agree).
            if (m.limited[d]) {
                const btScalar q = mb->getJointPos(link);
                w = btClamped(w, (m.lower[d] - q) / dt, (m.upper[d] - q) / dt);
            }
            m.motor[d]->set(w, std::max(m.max_effort[d], btScalar(1)) * dt);
            continue;
        }
        // Joints without a rotor take the media's viscous torque explicitly.
        btScalar tau = -(m.damping[d] + (m.medium_damping.empty() ? 0 : m.medium_damping[d])) * qd;
        if (m.actuation[d] == RSA_ACT_TORQUE) {
            tau += btClamped(m.command[d], -m.max_effort[d], m.max_effort[d]);
        } else if (m.actuation[d] == RSA_ACT_PD) {
            // Explicit PD (no row) with soft limits; its armature is in the link's inertia.
            const btScalar q = mb->getJointPos(link);
            tau += btClamped(m.kp[d] * (m.command[d] - q) - m.kd[d] * qd, -m.max_effort[d], m.max_effort[d]);
            if (q < m.lower[d]) tau -= m.limit_k[d] * (q - m.lower[d]) + m.limit_c[d] * qd;
            else if (q > m.upper[d]) tau -= m.limit_k[d] * (q - m.upper[d]) + m.limit_c[d] * qd;
        } else if (m.actuation[d] == RSA_ACT_POSITION) {
            // Bullet's joint motor law: velocity target kp (target - q) / dt + (1 - kd) qdot.
            const btScalar q = mb->getJointPos(link);
            m.motor[d]->set(m.kp[d] * (m.command[d] - q) / dt + (1 - m.kd[d]) * qd, m.max_effort[d] * dt);
        }
        if (tau != 0) mb->addJointTorque(link, tau);
    }
}

void write_state(const MultiBody &m, rsa_real *out) {
    const btMultiBody *mb = m.body.get();
    const int32_t n = m.dof();
    const btVector3 &p = mb->getBasePos();
    const btQuaternion r = mb->getWorldToBaseRot().inverse();
    const btVector3 v = mb->getBaseVel();
    const btVector3 w = mb->getBaseOmega();
    out[0] = p.x();
    out[1] = p.y();
    out[2] = p.z();
    out[3] = r.x();
    out[4] = r.y();
    out[5] = r.z();
    out[6] = r.w();
    for (int32_t d = 0; d < n; ++d) out[7 + d] = mb->getJointPos(m.dof_link[d]);
    rsa_real *vel = out + 7 + n;
    vel[0] = v.x();
    vel[1] = v.y();
    vel[2] = v.z();
    vel[3] = w.x();
    vel[4] = w.y();
    vel[5] = w.z();
    for (int32_t d = 0; d < n; ++d) vel[6 + d] = mb->getJointVel(m.dof_link[d]);
}

const Medium *medium_at(const rsa_world *world, const btVector3 &p) {
    for (const Medium &md : world->media) {
        if (md.contains(p)) return &md;
    }
    return nullptr;
}

// The media's drag on every body part of `m` whose centre of mass is inside one (see Medium),
// from the velocities at the start of the physics step; Bullet clears applied forces after
// each step.
void apply_media(const rsa_world *world, MultiBody &m) {
    if (world->media.empty()) return;
    btMultiBody *mb = m.body.get();
    const int n = mb->getNumLinks();
    m.drag_omega.resize(n + 1);
    m.drag_vel.resize(n + 1);
    m.medium_damping.assign(static_cast<size_t>(m.dof()), 0);
    mb->compTreeLinkVelocities(&m.drag_omega[0], &m.drag_vel[0]);
    for (int i = -1; i < n; ++i) {
        const Medium *md = medium_at(world, mb->localPosToWorld(i, btVector3(0, 0, 0)));
        if (!md) continue;
        for (int32_t d = 0; d < m.dof(); ++d) {
            if (m.dof_link[d] == i) m.medium_damping[static_cast<size_t>(d)] = md->joint;
        }
        const btScalar mass = i < 0 ? mb->getBaseMass() : mb->getLinkMass(i);
        const btVector3 &inertia = i < 0 ? mb->getBaseInertia() : mb->getLinkInertia(i);
        const btVector3 force = mb->localDirToWorld(i, -md->linear * mass * m.drag_vel[i + 1]);
        const btVector3 torque = mb->localDirToWorld(i, -md->angular * (inertia * m.drag_omega[i + 1]));
        if (i < 0) {
            mb->addBaseForce(force);
            mb->addBaseTorque(torque);
        } else {
            mb->addLinkForce(i, force);
            mb->addLinkTorque(i, torque);
        }
    }
}

void substeps_of(rsa_world *world, MultiBody &m, btScalar dt, int32_t substeps) {
    for (int32_t k = 0; k < substeps; ++k) {
        apply_media(world, m);
        apply_commands(m, dt);
        world->world.stepSimulation(dt, 0, dt);
        for (int32_t d = 0; d < m.dof(); ++d) {
            if (m.armature[d] > 0) m.transmitted[d] = m.motor[d]->getAppliedImpulse(0) / dt;
        }
    }
}

btMultiBodyLinkCollider *collider_of(const MultiBody &m, int32_t link) {
    if (link == -1) return m.body->getBaseCollider();
    if (link < 0 || link >= m.body->getNumLinks()) return nullptr;
    return m.body->getLink(link).m_collider;
}

bool valid_link_desc(const rsa_link_desc &l, int32_t index, int32_t n_shapes) {
    if (l.parent < -1 || l.parent >= index) return false;
    if (l.joint != RSA_JOINT_REVOLUTE && l.joint != RSA_JOINT_FIXED) return false;
    if (!shape_range_ok(l.body, n_shapes)) return false;
    if (!finite_n(l.frame_rot, 4) || !finite_n(l.axis, 3) || !finite_n(l.parent_to_joint, 3) ||
        !finite_n(l.joint_to_com, 3))
        return false;
    if (quat(l.frame_rot).length2() < btScalar(1e-12)) return false;
    if (l.joint == RSA_JOINT_REVOLUTE) {
        if (vec3(l.axis).length2() < btScalar(1e-12)) return false;
        if (l.has_limits && !(std::isfinite(l.lower) && std::isfinite(l.upper) && l.lower <= l.upper)) return false;
        if (l.actuation < RSA_ACT_NONE || l.actuation > RSA_ACT_PD) return false;
        const rsa_real gains[5] = {l.max_effort, l.kp, l.kd, l.damping, l.armature};
        for (rsa_real g : gains) {
            if (!std::isfinite(g) || g < 0) return false;
        }
    }
    return true;
}

}  // namespace

extern "C" {

rsa_world *rsa_world_new_multibody(rsa_real gx, rsa_real gy, rsa_real gz) {
    try {
        auto *w = new rsa_world(true);
        w->world.setGravity(btVector3(gx, gy, gz));

        return w;
    } catch (...) {
        return nullptr;
    }
}

int32_t rsa_world_is_multibody(const rsa_world *world) { return world && world->mb_world ? 1 : 0; }

int32_t rsa_world_set_solver(rsa_world *world, int32_t iterations, int32_t friction_directions) {
    return guarded([&]() -> int32_t {
        if (!world || friction_directions < 1 || friction_directions > 2) return RSA_ERR_BAD_ARG;
        const int32_t code = rsa_world_set_solver_iterations(world, iterations);
        if (code != RSA_OK) return code;
        btContactSolverInfo &info = world->world.getSolverInfo();
        if (friction_directions == 2) info.m_solverMode |= SOLVER_USE_2_FRICTION_DIRECTIONS;
        else info.m_solverMode &= ~SOLVER_USE_2_FRICTION_DIRECTIONS;
        return RSA_OK;
    });
}

int32_t rsa_world_add_medium(rsa_world *world, const rsa_real *lo, const rsa_real *hi, rsa_real linear,
                             rsa_real angular, rsa_real joint) {
    if (!world || !world->mb_world || !lo || !hi) return RSA_ERR_BAD_ARG;
    const rsa_real drags[3] = {linear, angular, joint};
    if (!finite_n(lo, 3) || !finite_n(hi, 3) || !finite_n(drags, 3)) return RSA_ERR_BAD_ARG;
    for (rsa_real c : drags) {
        if (c < 0) return RSA_ERR_BAD_ARG;
    }
    for (int k = 0; k < 3; ++k) {
        if (lo[k] > hi[k]) return RSA_ERR_BAD_ARG;
    }
    return guarded([&] {
        world->media.push_back(Medium{vec3(lo), vec3(hi), linear, angular, joint});
        return RSA_OK;
    });
}

int32_t rsa_world_add_multibody(rsa_world *world, const rsa_multibody_desc *desc, int32_t *out_id) {
    return guarded([&]() -> int32_t {
        if (!world || !desc || !out_id || desc->n_links < 0 || desc->n_shapes < 0) return RSA_ERR_BAD_ARG;
        if (!world->mb_world) return RSA_ERR_BAD_ARG;
        if (desc->n_links > 0 && !desc->links) return RSA_ERR_BAD_ARG;
        if (desc->n_shapes > 0 && !desc->shapes) return RSA_ERR_BAD_ARG;
        if (!shape_range_ok(desc->base, desc->n_shapes)) return RSA_ERR_BAD_ARG;
        if (!finite_n(desc->base_pos, 3) || !finite_n(desc->base_rot, 4)) return RSA_ERR_BAD_ARG;
        if (quat(desc->base_rot).length2() < btScalar(1e-12)) return RSA_ERR_BAD_ARG;
        if (!std::isfinite(desc->linear_damping) || !std::isfinite(desc->angular_damping)) return RSA_ERR_BAD_ARG;
        for (int32_t i = 0; i < desc->n_links; ++i) {
            if (!valid_link_desc(desc->links[i], i, desc->n_shapes)) return RSA_ERR_BAD_ARG;
        }
        btScalar base_mass = 0;
        btVector3 base_inertia(0, 0, 0);
        if (!mass_properties(desc->base, desc->shapes, base_mass, base_inertia)) {
            if (!desc->fixed_base) return RSA_ERR_BAD_ARG;
            base_mass = 0;
            base_inertia.setZero();
        }
        auto m = std::make_unique<MultiBody>();
        m->body = std::make_unique<btMultiBody>(desc->n_links, base_mass, base_inertia, desc->fixed_base != 0, false);
        btMultiBody *mb = m->body.get();
        for (int32_t i = 0; i < desc->n_links; ++i) {
            const rsa_link_desc &l = desc->links[i];
            btScalar mass = 0;
            btVector3 inertia(0, 0, 0);
            if (!mass_properties(l.body, desc->shapes, mass, inertia)) return RSA_ERR_BAD_ARG;
            const btQuaternion parent_to_this = quat(l.frame_rot).normalized().inverse();
            const btVector3 p2j = vec3(l.parent_to_joint), j2c = vec3(l.joint_to_com);
            if (l.joint == RSA_JOINT_FIXED) {
                mb->setupFixed(i, mass, inertia, l.parent, parent_to_this, p2j, j2c);
                continue;
            }
            const btVector3 axis = quatRotate(parent_to_this, vec3(l.axis).normalized());
            if (!rotor_joint(l)) {
                // Target-driven joints (PD, position): the armature is a rotor about the joint
                // axis added to the link's inertia (exact when the axis is a principal axis of the
                // link frame); it is what keeps the explicit PD stable on light links.
                for (int k = 0; k < 3; ++k) inertia[k] += l.armature * axis[k] * axis[k];
            }
            mb->setupRevolute(i, mass, inertia, l.parent, parent_to_this, axis, p2j, j2c, true);
            m->dof_link.push_back(i);
            m->actuation.push_back(l.actuation);
            m->max_effort.push_back(l.max_effort);
            m->kp.push_back(l.kp);
            m->kd.push_back(l.kd);
            m->damping.push_back(l.damping);
            const bool soft = l.actuation == RSA_ACT_PD && l.has_limits;
            m->limit_k.push_back(soft ? l.limit_stiffness : 0);
            m->limit_c.push_back(soft ? l.limit_damping : 0);
            m->lower.push_back(l.has_limits ? l.lower : -kPi);
            m->upper.push_back(l.has_limits ? l.upper : kPi);
            m->command.push_back(0);
            m->motor.push_back(nullptr);
            m->armature.push_back(rotor_joint(l) ? l.armature : 0);
            m->limited.push_back(l.has_limits != 0);
            m->transmitted.push_back(0);
        }
        mb->finalizeMultiDof();
        mb->setBasePos(vec3(desc->base_pos));
        mb->setWorldToBaseRot(quat(desc->base_rot).normalized().inverse());
        mb->setLinearDamping(desc->linear_damping);
        mb->setAngularDamping(desc->angular_damping);
        mb->setCanSleep(false);
        mb->setHasSelfCollision(desc->self_collision != 0);
        // Joints start at q = 0 unless that violates a limit: then at the nearest limit.
        for (int32_t d = 0; d < m->dof(); ++d) {
            const btScalar q0 = btClamped(btScalar(0), m->lower[d], m->upper[d]);
            mb->setJointPos(m->dof_link[d], q0);
            m->command[d] = (m->actuation[d] == RSA_ACT_POSITION || m->actuation[d] == RSA_ACT_PD) ? q0 : 0;
        }
        world->mb_world->addMultiBody(mb);
        auto add_collider = [&](int32_t link, const rsa_mass_desc &body) {
            btCollisionShape *shape = make_shape(world, body, desc->shapes);
            // A link without shapes still needs a collision object: Bullet solves a multibody
            // constraint (limit, motor) only inside the simulation island of its link's collider.
            // It gets an empty shape that collides with nothing (filter mask 0).
            const bool collides = shape != nullptr;
            if (!collides && link == -1) return;
            if (!collides) {
                world->shapes.push_back(std::make_unique<btEmptyShape>());
                shape = world->shapes.back().get();
            }
            auto col = std::make_unique<btMultiBodyLinkCollider>(mb, link);
            col->setCollisionShape(shape);
            col->setFriction(body.friction);
            col->setRestitution(0);
            col->setActivationState(DISABLE_DEACTIVATION);
            if (link == -1) mb->setBaseCollider(col.get());
            else mb->getLink(link).m_collider = col.get();
            // Without self-collision the links get a group of their own that their mask excludes:
            // overlapping neighbours then make no broadphase pairs at all (about 15% of a hand's step).
            const bool own_group = desc->self_collision == 0;
            const int group = own_group ? kNoSelfCollisionGroup : int(btBroadphaseProxy::DefaultFilter);
            const int all = int(btBroadphaseProxy::AllFilter);
            const int mask = !collides ? 0 : own_group ? (all & ~kNoSelfCollisionGroup) : all;
            world->world.addCollisionObject(col.get(), group, mask);
            m->colliders.push_back(std::move(col));
            m->collides.push_back(collides);
        };
        add_collider(-1, desc->base);
        for (int32_t i = 0; i < desc->n_links; ++i) add_collider(i, desc->links[i].body);
        for (int32_t i = 0; i < desc->n_links; ++i) {
            const rsa_link_desc &l = desc->links[i];
            if (l.joint != RSA_JOINT_REVOLUTE) continue;
            // A rotor joint keeps its limits through the rotor (its velocity target never crosses
            // them; see apply_commands) and a PD joint's limits are soft torques: neither gets rows.
            if (l.has_limits && !rotor_joint(l) && l.actuation != RSA_ACT_PD) {
                m->constraints.push_back(std::make_unique<SpeculativeJointLimit>(mb, i, l.lower, l.upper));
                world->mb_world->addMultiBodyConstraint(m->constraints.back().get());
            }
        }
        for (int32_t d = 0; d < m->dof(); ++d) {
            if (m->actuation[d] != RSA_ACT_POSITION && !(m->armature[d] > 0)) continue;
            auto motor = std::make_unique<JointVelocityMotor>(mb, m->dof_link[d]);
            m->motor[d] = motor.get();
            m->constraints.push_back(std::move(motor));
            world->mb_world->addMultiBodyConstraint(m->constraints.back().get());
        }
        refresh_transforms(*m);
        for (auto &c : m->colliders) world->world.updateSingleAabb(c.get());
        world->multibodies.push_back(std::move(m));
        *out_id = static_cast<int32_t>(world->multibodies.size() - 1);
        return RSA_OK;
    });
}

int32_t rsa_multibody_dof(const rsa_world *world, int32_t mb) {
    if (!world) return -1;
    const MultiBody *m = world->multibody(mb);
    return m ? m->dof() : -1;
}

int32_t rsa_multibody_set_commands(rsa_world *world, int32_t mb, const rsa_real *cmd, int32_t n) {
    return guarded([&]() -> int32_t {
        if (!world || !cmd) return RSA_ERR_BAD_ARG;
        MultiBody *m = world->multibody(mb);
        if (!m) return RSA_ERR_BAD_BODY;
        if (n != m->dof() || !finite_n(cmd, n)) return RSA_ERR_BAD_ARG;
        std::copy(cmd, cmd + n, m->command.begin());
        return RSA_OK;
    });
}

int32_t rsa_multibody_get_state(const rsa_world *world, int32_t mb, rsa_real *out, int32_t n) {
    return guarded([&]() -> int32_t {
        if (!world || !out) return RSA_ERR_BAD_ARG;
        const MultiBody *m = world->multibody(mb);
        if (!m) return RSA_ERR_BAD_BODY;
        if (n != m->state_len()) return RSA_ERR_BAD_ARG;
        write_state(*m, out);
        return RSA_OK;
    });
}

int32_t rsa_multibody_set_state(rsa_world *world, int32_t mb, const rsa_real *s, int32_t n) {
    return guarded([&]() -> int32_t {
        if (!world || !s) return RSA_ERR_BAD_ARG;
        MultiBody *m = world->multibody(mb);
        if (!m) return RSA_ERR_BAD_BODY;
        if (n != m->state_len() || !finite_n(s, n)) return RSA_ERR_BAD_ARG;
        btMultiBody *b = m->body.get();
        const int32_t dof = m->dof();
        b->setBasePos(vec3(s));
        b->setWorldToBaseRot(quat(s + 3).inverse());
        for (int32_t d = 0; d < dof; ++d) b->setJointPos(m->dof_link[d], s[7 + d]);
        const rsa_real *vel = s + 7 + dof;
        b->setBaseVel(vec3(vel));
        b->setBaseOmega(vec3(vel + 3));
        for (int32_t d = 0; d < dof; ++d) b->setJointVel(m->dof_link[d], vel[6 + d]);
        b->clearConstraintForces();
        std::fill(m->transmitted.begin(), m->transmitted.end(), btScalar(0));
        refresh_transforms(*m);
        for (auto &c : m->colliders) {
            if (c->getBroadphaseHandle()) {
                world->broadphase.getOverlappingPairCache()->cleanProxyFromPairs(c->getBroadphaseHandle(),
                                                                                 &world->dispatcher);
            }
            world->world.updateSingleAabb(c.get());
        }
        return RSA_OK;
    });
}

int32_t rsa_multibody_link_point(const rsa_world *world, int32_t mb, int32_t link, const rsa_real *local,
                                 rsa_real *out) {
    return guarded([&]() -> int32_t {
        if (!world || !local || !out || !finite_n(local, 3)) return RSA_ERR_BAD_ARG;
        const MultiBody *m = world->multibody(mb);
        if (!m) return RSA_ERR_BAD_BODY;
        if (link < -1 || link >= m->body->getNumLinks()) return RSA_ERR_BAD_ARG;
        const btVector3 p = m->body->localPosToWorld(link, vec3(local));
        out[0] = p.x();
        out[1] = p.y();
        out[2] = p.z();
        return RSA_OK;
    });
}

int32_t rsa_multibody_lowest_z(const rsa_world *world, int32_t mb, rsa_real *out) {
    return guarded([&]() -> int32_t {
        if (!world || !out) return RSA_ERR_BAD_ARG;
        const MultiBody *m = world->multibody(mb);
        if (!m) return RSA_ERR_BAD_BODY;
        btScalar lowest = BT_LARGE_FLOAT;
        for (size_t k = 0; k < m->colliders.size(); ++k) {
            if (!m->collides[k]) continue;
            const auto &c = m->colliders[k];
            btVector3 lo, hi;
            c->getCollisionShape()->getAabb(c->getWorldTransform(), lo, hi);
            lowest = std::min(lowest, lo.z());
        }
        *out = lowest;
        return RSA_OK;
    });
}

int32_t rsa_multibody_touching(const rsa_world *world, int32_t mb, int32_t link, int32_t body,
                               rsa_real max_distance, int32_t *out) {
    return guarded([&]() -> int32_t {
        if (!world || !out || !std::isfinite(max_distance)) return RSA_ERR_BAD_ARG;
        const MultiBody *m = world->multibody(mb);
        if (!m) return RSA_ERR_BAD_BODY;
        const btRigidBody *rb = world->body(body);
        if (!rb) return RSA_ERR_BAD_BODY;
        if (link < -1 || link >= m->body->getNumLinks()) return RSA_ERR_BAD_ARG;
        const btCollisionObject *col = collider_of(*m, link);
        *out = 0;
        if (!col) return RSA_OK;
        // The dispatcher's manifold list is not const-qualified; reading it changes nothing.
        btDispatcher *dispatcher = const_cast<rsa_detail::ThresholdDispatcher *>(&world->dispatcher);
        for (int i = 0; i < dispatcher->getNumManifolds(); ++i) {
            const btPersistentManifold *pm = dispatcher->getManifoldByIndexInternal(i);
            const bool pair = (pm->getBody0() == col && pm->getBody1() == rb) ||
                              (pm->getBody1() == col && pm->getBody0() == rb);
            if (!pair) continue;
            for (int k = 0; k < pm->getNumContacts(); ++k) {
                if (pm->getContactPoint(k).getDistance() <= max_distance) {
                    *out = 1;
                    return RSA_OK;
                }
            }
        }
        return RSA_OK;
    });
}

int32_t rsa_multibody_step(rsa_world *world, int32_t mb, const rsa_real *cmd, int32_t n_cmd, rsa_real dt,
                           int32_t substeps, rsa_real *out, int32_t n_out) {
    return guarded([&]() -> int32_t {
        if (!world || !out || !(dt > 0) || substeps < 0) return RSA_ERR_BAD_ARG;
        MultiBody *m = world->multibody(mb);
        if (!m) return RSA_ERR_BAD_BODY;
        if (n_out != m->state_len()) return RSA_ERR_BAD_ARG;
        if (cmd) {
            if (n_cmd != m->dof() || !finite_n(cmd, n_cmd)) return RSA_ERR_BAD_ARG;
            std::copy(cmd, cmd + n_cmd, m->command.begin());
        }
        substeps_of(world, *m, dt, substeps);
        write_state(*m, out);
        if (!finite_n(out, n_out)) return RSA_ERR_NON_FINITE;
        return RSA_OK;
    });
}

int32_t rsa_multibody_bench_bare(rsa_world *world, int32_t mb, rsa_real dt, int32_t substeps, int64_t n_steps,
                                 uint64_t seed, double *out_seconds) {
    return guarded([&]() -> int32_t {
        if (!world || !out_seconds || !(dt > 0) || substeps < 0 || n_steps < 0) return RSA_ERR_BAD_ARG;
        MultiBody *m = world->multibody(mb);
        if (!m) return RSA_ERR_BAD_BODY;
        uint64_t s = seed | 1;
        auto next_unit = [&s]() -> btScalar {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            return static_cast<btScalar>(static_cast<double>(s >> 11) * (2.0 / 9007199254740992.0) - 1.0);
        };
        const auto t0 = std::chrono::steady_clock::now();
        for (int64_t i = 0; i < n_steps; ++i) {
            for (int32_t d = 0; d < m->dof(); ++d) {
                const btScalar u = next_unit();
                if (m->actuation[d] == RSA_ACT_POSITION || m->actuation[d] == RSA_ACT_PD) {
                    m->command[d] = m->lower[d] + (u + 1) / 2 * (m->upper[d] - m->lower[d]);
                } else {
                    m->command[d] = u * m->max_effort[d];
                }
            }
            substeps_of(world, *m, dt, substeps);
        }
        const auto t1 = std::chrono::steady_clock::now();
        *out_seconds = std::chrono::duration<double>(t1 - t0).count();
        return RSA_OK;
    });
}

int32_t rsa_world_add_box(rsa_world *world, const rsa_box_desc *desc, int32_t *out_id) {
    return guarded([&]() -> int32_t {
        if (!world || !desc || !out_id) return RSA_ERR_BAD_ARG;
        if (!finite_n(desc->half, 3) || !finite_n(desc->pos, 3) || !finite_n(desc->rot, 4)) return RSA_ERR_BAD_ARG;
        if (!(desc->half[0] > 0) || !(desc->half[1] > 0) || !(desc->half[2] > 0) || !(desc->mass > 0))
            return RSA_ERR_BAD_ARG;
        if (quat(desc->rot).length2() < btScalar(1e-12)) return RSA_ERR_BAD_ARG;
        const btScalar k = desc->contact_stiffness, d = desc->contact_damping;
        const bool soft = k > 0 && d > 0;
        if (!std::isfinite(k) || !std::isfinite(d) || (!soft && (k != 0 || d != 0))) return RSA_ERR_BAD_ARG;
        auto shape = std::make_unique<btBoxShape>(vec3(desc->half));
        btVector3 inertia(0, 0, 0);
        shape->calculateLocalInertia(desc->mass, inertia);
        btRigidBody::btRigidBodyConstructionInfo info(desc->mass, nullptr, shape.get(), inertia);
        info.m_startWorldTransform = btTransform(quat(desc->rot).normalized(), vec3(desc->pos));
        info.m_friction = desc->friction;
        info.m_restitution = desc->restitution;
        auto body = std::make_unique<btRigidBody>(info);
        body->setActivationState(DISABLE_DEACTIVATION);
        if (soft) body->setContactStiffnessAndDamping(k, d);
        *out_id = world->add(std::move(shape), std::move(body));
        return RSA_OK;
    });
}

int32_t rsa_body_get_pose(const rsa_world *world, int32_t id, rsa_real *out) {
    return guarded([&]() -> int32_t {
        if (!world || !out) return RSA_ERR_BAD_ARG;
        const btRigidBody *b = world->body(id);
        if (!b) return RSA_ERR_BAD_BODY;
        const btTransform &t = b->getWorldTransform();
        const btQuaternion r = t.getRotation();
        const btVector3 &v = b->getLinearVelocity(), &w = b->getAngularVelocity();
        const rsa_real vals[13] = {t.getOrigin().x(), t.getOrigin().y(), t.getOrigin().z(), r.x(), r.y(), r.z(), r.w(),
                                   v.x(), v.y(), v.z(), w.x(), w.y(), w.z()};
        std::copy(vals, vals + 13, out);
        return RSA_OK;
    });
}

int32_t rsa_body_set_pose(rsa_world *world, int32_t id, const rsa_real *in) {
    return guarded([&]() -> int32_t {
        if (!world || !in || !finite_n(in, 13)) return RSA_ERR_BAD_ARG;
        btRigidBody *b = world->body(id);
        if (!b) return RSA_ERR_BAD_BODY;
        if (quat(in + 3).length2() < btScalar(1e-12)) return RSA_ERR_BAD_ARG;
        const btTransform t(quat(in + 3), vec3(in));
        teleport(world, b, t, vec3(in + 7), vec3(in + 10));
        return RSA_OK;
    });
}

}  // extern "C"
