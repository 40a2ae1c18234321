#include "envs/bullet/bullet_world.h"

#include <BulletCollision/BroadphaseCollision/btDbvtBroadphase.h>
#include <BulletCollision/CollisionDispatch/btCollisionDispatcher.h>
#include <BulletCollision/CollisionDispatch/btDefaultCollisionConfiguration.h>
#include <BulletCollision/CollisionShapes/btCompoundShape.h>
#include <BulletCollision/CollisionShapes/btStaticPlaneShape.h>
#include <BulletDynamics/Featherstone/btMultiBody.h>
#include <BulletDynamics/Featherstone/btMultiBodyConstraintSolver.h>
#include <BulletDynamics/Featherstone/btMultiBodyDynamicsWorld.h>
#include <BulletDynamics/Featherstone/btMultiBodyJointLimitConstraint.h>
#include <BulletDynamics/Featherstone/btMultiBodyJointMotor.h>
#include <BulletDynamics/Featherstone/btMultiBodyLinkCollider.h>

#include <mutex>

extern btScalar gDbvtMargin;  // btDbvtBroadphase.cpp

namespace acerac::envs::bullet {
namespace {

// PyBullet zeroes Bullet's global broadphase margin. It is process-wide and read while worlds
// step, so it is written once, before the first world exists, never while others run.
void set_bullet_globals_once() {
    static std::once_flag once;
    std::call_once(once, [] { gDbvtMargin = btScalar(0); });
}

}  // namespace

BulletWorld::BulletWorld(const RobotModel& model) : model_(model) {
    set_bullet_globals_once();
    config_ = std::make_unique<btDefaultCollisionConfiguration>();
    dispatcher_ = std::make_unique<btCollisionDispatcher>(config_.get());
    pair_cache_ = std::make_unique<btHashedOverlappingPairCache>();
    pair_cache_->setOverlapFilterCallback(&filter_);
    auto broadphase = std::make_unique<btDbvtBroadphase>(pair_cache_.get());
    broadphase->setVelocityPrediction(0);
    broadphase_ = std::move(broadphase);
    solver_ = std::make_unique<btMultiBodyConstraintSolver>();
    world_ = std::make_unique<btMultiBodyDynamicsWorld>(dispatcher_.get(), broadphase_.get(),
                                                        solver_.get(), config_.get());
    world_->setGravity(btVector3(0, 0, kGravity));
    btContactSolverInfo& info = world_->getSolverInfo();
    info.m_numIterations = 5;
    info.m_erp2 = 0.9;  // setDefaultContactERP(0.9); joint limits keep m_erp = 0.2
    info.m_frictionERP = 0.2;
    info.m_globalCfm = 0;
    info.m_frictionCFM = 0;
    info.m_linearSlop = 0.00001;
    info.m_warmstartingFactor = 0.1;
    info.m_minimumSolverBatchSize = 0;
    info.m_leastSquaresResidualThreshold = 1e-7;
    world_->getDispatchInfo().m_deterministicOverlappingPairs = true;

    build_floor();
    build_robot();
    const int n = robot_->getNumLinks();
    scratch_q_.resize(n + 1);
    scratch_m_.resize(n + 1);
    scratch_omega_.resize(n + 1);
    scratch_vel_.resize(n + 1);
}

BulletWorld::~BulletWorld() {
    // The world's destructor releases the broadphase proxies of the colliders still in it.
    world_.reset();
}

void BulletWorld::build_floor() {
    // plane_stadium.sdf: a fixed-base multibody whose base collider is a bare static plane.
    floor_body_ = std::make_unique<btMultiBody>(0, btScalar(0), btVector3(0, 0, 0), true, false);
    floor_body_->setBaseWorldTransform(btTransform::getIdentity());
    auto plane = std::make_unique<btStaticPlaneShape>(btVector3(0, 0, 1), btScalar(0));
    plane->setMargin(0.001);
    auto collider = std::make_unique<btMultiBodyLinkCollider>(floor_body_.get(), -1);
    collider->setCollisionShape(plane.get());
    collider->setWorldTransform(btTransform::getIdentity());
    collider->setFriction(kFloorFriction);
    collider->setRestitution(kFloorRestitution);
    world_->addCollisionObject(collider.get(), btBroadphaseProxy::StaticFilter,
                               btBroadphaseProxy::AllFilter ^ btBroadphaseProxy::StaticFilter);
    floor_body_->setBaseCollider(collider.get());
    floor_body_->finalizeMultiDof();
    world_->addMultiBody(floor_body_.get());
    floor_collider_ = collider.get();
    shapes_.push_back(std::move(plane));
    colliders_.push_back(std::move(collider));
}

void BulletWorld::build_robot() {
    const int n = static_cast<int>(model_.links.size());
    const LinkSpec& base = model_.base;
    robot_body_ = std::make_unique<btMultiBody>(n, base.mass, base.inertia, model_.fixed_base,
                                                /*canSleep=*/false);
    robot_ = robot_body_.get();
    robot_->setBaseWorldTransform(btTransform(btQuaternion::getIdentity(), model_.base_position));

    const btQuaternion no_rotation = btQuaternion::getIdentity();
    for (int i = 0; i < n; ++i) {
        const LinkSpec& l = model_.links[i];
        switch (l.joint) {
            case JointType::kRevolute:
                robot_->setupRevolute(i, l.mass, l.inertia, l.parent, no_rotation, l.axis,
                                      l.parent_com_to_pivot, l.pivot_to_com, true);
                break;
            case JointType::kPrismatic:
                robot_->setupPrismatic(i, l.mass, l.inertia, l.parent, no_rotation, l.axis,
                                       l.parent_com_to_pivot, l.pivot_to_com, true);
                break;
            case JointType::kFixed:
                robot_->setupFixed(i, l.mass, l.inertia, l.parent, no_rotation,
                                   l.parent_com_to_pivot, l.pivot_to_com, true);
                break;
        }
        // URDF_USE_SELF_COLLISION_EXCLUDE_ALL_PARENTS, as the env loads the robot.
        robot_->getLink(i).m_flags |= BT_MULTIBODYLINKFLAGS_DISABLE_ALL_PARENT_COLLISION;
        if (l.joint != JointType::kFixed && l.limited) {
            // Added while the links are created, so they precede the motors in the world's
            // constraint list (the solver's row order depends on it).
            auto limit =
                std::make_unique<btMultiBodyJointLimitConstraint>(robot_, i, l.lower, l.upper);
            world_->addMultiBodyConstraint(limit.get());
            constraints_.push_back(std::move(limit));
        }
    }
    robot_->setHasSelfCollision(true);
    robot_->finalizeMultiDof();
    robot_->forwardKinematics(scratch_q_, scratch_m_);

    // Every link gets a collider, helpers an empty compound: constraint island ids come from
    // the colliders of the links they act on.
    auto make_collider = [&](int link, const LinkSpec& spec) {
        btCollisionShape* shape = make_link_shape(spec, shapes_);
        auto collider = std::make_unique<btMultiBodyLinkCollider>(robot_, link);
        collider->setCollisionShape(shape);
        collider->setFriction(spec.friction);
        btMultiBodyLinkCollider* raw = collider.get();
        colliders_.push_back(std::move(collider));
        if (link < 0) {
            robot_->setBaseCollider(raw);
        } else {
            robot_->getLink(link).m_collider = raw;
        }
        return raw;
    };
    std::vector<btMultiBodyLinkCollider*> robot_colliders;
    robot_colliders.push_back(make_collider(-1, base));
    for (int i = 0; i < n; ++i) robot_colliders.push_back(make_collider(i, model_.links[i]));
    robot_->updateCollisionObjectWorldTransforms(scratch_q_, scratch_m_);
    world_->addCollisionObject(robot_colliders[0], base.collision_group, base.collision_mask);
    for (int i = 0; i < n; ++i) {
        world_->addCollisionObject(robot_colliders[i + 1], model_.links[i].collision_group,
                                   model_.links[i].collision_mask);
    }
    world_->addMultiBody(robot_);

    // PyBullet's default velocity motor on every 1-DOF link, then switched off by the env
    // (POSITION_CONTROL, force 0). They push nothing, but they are rows of the solver and
    // change the order in which the joint-limit rows are solved.
    for (int i = 0; i < n; ++i) {
        const btMultibodyLink::eFeatherstoneJointType type = robot_->getLink(i).m_jointType;
        if (type != btMultibodyLink::eRevolute && type != btMultibodyLink::ePrismatic) continue;
        auto motor =
            std::make_unique<btMultiBodyJointMotor>(robot_, i, 0, btScalar(0), btScalar(1));
        motor->setPositionTarget(0, 0);
        motor->setVelocityTarget(0, 1);
        world_->addMultiBodyConstraint(motor.get());
        motor->finalizeMultiDof();
        motor->setPositionTarget(0, 0.1);
        motor->setVelocityTarget(0, 0.1);
        motor->setMaxAppliedImpulse(0);
        constraints_.push_back(std::move(motor));
    }
}

void BulletWorld::step(double dt, int substeps) {
    world_->stepSimulation(dt, substeps, dt / substeps);
}

void BulletWorld::reset_state(const std::vector<int>& links, const double* positions) {
    robot_->setBaseWorldTransform(btTransform(btQuaternion::getIdentity(), model_.base_position));
    robot_->setBaseVel(btVector3(0, 0, 0));
    robot_->setBaseOmega(btVector3(0, 0, 0));
    for (int i = 0; i < robot_->getNumLinks(); ++i) {
        if (robot_->getLink(i).m_dofCount != 1) continue;
        robot_->setJointPos(i, 0);
        robot_->setJointVel(i, 0);
    }
    for (size_t k = 0; k < links.size(); ++k) {
        robot_->setJointPos(links[k], positions[k]);
        robot_->setJointVel(links[k], 0);
    }
    robot_->clearForcesAndTorques();
    robot_->forwardKinematics(scratch_q_, scratch_m_);
    robot_->updateCollisionObjectWorldTransforms(scratch_q_, scratch_m_);
}

const btCollisionObject* BulletWorld::collider(int link) const {
    return link < 0 ? robot_->getBaseCollider() : robot_->getLink(link).m_collider;
}

bool BulletWorld::touches_floor(int link) const {
    const btCollisionObject* foot = collider(link);
    btDispatcher* dispatcher = world_->getDispatcher();
    const int n = dispatcher->getNumManifolds();
    for (int i = 0; i < n; ++i) {
        const btPersistentManifold* m = dispatcher->getManifoldByIndexInternal(i);
        if (m->getNumContacts() == 0) continue;
        const btCollisionObject* a = m->getBody0();
        const btCollisionObject* b = m->getBody1();
        if ((a == foot && b == floor_collider_) || (b == foot && a == floor_collider_)) {
            return true;
        }
    }
    return false;
}

btVector3 BulletWorld::link_position(int link) const {
    if (link < 0) return robot_->getBasePos();
    return robot_->getLink(link).m_cachedWorldTransform.getOrigin();
}

btQuaternion BulletWorld::link_orientation(int link) const {
    if (link < 0) return robot_->getWorldToBaseRot().inverse();
    return robot_->getLink(link).m_cachedWorldTransform.getRotation();
}

btVector3 BulletWorld::link_linear_velocity(int link) {
    if (link < 0) return robot_->getBaseVel();
    // Link-frame velocities of the tree, rotated into the world (as getLinkState does).
    robot_->compTreeLinkVelocities(scratch_omega_.data(), scratch_vel_.data());
    return robot_->getLink(link).m_cachedWorldTransform.getBasis() * scratch_vel_[link + 1];
}

}  // namespace acerac::envs::bullet
