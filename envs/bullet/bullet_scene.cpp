// LocomotionEnv::describe_scene: the robot's collision shapes, read from the colliders Bullet
// simulates, at their current world transforms.
#include <BulletCollision/CollisionDispatch/btCollisionObject.h>
#include <BulletCollision/CollisionShapes/btBoxShape.h>
#include <BulletCollision/CollisionShapes/btCapsuleShape.h>
#include <BulletCollision/CollisionShapes/btCompoundShape.h>
#include <BulletCollision/CollisionShapes/btCylinderShape.h>
#include <BulletCollision/CollisionShapes/btMultiSphereShape.h>
#include <BulletCollision/CollisionShapes/btSphereShape.h>
#include <BulletDynamics/Featherstone/btMultiBody.h>

#include <cmath>

#include "acerac/core/env/scene.h"
#include "envs/bullet/locomotion_env.h"

namespace acerac::envs::bullet {
namespace {

// Colours: the torso stands out; each limb (subtree below the torso) has its own hue, darker
// link by link towards its tip, so left and right legs and the joints between links show.
constexpr Colour kTorsoColour{0.93f, 0.55f, 0.15f};
constexpr Colour kLimbColours[] = {
    {0.25f, 0.45f, 0.85f}, {0.30f, 0.70f, 0.35f}, {0.62f, 0.38f, 0.78f}, {0.85f, 0.30f, 0.40f}};

Colour limb_colour(int limb, int depth) {
    if (limb < 0) return kTorsoColour;
    const Colour c = kLimbColours[limb % 4];
    const float shade = std::pow(0.82f, static_cast<float>(depth));
    return {c.r * shade, c.g * shade, c.b * shade};
}

// A rotation whose local z axis is the unit vector u.
btMatrix3x3 z_to(const btVector3& u) {
    const btVector3 helper = std::fabs(u.x()) < 0.9 ? btVector3(1, 0, 0) : btVector3(0, 1, 0);
    const btVector3 a = helper.cross(u).normalized();
    const btVector3 b = u.cross(a);
    return btMatrix3x3(a.x(), b.x(), u.x(), a.y(), b.y(), u.y(), a.z(), b.z(), u.z());
}

btVector3 axis_vector(int axis) {
    btVector3 v(0, 0, 0);
    v[axis] = 1;
    return v;
}

void set_pose(SceneShape& s, const btTransform& t) {
    const btMatrix3x3& m = t.getBasis();
    for (int r = 0; r < 3; ++r) {
        s.position[r] = t.getOrigin()[r];
        for (int c = 0; c < 3; ++c) s.rotation[r * 3 + c] = m[r][c];
    }
}

void add_shape(const btCollisionShape* shape, const btTransform& t, const SceneShape& style,
               std::vector<SceneShape>& out) {
    SceneShape s = style;
    switch (shape->getShapeType()) {
        case COMPOUND_SHAPE_PROXYTYPE: {
            const auto* compound = static_cast<const btCompoundShape*>(shape);
            for (int i = 0; i < compound->getNumChildShapes(); ++i) {
                add_shape(compound->getChildShape(i), t * compound->getChildTransform(i), style,
                          out);
            }
            return;
        }
        case MULTI_SPHERE_SHAPE_PROXYTYPE: {
            // The loader's from-to capsule is two equal spheres; anything else, sphere by sphere.
            const auto* m = static_cast<const btMultiSphereShape*>(shape);
            const int n = m->getSphereCount();
            if (n == 2 && m->getSphereRadius(0) == m->getSphereRadius(1)) {
                const btVector3 p0 = m->getSpherePosition(0), p1 = m->getSpherePosition(1);
                const btVector3 d = p1 - p0;
                if (d.length() > 1e-12) {
                    s.kind = ShapeKind::kCapsule;
                    s.radius = m->getSphereRadius(0);
                    s.half_length = 0.5 * d.length();
                    set_pose(s, t * btTransform(z_to(d.normalized()), 0.5 * (p0 + p1)));
                    out.push_back(s);
                    return;
                }
            }
            for (int i = 0; i < n; ++i) {
                s.kind = ShapeKind::kSphere;
                s.radius = m->getSphereRadius(i);
                set_pose(s, t * btTransform(btMatrix3x3::getIdentity(), m->getSpherePosition(i)));
                out.push_back(s);
            }
            return;
        }
        case CAPSULE_SHAPE_PROXYTYPE: {
            const auto* c = static_cast<const btCapsuleShape*>(shape);
            s.kind = ShapeKind::kCapsule;
            s.radius = c->getRadius();
            s.half_length = c->getHalfHeight();
            set_pose(s, t * btTransform(z_to(axis_vector(c->getUpAxis())), btVector3(0, 0, 0)));
            break;
        }
        case CYLINDER_SHAPE_PROXYTYPE: {
            const auto* c = static_cast<const btCylinderShape*>(shape);
            s.kind = ShapeKind::kCylinder;
            s.radius = c->getRadius();
            s.half_length = c->getHalfExtentsWithMargin()[c->getUpAxis()];
            set_pose(s, t * btTransform(z_to(axis_vector(c->getUpAxis())), btVector3(0, 0, 0)));
            break;
        }
        case SPHERE_SHAPE_PROXYTYPE:
            s.kind = ShapeKind::kSphere;
            s.radius = static_cast<const btSphereShape*>(shape)->getRadius();
            set_pose(s, t);
            break;
        case BOX_SHAPE_PROXYTYPE: {
            const btVector3 h = static_cast<const btBoxShape*>(shape)->getHalfExtentsWithMargin();
            s.kind = ShapeKind::kBox;
            s.half_extents = {{h.x(), h.y(), h.z()}};
            set_pose(s, t);
            break;
        }
        default:
            return;  // nothing a robot here uses
    }
    out.push_back(s);
}

}  // namespace

bool LocomotionEnv::describe_scene(Scene& scene) const {
    const btMultiBody* robot = world_->robot();
    const int n = robot->getNumLinks();
    scene.view = Scene::View::kTracking;
    scene.shapes.clear();
    for (int link = -1; link < n; ++link) {
        // Limb: the child of the torso this link descends from (-1: the torso or above it);
        // depth: how many links with shapes lie between that child and this link.
        int limb_root = -1, depth = 0;
        for (int l = link; l >= 0 && l != torso_link_; l = robot->getParent(l)) {
            if (robot->getParent(l) == torso_link_) limb_root = l;
            if (!world_->model().links[l].geoms.empty()) ++depth;
        }
        int limb = -1;
        if (limb_root >= 0) {
            // Limbs are numbered in link order of the torso's children.
            limb = 0;
            for (int l = 0; l < limb_root; ++l) limb += robot->getParent(l) == torso_link_;
        }
        SceneShape style;
        style.colour = limb_colour(limb, depth > 0 ? depth - 1 : 0);
        style.part = link;
        const btCollisionObject* collider = world_->collider(link);
        add_shape(collider->getCollisionShape(), collider->getWorldTransform(), style,
                  scene.shapes);
    }
    const btVector3 torso = world_->link_position(torso_link_);
    scene.focus = {{torso.x(), torso.y(), torso.z()}};
    return true;
}

}  // namespace acerac::envs::bullet
