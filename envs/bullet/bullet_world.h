// A Bullet world set up as PyBullet sets up its locomotion scenes: solver settings, the stadium
// floor, and one robot built from a RobotModel the way PyBullet's importer builds it (helper
// links, empty-compound colliders, joint limits, zero-force default motors).
#pragma once

#include <BulletCollision/BroadphaseCollision/btOverlappingPairCache.h>
#include <LinearMath/btAlignedObjectArray.h>
#include <LinearMath/btQuaternion.h>
#include <LinearMath/btVector3.h>

#include <memory>
#include <vector>

#include "envs/bullet/mjcf_loader.h"

class btBroadphaseInterface;
class btCollisionDispatcher;
class btCollisionObject;
class btCollisionShape;
class btDefaultCollisionConfiguration;
class btHashedOverlappingPairCache;
class btMultiBody;
class btMultiBodyConstraint;
class btMultiBodyConstraintSolver;
class btMultiBodyDynamicsWorld;
class btMultiBodyLinkCollider;

namespace acerac::envs::bullet {

class StateReader;
class StateWriter;

// PyBullet's pair filter: a pair passes if either proxy's group meets the other's mask (Bullet's
// own rule requires both).
struct OrCollisionFilter : public btOverlapFilterCallback {
    bool needBroadphaseCollision(btBroadphaseProxy* a, btBroadphaseProxy* b) const override {
        return (a->m_collisionFilterGroup & b->m_collisionFilterMask) != 0 ||
               (b->m_collisionFilterGroup & a->m_collisionFilterMask) != 0;
    }
};

class BulletWorld {
  public:
    // Friction the stadium floor gets after loading (scene_stadium.py), and its restitution.
    static constexpr double kFloorFriction = 0.8;
    static constexpr double kFloorRestitution = 0.5;
    static constexpr double kGravity = -9.8;

    explicit BulletWorld(const RobotModel& model);
    ~BulletWorld();
    BulletWorld(const BulletWorld&) = delete;
    BulletWorld& operator=(const BulletWorld&) = delete;

    // One control step: the joint forces set before it act on all `substeps` fixed substeps.
    void step(double dt, int substeps);

    // Root at its initial pose, every joint at 0 with zero velocity, then `positions[k]` on link
    // `links[k]`; transforms and colliders are updated, no physics step is taken.
    void reset_state(const std::vector<int>& links, const double* positions);

    btMultiBody* robot() { return robot_; }
    const btMultiBody* robot() const { return robot_; }
    const RobotModel& model() const { return model_; }
    // Collider of a robot link (-1: base).
    const btCollisionObject* collider(int link) const;
    // Whether the contact manifolds hold any point between the link and the floor.
    bool touches_floor(int link) const;

    // World-frame COM position, orientation and linear velocity of a link (-1: base), as
    // PyBullet's getLinkState / getBasePositionAndOrientation report them.
    btVector3 link_position(int link) const;
    btQuaternion link_orientation(int link) const;
    btVector3 link_linear_velocity(int link);

    // The dynamic state later steps depend on: the robot's base pose and velocity, joint
    // positions and velocities, the world's substep time accumulator and (with_contacts) every
    // persistent contact manifold in the dispatcher's order, with all point data (local and world
    // points, warm-start impulses, friction directions, lifetimes, ...).
    void save_state(StateWriter& out, bool with_contacts = true) const;
    // Restores what save_state wrote, reading `in` to its end. Everything is parsed and checked
    // before anything changes (except that a saved manifold this world cannot hold is found only
    // after the bodies are set); throws std::runtime_error on malformed bytes or another robot.
    void load_state(StateReader& in);

  private:
    void build_floor();
    void build_robot();
    int collider_index(const btCollisionObject* object) const;

    RobotModel model_;
    OrCollisionFilter filter_;
    std::unique_ptr<btDefaultCollisionConfiguration> config_;
    std::unique_ptr<btCollisionDispatcher> dispatcher_;
    std::unique_ptr<btHashedOverlappingPairCache> pair_cache_;
    std::unique_ptr<btBroadphaseInterface> broadphase_;
    std::unique_ptr<btMultiBodyConstraintSolver> solver_;
    std::vector<std::unique_ptr<btCollisionShape>> shapes_;
    std::vector<std::unique_ptr<btMultiBodyLinkCollider>> colliders_;
    std::vector<std::unique_ptr<btMultiBodyConstraint>> constraints_;
    std::unique_ptr<btMultiBody> floor_body_;
    std::unique_ptr<btMultiBody> robot_body_;
    // Declared last so it is destroyed first, while everything it references still exists.
    std::unique_ptr<btMultiBodyDynamicsWorld> world_;

    btMultiBody* robot_ = nullptr;
    btMultiBodyLinkCollider* floor_collider_ = nullptr;
    btAlignedObjectArray<btQuaternion> scratch_q_;
    btAlignedObjectArray<btVector3> scratch_m_;
    std::vector<btVector3> scratch_omega_, scratch_vel_;
};

}  // namespace acerac::envs::bullet
