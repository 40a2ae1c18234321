#include "envs/bullet/mjcf_loader.h"

#include <BulletCollision/CollisionShapes/btCapsuleShape.h>
#include <BulletCollision/CollisionShapes/btCompoundShape.h>
#include <BulletCollision/CollisionShapes/btMultiSphereShape.h>
#include <BulletCollision/CollisionShapes/btSphereShape.h>
#include <tinyxml2.h>

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <stdexcept>

#include "acerac/core/base/install_dirs.h"

#ifndef ACERAC_BULLET_ROBOT_DIR
#define ACERAC_BULLET_ROBOT_DIR "envs/bullet/robots"
#endif

namespace acerac::envs::bullet {
namespace {

using tinyxml2::XMLElement;

// MuJoCo attributes PyBullet's importer ignores; accepted so the files can read like the
// MuJoCo originals, without effect.
const std::set<std::string> kIgnoredJointAttrs = {
    "armature",    "damping",      "stiffness", "ref",  "margin",   "solimplimit",
    "solreflimit", "frictionloss", "class",     "user", "springref"};
const std::set<std::string> kIgnoredGeomAttrs = {
    "density", "margin", "rgba",  "material", "condim", "solimp",   "solref",
    "class",   "user",   "group", "solmix",   "gap",    "priority", "mass"};
const std::set<std::string> kIgnoredTopLevel = {"option", "size",   "custom",   "actuator",
                                                "asset",  "visual", "contact",  "equality",
                                                "tendon", "sensor", "keyframe", "statistic"};

class Parser {
  public:
    explicit Parser(std::string file) : file_(std::move(file)) {}

    RobotModel parse(const std::string& xml) {
        tinyxml2::XMLDocument doc;
        if (doc.Parse(xml.c_str(), xml.size()) != tinyxml2::XML_SUCCESS) {
            throw std::runtime_error(file_ + ": not well-formed XML: " + doc.ErrorStr());
        }
        const XMLElement* root = doc.RootElement();
        if (!root || std::strcmp(root->Name(), "mujoco") != 0) {
            fail(root, "root element must be <mujoco>");
        }
        model_.file = file_;
        const char* model = root->Attribute("model");
        model_.model_name = model ? model : "robot";

        const XMLElement* worldbody = nullptr;
        for (const XMLElement* e = root->FirstChildElement(); e; e = e->NextSiblingElement()) {
            const std::string n = e->Name();
            if (n == "compiler") {
                parse_compiler(e);
            } else if (n == "default") {
                parse_default(e);
            } else if (n == "worldbody") {
                if (worldbody) fail(e, "more than one <worldbody>");
                worldbody = e;
            } else if (!kIgnoredTopLevel.count(n)) {
                fail(e, "unknown element");
            }
        }
        if (!worldbody) fail(root, "no <worldbody>");
        const XMLElement* top = nullptr;
        for (const XMLElement* e = worldbody->FirstChildElement(); e; e = e->NextSiblingElement()) {
            const std::string n = e->Name();
            if (n == "body") {
                if (top) fail(e, "only one top-level <body> (the robot) is supported");
                top = e;
            } else if (n != "light" && n != "camera") {
                fail(e, "unsupported element in <worldbody>");
            }
        }
        if (!top) fail(worldbody, "no <body>");
        parse_body(top, kNoParent, btVector3(0, 0, 0));
        return std::move(model_);
    }

  private:
    static constexpr int kNoParent = -2;

    [[noreturn]] void fail(const XMLElement* e, const std::string& msg) const {
        std::ostringstream s;
        s << file_;
        if (e) {
            s << ":" << e->GetLineNum() << ": <" << e->Name();
            if (const char* name = e->Attribute("name")) s << " name=\"" << name << "\"";
            s << ">";
        }
        s << ": " << msg;
        // One line whatever the file holds: attribute values may contain newlines.
        std::string text = s.str();
        for (char& c : text)
            if (static_cast<unsigned char>(c) < 32) c = ' ';
        throw std::runtime_error(text);
    }

    // Attribute of `e`, else the <default> value for its tag, else nullptr.
    const char* attr(const XMLElement* e, const char* key) const {
        if (const char* v = e->Attribute(key)) return v;
        auto d = defaults_.find(e->Name());
        if (d == defaults_.end()) return nullptr;
        auto it = d->second.find(key);
        return it == d->second.end() ? nullptr : it->second.c_str();
    }

    // Numbers are read as 32-bit floats, as PyBullet's importer does; strtof keeps the rounding
    // out of reach of constant folding.
    std::vector<float> floats(const XMLElement* e, const char* key, const char* text) const {
        std::vector<float> out;
        const char* p = text;
        while (true) {
            while (*p == ' ' || *p == '\t' || *p == '\n' || *p == '\r') ++p;
            if (!*p) break;
            char* end = nullptr;
            errno = 0;
            const float v = std::strtof(p, &end);
            if (end == p || errno == ERANGE || !std::isfinite(v)) {
                fail(e, std::string("attribute ") + key + "=\"" + text + "\" is not a number list");
            }
            out.push_back(v);
            p = end;
        }
        return out;
    }

    std::vector<float> floats_n(const XMLElement* e, const char* key, size_t n_min, size_t n_max,
                                bool required) const {
        const char* text = attr(e, key);
        if (!text) {
            if (required) fail(e, std::string("missing attribute ") + key);
            return {};
        }
        std::vector<float> v = floats(e, key, text);
        if (v.size() < n_min || v.size() > n_max) {
            std::ostringstream s;
            s << "attribute " << key << "=\"" << text << "\" needs " << n_min;
            if (n_max != n_min) s << ".." << n_max;
            s << " numbers";
            fail(e, s.str());
        }
        return v;
    }

    btVector3 vec3(const XMLElement* e, const char* key, const btVector3& def) const {
        std::vector<float> v = floats_n(e, key, 3, 3, false);
        if (v.empty()) return def;
        return btVector3(v[0], v[1], v[2]);
    }

    bool boolean(const XMLElement* e, const char* key, bool def) const {
        const char* v = attr(e, key);
        if (!v) return def;
        if (std::strcmp(v, "true") == 0) return true;
        if (std::strcmp(v, "false") == 0) return false;
        fail(e, std::string("attribute ") + key + "=\"" + v + "\" must be true or false");
    }

    int integer(const XMLElement* e, const char* key, int def) const {
        const char* v = attr(e, key);
        if (!v) return def;
        char* end = nullptr;
        const long x = std::strtol(v, &end, 10);
        if (end == v || *end) fail(e, std::string("attribute ") + key + " must be an integer");
        return static_cast<int>(x);
    }

    void check_attrs(const XMLElement* e, const std::set<std::string>& known,
                     const std::set<std::string>& ignored) const {
        for (const tinyxml2::XMLAttribute* a = e->FirstAttribute(); a; a = a->Next()) {
            if (!known.count(a->Name()) && !ignored.count(a->Name())) {
                fail(e, std::string("unsupported attribute ") + a->Name());
            }
        }
    }

    void parse_compiler(const XMLElement* e) {
        check_attrs(e, {"angle", "coordinate", "inertiafromgeom"}, {"settotalmass"});
        if (const char* a = e->Attribute("angle")) {
            if (std::strcmp(a, "degree") == 0) {
                degrees_ = true;
            } else if (std::strcmp(a, "radian") == 0) {
                degrees_ = false;
            } else {
                fail(e, "angle must be degree or radian");
            }
        }
        if (const char* c = e->Attribute("coordinate")) {
            if (std::strcmp(c, "global") == 0) {
                global_ = true;
            } else if (std::strcmp(c, "local") != 0) {
                fail(e, "coordinate must be local or global");
            }
        }
        if (const char* i = e->Attribute("inertiafromgeom")) {
            if (std::strcmp(i, "true") != 0) fail(e, "only inertiafromgeom=\"true\" is supported");
        }
    }

    void parse_default(const XMLElement* e) {
        for (const XMLElement* c = e->FirstChildElement(); c; c = c->NextSiblingElement()) {
            const std::string n = c->Name();
            if (n == "default") fail(c, "nested default classes are not supported");
            auto& map = defaults_[n];
            for (const tinyxml2::XMLAttribute* a = c->FirstAttribute(); a; a = a->Next()) {
                map[a->Name()] = a->Value();
            }
        }
    }

    // Hinge limits in degrees are converted in 32-bit float arithmetic (PyBullet's B3_PI is a
    // float); volatile keeps GCC from evaluating it in double.
    double angle_to_radians(float value) const {
        if (!degrees_) return value;
        volatile float pi = 3.14159265358979323846f;
        volatile float product = value * pi;
        volatile float radians = product / 180.0f;
        return radians;
    }

    struct BodyGeoms {
        std::vector<GeomSpec> geoms;
        btVector3 com{0, 0, 0};
        double volume = 0.0;
        bool has_geom_collision = false;
        int group = 1, mask = -1;
        double friction = -1.0;
    };

    void parse_geom(const XMLElement* e, BodyGeoms& out) const {
        for (const char* k : {"quat", "euler", "xyaxes", "zaxis"}) {
            if (e->Attribute(k)) fail(e, std::string("geom rotation (") + k + ") is not supported");
        }
        check_attrs(e,
                    {"name", "type", "size", "fromto", "pos", "axisangle", "contype", "conaffinity",
                     "friction"},
                    kIgnoredGeomAttrs);
        const char* type_c = attr(e, "type");
        const std::string type = type_c ? type_c : "sphere";
        GeomSpec g;
        std::vector<float> from_to = floats_n(e, "fromto", 6, 6, false);
        if (type == "capsule") {
            std::vector<float> size = floats_n(e, "size", 1, 3, true);
            g.radius = size[0];
            const double pi = M_PI;
            const double r = g.radius;
            // One running total, sphere part then cylinder part, as PyBullet accumulates it
            // (the order shows in the last bit of the mass).
            out.volume += 4.0 / 3.0 * pi * r * r * r;
            if (!from_to.empty()) {
                if (e->Attribute("pos") || e->Attribute("axisangle")) {
                    fail(e, "fromto cannot be combined with pos or axisangle");
                }
                g.type = GeomType::kCapsuleFromTo;
                g.from = btVector3(from_to[0], from_to[1], from_to[2]);
                g.to = btVector3(from_to[3], from_to[4], from_to[5]);
                const double length = (g.to - g.from).length();
                out.volume += pi * r * r * length;
                out.com = (g.from + g.to) * btScalar(0.5);
            } else {
                if (size.size() < 2)
                    fail(e, "a capsule without fromto needs size=\"radius half-length\"");
                g.type = GeomType::kCapsule;
                g.half_length = size[1];
                out.volume += pi * r * r * (2.0 * g.half_length);
                g.frame = placement(e);
                out.com = btVector3(0, 0, 0);
            }
        } else if (type == "sphere") {
            if (!from_to.empty()) fail(e, "a sphere cannot have fromto");
            std::vector<float> size = floats_n(e, "size", 1, 3, true);
            g.type = GeomType::kSphere;
            g.radius = size[0];
            const double r = g.radius;
            out.volume += 4.0 / 3.0 * M_PI * r * r * r;
            g.frame = placement(e);
            out.com = btVector3(0, 0, 0);
        } else {
            fail(e, "geom type \"" + type + "\" is not supported (capsule, sphere)");
        }
        if (g.radius <= 0) fail(e, "geom radius must be positive");
        out.geoms.push_back(g);
        // MJCF contype -> collision group, conaffinity -> mask (defaults 1, 1); last geom wins.
        out.group = integer(e, "contype", 1);
        out.mask = integer(e, "conaffinity", 1);
        out.has_geom_collision = true;
        if (attr(e, "friction")) {
            std::vector<float> f = floats_n(e, "friction", 1, 3, true);
            out.friction = f[0];
        }
    }

    btTransform placement(const XMLElement* e) const {
        btTransform t = btTransform::getIdentity();
        t.setOrigin(vec3(e, "pos", btVector3(0, 0, 0)));
        std::vector<float> aa = floats_n(e, "axisangle", 4, 4, false);
        if (!aa.empty()) {
            // PyBullet never converts axisangle to radians; refuse the ambiguous case.
            if (degrees_) fail(e, "axisangle is only supported with angle=\"radian\"");
            const btVector3 axis(aa[0], aa[1], aa[2]);
            if (axis.length2() == 0) fail(e, "axisangle axis has zero length");
            t.setRotation(btQuaternion(axis, btScalar(aa[3])));
        }
        return t;
    }

    struct JointInfo {
        const XMLElement* element;
        std::string name;
        JointType type;
        btVector3 pos, axis;
        bool limited;
        double lower, upper;
    };

    JointInfo parse_joint(const XMLElement* e) const {
        check_attrs(e, {"name", "type", "pos", "axis", "range", "limited"}, kIgnoredJointAttrs);
        JointInfo j;
        j.element = e;
        const char* name = e->Attribute("name");
        if (!name || !*name) fail(e, "joint needs a name");
        j.name = name;
        const char* type_c = attr(e, "type");
        const std::string type = type_c ? type_c : "hinge";
        if (type == "hinge") {
            j.type = JointType::kRevolute;
        } else if (type == "slide") {
            j.type = JointType::kPrismatic;
        } else {
            fail(e, "joint type \"" + type + "\" is not supported (hinge, slide)");
        }
        j.pos = vec3(e, "pos", btVector3(0, 0, 0));
        j.axis = vec3(e, "axis", btVector3(0, 0, 1));
        if (j.axis.length2() == 0) fail(e, "joint axis has zero length");
        j.limited = boolean(e, "limited", false);
        j.lower = j.upper = 0.0;
        if (j.limited) {
            std::vector<float> range = floats_n(e, "range", 2, 2, false);
            if (range.empty()) fail(e, "limited joint needs range=\"lower upper\"");
            if (range[0] > range[1]) fail(e, "range lower bound exceeds upper bound");
            const bool angular = j.type == JointType::kRevolute;
            j.lower = angular ? angle_to_radians(range[0]) : range[0];
            j.upper = angular ? angle_to_radians(range[1]) : range[1];
        }
        return j;
    }

    std::string next_link_name() { return "link0_" + std::to_string(++link_counter_); }

    int add_link(LinkSpec link) {
        model_.links.push_back(std::move(link));
        return static_cast<int>(model_.links.size()) - 1;
    }

    // `parent`: link index of the parent body's link (-1 base, kNoParent for the top body);
    // `parent_com`: its centre of mass in its body frame.
    void parse_body(const XMLElement* e, int parent, const btVector3& parent_com) {
        for (const char* k : {"quat", "euler", "axisangle", "xyaxes", "zaxis"}) {
            if (e->Attribute(k)) fail(e, std::string("body rotation (") + k + ") is not supported");
        }
        check_attrs(e, {"name", "pos"}, {"childclass"});
        const char* name_c = e->Attribute("name");
        if (!name_c || !*name_c) fail(e, "body needs a name");
        const std::string name = name_c;
        // Global coordinates: joint and geom numbers are world numbers, which equal body-frame
        // numbers only if bodies have no pos (as in PyBullet's hopper/walker2d files).
        if (global_ && e->Attribute("pos")) {
            fail(e, "body pos is not supported with coordinate=\"global\"");
        }
        const btVector3 body_pos = vec3(e, "pos", btVector3(0, 0, 0));

        std::vector<JointInfo> joints;
        BodyGeoms geoms;
        bool mass_given = false;
        double given_mass = 0.0;
        std::vector<const XMLElement*> children;
        for (const XMLElement* c = e->FirstChildElement(); c; c = c->NextSiblingElement()) {
            const std::string n = c->Name();
            if (n == "joint") {
                joints.push_back(parse_joint(c));
            } else if (n == "geom") {
                parse_geom(c, geoms);
            } else if (n == "inertial") {
                std::vector<float> m = floats_n(c, "mass", 1, 1, true);
                if (!(m[0] >= 0)) fail(c, "mass must be non-negative");
                mass_given = true;
                given_mass = m[0];
            } else if (n == "body") {
                children.push_back(c);
            } else if (n != "site" && n != "camera" && n != "light") {
                fail(c, "unsupported element in <body>");
            }
        }
        for (const JointInfo& j : joints) {
            if (!joint_names_.insert(j.name).second) fail(j.element, "duplicate joint name");
        }
        if (!link_names_.insert(name).second) fail(e, "duplicate body name");

        LinkSpec body;
        body.name = name;
        body.geoms = geoms.geoms;
        body.pivot_to_com = geoms.com;
        // PyBullet ignores MJCF density: always 1000 kg/m^3 unless <inertial mass> is given.
        body.mass = mass_given ? given_mass : geoms.volume * 1000.0;
        if (geoms.has_geom_collision) {
            body.collision_group = geoms.group;
            body.collision_mask = geoms.mask;
        }
        body.friction = geoms.friction >= 0 ? geoms.friction : kDefaultFriction;
        body.inertia = compute_inertia(body);

        int attach_parent = parent;
        btVector3 attach_com = parent_com;
        btVector3 offset = body_pos;  // body frame origin relative to the attach parent's frame
        if (parent == kNoParent) {
            if (joints.empty()) {
                // Floating base: the body itself.
                model_.fixed_base = false;
                model_.base = body;
                model_.base.joint_name.clear();
                model_.base_position = body_pos + geoms.com;
                ++link_counter_;
                for (const XMLElement* c : children) parse_body(c, -1, geoms.com);
                return;
            }
            // Massless fixed base at the world origin carrying the root joints.
            model_.fixed_base = true;
            model_.base = LinkSpec();
            model_.base.name = next_link_name();
            model_.base.collision_group = 2;  // StaticFilter: fixed base
            model_.base.collision_mask = ~2;
            attach_parent = -1;
            attach_com = btVector3(0, 0, 0);
        }
        // One massless helper link per joint, each carrying its joint.
        btVector3 prev_joint_pos(0, 0, 0);
        for (size_t k = 0; k < joints.size(); ++k) {
            const JointInfo& j = joints[k];
            LinkSpec helper;
            helper.name = next_link_name();
            helper.joint_name = j.name;
            helper.joint = j.type;
            helper.parent = attach_parent;
            helper.axis = j.axis;
            helper.limited = j.limited;
            helper.lower = j.lower;
            helper.upper = j.upper;
            // PyBullet: first joint frame = body pos * joint pos, later ones relative to the
            // previous joint; the COM offset is subtracted as COM^-1 * frame.
            const btVector3 frame = k == 0 ? j.pos + offset : j.pos + (-prev_joint_pos);
            helper.parent_com_to_pivot = frame + (-attach_com);
            attach_parent = add_link(std::move(helper));
            attach_com = btVector3(0, 0, 0);
            offset = -j.pos;
            prev_joint_pos = j.pos;
        }
        body.joint = JointType::kFixed;
        body.joint_name = "jointfix_" + name;
        body.parent = attach_parent;
        body.parent_com_to_pivot = offset + (-attach_com);
        ++link_counter_;
        const int index = add_link(std::move(body));
        for (const XMLElement* c : children) parse_body(c, index, geoms.com);
    }

    static btVector3 compute_inertia(const LinkSpec& link) {
        if (link.mass == 0 || link.geoms.empty()) return btVector3(0, 0, 0);
        std::vector<std::unique_ptr<btCollisionShape>> owned;
        btCollisionShape* shape = make_link_shape(link, owned);
        btVector3 inertia(0, 0, 0);
        shape->calculateLocalInertia(link.mass, inertia);
        return inertia;
    }

    // PyBullet's MJCF import gives real links lateral friction 0.8 unless a geom says otherwise.
    static constexpr float kDefaultFriction = 0.8f;

    std::string file_;
    RobotModel model_;
    bool degrees_ = true;  // MuJoCo's default angle unit
    bool global_ = false;
    std::map<std::string, std::map<std::string, std::string>> defaults_;
    std::set<std::string> joint_names_, link_names_;
    int link_counter_ = 0;
};

}  // namespace

int RobotModel::link_index(const std::string& name) const {
    if (base.name == name) return -1;
    for (size_t i = 0; i < links.size(); ++i) {
        if (links[i].name == name) return static_cast<int>(i);
    }
    throw std::runtime_error(file + ": no body or link named \"" + name + "\"");
}

RobotModel load_robot_text(const std::string& xml, const std::string& name) {
    return Parser(name).parse(xml);
}

RobotModel load_robot_file(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw std::runtime_error(path + ": cannot open robot file");
    std::ostringstream text;
    text << in.rdbuf();
    return load_robot_text(text.str(), path);
}

btCollisionShape* make_link_shape(const LinkSpec& link,
                                  std::vector<std::unique_ptr<btCollisionShape>>& owned) {
    auto compound = std::make_unique<btCompoundShape>();
    const btTransform com_inverse =
        btTransform(btMatrix3x3::getIdentity(), link.pivot_to_com).inverse();
    for (const GeomSpec& g : link.geoms) {
        std::unique_ptr<btCollisionShape> child;
        btTransform frame = btTransform::getIdentity();
        switch (g.type) {
            case GeomType::kCapsuleFromTo: {
                const btVector3 centres[2] = {g.from, g.to};
                const btScalar radii[2] = {g.radius, g.radius};
                child = std::make_unique<btMultiSphereShape>(centres, radii, 2);
                break;
            }
            case GeomType::kCapsule:
                child = std::make_unique<btCapsuleShapeZ>(g.radius, 2.0 * g.half_length);
                frame = g.frame;
                break;
            case GeomType::kSphere:
                child = std::make_unique<btSphereShape>(g.radius);
                frame = g.frame;
                break;
        }
        compound->addChildShape(com_inverse * frame, child.get());
        owned.push_back(std::move(child));
    }
    btCollisionShape* result = compound.get();
    if (compound->getNumChildShapes() == 1 &&
        compound->getChildTransform(0) == btTransform::getIdentity()) {
        result = compound->getChildShape(0);
    }
    owned.push_back(std::move(compound));
    return result;
}

std::string robot_dir() {
    if (const char* dir = std::getenv("ACERAC_ROBOT_DIR")) return dir;
    return shipped_data_dir("robots", ACERAC_BULLET_ROBOT_DIR);
}

}  // namespace acerac::envs::bullet
