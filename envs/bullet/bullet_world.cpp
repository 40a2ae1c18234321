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
#include <stdexcept>
#include <string>
#include <vector>

#include "envs/bullet/state_bytes.h"

extern btScalar gDbvtMargin;  // btDbvtBroadphase.cpp

namespace acerac::envs::bullet {
namespace {

// PyBullet zeroes Bullet's global broadphase margin. It is process-wide and read while worlds
// step, so it is written once, before the first world exists, never while others run.
void set_bullet_globals_once() {
    static std::once_flag once;
    std::call_once(once, [] { gDbvtMargin = btScalar(0); });
}

// The multibody world with access to its substep time accumulator (m_localTime, the remainder
// of the control steps not yet simulated): part of the state, it decides how many fixed
// substeps later stepSimulation calls take. Behaves exactly as btMultiBodyDynamicsWorld.
class StatefulWorld : public btMultiBodyDynamicsWorld {
  public:
    using btMultiBodyDynamicsWorld::btMultiBodyDynamicsWorld;
    btScalar local_time() const { return m_localTime; }
    void set_local_time(btScalar t) { m_localTime = t; }
};

constexpr uint32_t kWorldTag = 0x444c5257;  // "WRLD"
constexpr int kMaxManifolds = 1 << 16;

void put_point(StateWriter& out, const btManifoldPoint& p) {
    out.put_vector(p.m_localPointA);
    out.put_vector(p.m_localPointB);
    out.put_vector(p.m_positionWorldOnB);
    out.put_vector(p.m_positionWorldOnA);
    out.put_vector(p.m_normalWorldOnB);
    const double scalars[] = {p.m_distance1,
                              p.m_combinedFriction,
                              p.m_combinedRollingFriction,
                              p.m_combinedSpinningFriction,
                              p.m_combinedRestitution,
                              p.m_appliedImpulse,
                              p.m_prevRHS,
                              p.m_appliedImpulseLateral1,
                              p.m_appliedImpulseLateral2,
                              p.m_contactMotion1,
                              p.m_contactMotion2,
                              p.m_contactCFM,
                              p.m_contactERP,
                              p.m_frictionCFM};
    for (double v : scalars) out.put(v);
    const int32_t ints[] = {p.m_partId0, p.m_partId1,           p.m_index0,
                            p.m_index1,  p.m_contactPointFlags, p.m_lifeTime};
    for (int32_t v : ints) out.put(v);
    out.put_vector(p.m_lateralFrictionDir1);
    out.put_vector(p.m_lateralFrictionDir2);
}

btManifoldPoint get_point(StateReader& in) {
    btManifoldPoint p;
    p.m_localPointA = in.get_vector();
    p.m_localPointB = in.get_vector();
    p.m_positionWorldOnB = in.get_vector();
    p.m_positionWorldOnA = in.get_vector();
    p.m_normalWorldOnB = in.get_vector();
    btScalar* scalars[] = {&p.m_distance1,
                           &p.m_combinedFriction,
                           &p.m_combinedRollingFriction,
                           &p.m_combinedSpinningFriction,
                           &p.m_combinedRestitution,
                           &p.m_appliedImpulse,
                           &p.m_prevRHS,
                           &p.m_appliedImpulseLateral1,
                           &p.m_appliedImpulseLateral2,
                           &p.m_contactMotion1,
                           &p.m_contactMotion2,
                           &p.m_contactCFM,
                           &p.m_contactERP,
                           &p.m_frictionCFM};
    for (btScalar* v : scalars) *v = in.get<double>();
    int* ints[] = {&p.m_partId0, &p.m_partId1,           &p.m_index0,
                   &p.m_index1,  &p.m_contactPointFlags, &p.m_lifeTime};
    for (int* v : ints) *v = in.get<int32_t>();
    p.m_lateralFrictionDir1 = in.get_vector();
    p.m_lateralFrictionDir2 = in.get_vector();
    p.m_userPersistentData = nullptr;
    return p;
}

struct SavedManifold {
    int body0 = 0, body1 = 0;  // collider indices
    double breaking_threshold = 0, processing_threshold = 0;
    int companion_a = 0, companion_b = 0;
    std::vector<btManifoldPoint> points;
};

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
    world_ = std::make_unique<StatefulWorld>(dispatcher_.get(), broadphase_.get(), solver_.get(),
                                             config_.get());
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

int BulletWorld::collider_index(const btCollisionObject* object) const {
    for (size_t i = 0; i < colliders_.size(); ++i) {
        if (colliders_[i].get() == object) return static_cast<int>(i);
    }
    throw std::logic_error("contact manifold on an object of another world");
}

void BulletWorld::save_state(StateWriter& out, bool with_contacts) const {
    out.put(kWorldTag);
    out.put(static_cast<int32_t>(robot_->getNumLinks()));
    out.put(static_cast<int32_t>(robot_->getNumDofs()));
    out.put(static_cast<int32_t>(colliders_.size()));
    out.put_vector(robot_->getBasePos());
    out.put_quaternion(robot_->getWorldToBaseRot());
    const btScalar* vel = robot_->getVelocityVector();
    for (int i = 0; i < 6 + robot_->getNumDofs(); ++i) out.put(static_cast<double>(vel[i]));
    for (int i = 0; i < robot_->getNumLinks(); ++i) {
        if (robot_->getLink(i).m_dofCount == 1)
            out.put(static_cast<double>(robot_->getJointPos(i)));
    }
    out.put(static_cast<double>(static_cast<const StatefulWorld&>(*world_).local_time()));

    btCollisionDispatcher* dispatcher = dispatcher_.get();
    const int n = with_contacts ? dispatcher->getNumManifolds() : 0;
    out.put(static_cast<int32_t>(n));
    for (int i = 0; i < n; ++i) {
        const btPersistentManifold* m = dispatcher->getManifoldByIndexInternal(i);
        out.put(static_cast<int32_t>(collider_index(m->getBody0())));
        out.put(static_cast<int32_t>(collider_index(m->getBody1())));
        out.put(static_cast<double>(m->getContactBreakingThreshold()));
        out.put(static_cast<double>(m->getContactProcessingThreshold()));
        out.put(static_cast<int32_t>(m->m_companionIdA));
        out.put(static_cast<int32_t>(m->m_companionIdB));
        out.put(static_cast<int32_t>(m->getNumContacts()));
        for (int k = 0; k < m->getNumContacts(); ++k) put_point(out, m->getContactPoint(k));
    }
}

void BulletWorld::load_state(StateReader& in) {
    // Parse and check everything first.
    if (in.get<uint32_t>() != kWorldTag) in.fail("corrupt physics section");
    const int n_links = robot_->getNumLinks(), n_dofs = robot_->getNumDofs();
    const int n_colliders = static_cast<int>(colliders_.size());
    if (in.get<int32_t>() != n_links || in.get<int32_t>() != n_dofs ||
        in.get<int32_t>() != n_colliders) {
        in.fail("state of another robot (link, dof or collider count differs)");
    }
    const btVector3 base_pos = in.get_vector();
    const btQuaternion base_rot = in.get_quaternion();
    std::vector<double> vel(6 + n_dofs), pos;
    for (double& v : vel) v = in.get<double>();
    for (int i = 0; i < n_links; ++i) {
        if (robot_->getLink(i).m_dofCount == 1) pos.push_back(in.get<double>());
    }
    const double local_time = in.get<double>();
    const int n_manifolds = in.get_int(0, kMaxManifolds, "manifold count");
    std::vector<SavedManifold> saved(n_manifolds);
    for (SavedManifold& m : saved) {
        m.body0 = in.get_int(0, n_colliders - 1, "manifold body");
        m.body1 = in.get_int(0, n_colliders - 1, "manifold body");
        m.breaking_threshold = in.get<double>();
        m.processing_threshold = in.get<double>();
        m.companion_a = in.get<int32_t>();
        m.companion_b = in.get<int32_t>();
        const int n_points = in.get_int(0, MANIFOLD_CACHE_SIZE, "contact point count");
        for (int k = 0; k < n_points; ++k) m.points.push_back(get_point(in));
    }
    in.expect_end();

    // The bodies: set exactly (no conversion through matrices), then the link and collider
    // transforms derived from them, as a step leaves them.
    robot_->setBasePos(base_pos);
    robot_->setWorldToBaseRot(base_rot);
    robot_->setBaseOmega(btVector3(vel[0], vel[1], vel[2]));
    robot_->setBaseVel(btVector3(vel[3], vel[4], vel[5]));
    for (int i = 0, k = 0; i < n_links; ++i) {
        const btMultibodyLink& link = robot_->getLink(i);
        if (link.m_dofCount != 1) continue;
        robot_->setJointPos(i, pos[k++]);
        robot_->setJointVel(i, vel[6 + link.m_dofOffset]);
    }
    robot_->clearForcesAndTorques();
    robot_->clearConstraintForces();
    robot_->forwardKinematics(scratch_q_, scratch_m_);
    robot_->updateCollisionObjectWorldTransforms(scratch_q_, scratch_m_);
    static_cast<StatefulWorld&>(*world_).set_local_time(local_time);

    // The contact manifolds: let collision detection create the pairs, algorithms and manifolds
    // this world would have (the robot-floor pairs, which persist), then put them in the saved
    // dispatcher order (the solver visits manifolds in that order) and overwrite their contents.
    world_->updateAabbs();
    world_->computeOverlappingPairs();
    dispatcher_->dispatchAllCollisionPairs(broadphase_->getOverlappingPairCache(),
                                           world_->getDispatchInfo(), dispatcher_.get());
    const int n_have = dispatcher_->getNumManifolds();
    btPersistentManifold** array = dispatcher_->getInternalManifoldPointer();
    std::vector<btPersistentManifold*> have(array, array + n_have), order;
    std::vector<bool> used(n_have, false);
    for (const SavedManifold& m : saved) {
        int found = -1;
        for (int j = 0; j < n_have && found < 0; ++j) {
            if (!used[j] && collider_index(have[j]->getBody0()) == m.body0 &&
                collider_index(have[j]->getBody1()) == m.body1) {
                found = j;
            }
        }
        if (found < 0) {
            throw std::runtime_error("physics state: no contact manifold between colliders " +
                                     std::to_string(m.body0) + " and " + std::to_string(m.body1) +
                                     " in this world");
        }
        used[found] = true;
        order.push_back(have[found]);
    }
    for (int j = 0; j < n_have; ++j) {
        if (!used[j]) {
            have[j]->clearManifold();  // not in the saved world (yet): no points
            order.push_back(have[j]);
        }
    }
    for (int i = 0; i < n_have; ++i) {
        array[i] = order[i];
        array[i]->m_index1a = i;
    }
    for (int i = 0; i < n_manifolds; ++i) {
        btPersistentManifold* m = array[i];
        const SavedManifold& s = saved[i];
        m->setContactBreakingThreshold(s.breaking_threshold);
        m->setContactProcessingThreshold(s.processing_threshold);
        m->m_companionIdA = s.companion_a;
        m->m_companionIdB = s.companion_b;
        m->setNumContacts(static_cast<int>(s.points.size()));
        for (size_t k = 0; k < s.points.size(); ++k) {
            m->getContactPoint(static_cast<int>(k)) = s.points[k];
        }
    }
}

}  // namespace acerac::envs::bullet
