// Reads a robot from an MJCF subset and turns it into the link list PyBullet's MJCF importer
// builds (massless helper links per joint, COM from the last fromto geom, 1000 kg/m^3, box
// inertia). The env code builds the btMultiBody from this description (bullet_world.h).
#pragma once

#include <LinearMath/btTransform.h>
#include <LinearMath/btVector3.h>

#include <memory>
#include <string>
#include <vector>

class btCollisionShape;

namespace acerac::envs::bullet {

enum class GeomType {
    kCapsuleFromTo,  // btMultiSphereShape of two spheres at `from` and `to`
    kCapsule,        // btCapsuleShapeZ placed at `frame`
    kSphere,         // btSphereShape placed at `frame`
};

struct GeomSpec {
    GeomType type = GeomType::kSphere;
    double radius = 0.0;
    double half_length = 0.0;  // kCapsule: half the cylinder height (MJCF size[1])
    btVector3 from{0, 0, 0};   // kCapsuleFromTo: endpoints in the body frame
    btVector3 to{0, 0, 0};
    btTransform frame = btTransform::getIdentity();  // kCapsule, kSphere: geom frame in body frame
};

enum class JointType { kFixed, kRevolute, kPrismatic };

// One btMultiBody link (or the base). Frames are world-aligned at zero configuration.
struct LinkSpec {
    std::string name;        // body name; helper links get PyBullet's "link<model>_<n>"
    std::string joint_name;  // joint to the parent ("jointfix_..." for fixed joints)
    JointType joint = JointType::kFixed;
    int parent = -1;          // link index of the parent, -1 = base
    btVector3 axis{0, 0, 0};  // unnormalised, exactly as in the file
    bool limited = false;
    double lower = 0.0, upper = 0.0;  // radians (or metres), float32 arithmetic as PyBullet
    btVector3 parent_com_to_pivot{0, 0, 0};
    btVector3 pivot_to_com{0, 0, 0};  // = centre of mass in the body frame
    double mass = 0.0;
    btVector3 inertia{0, 0, 0};
    std::vector<GeomSpec> geoms;  // empty for helper links (empty-compound collider)
    int collision_group = 1;      // helper defaults: Bullet's DefaultFilter / AllFilter
    int collision_mask = -1;
    double friction = 0.5;  // btCollisionObject default, kept by PyBullet for helper links
};

struct RobotModel {
    std::string file;
    std::string model_name;
    bool fixed_base = false;  // a top-level body with joints hangs from a massless fixed base
    btVector3 base_position{0, 0, 0};
    LinkSpec base;                // joint fields unused
    std::vector<LinkSpec> links;  // PyBullet link order (depth-first pre-order)

    // Link index of a link by name (-1 for the base); throws std::runtime_error if unknown.
    int link_index(const std::string& name) const;
};

// Parses `path`; throws std::runtime_error naming the file and the offending element.
RobotModel load_robot_file(const std::string& path);
// Same, from text (`name` is used in error messages).
RobotModel load_robot_text(const std::string& xml, const std::string& name);

// Creates the collision shape PyBullet's importer gives a link: a btCompoundShape of the geoms
// (child transform = COM frame^-1 * geom frame), unwrapped when it holds a single child with an
// identity transform. Every created shape (children too) is appended to `owned`.
btCollisionShape* make_link_shape(const LinkSpec& link,
                                  std::vector<std::unique_ptr<btCollisionShape>>& owned);

// Directory of the robot files shipped with the project (ACERAC_ROBOT_DIR overrides it).
std::string robot_dir();

}  // namespace acerac::envs::bullet
