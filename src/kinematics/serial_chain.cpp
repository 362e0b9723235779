// SPDX-License-Identifier: BSD-3-Clause
#include "dmpfield/kinematics/serial_chain.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include <urdf_parser/urdf_parser.h>
#include "urdf_pose.hpp"

namespace dmpfield {
namespace {

[[noreturn]] void fail(const std::string& source, const std::string& what) {
  throw std::runtime_error("URDF " + source + ": " + what);
}

const char* joint_type_name(int type) {
  switch (type) {
    case urdf::Joint::REVOLUTE:
      return "revolute";
    case urdf::Joint::CONTINUOUS:
      return "continuous";
    case urdf::Joint::PRISMATIC:
      return "prismatic";
    case urdf::Joint::FLOATING:
      return "floating";
    case urdf::Joint::PLANAR:
      return "planar";
    case urdf::Joint::FIXED:
      return "fixed";
    default:
      return "unknown";
  }
}

// A <collision> element of the link in frame `frame`; false when it has no geometry.
bool to_collision(const urdf::Collision& collision, int frame, const std::string& where,
                  LinkCollision& shape) {
  const urdf::Geometry* geometry = collision.geometry.get();
  if (geometry == nullptr) return false;
  shape.frame = frame;
  shape.X_FS = to_isometry(collision.origin);
  switch (geometry->type) {
    case urdf::Geometry::SPHERE:
      shape.type = GeometryType::kSphere;
      shape.radius = static_cast<const urdf::Sphere*>(geometry)->radius;
      break;
    case urdf::Geometry::BOX: {
      const urdf::Vector3& dim = static_cast<const urdf::Box*>(geometry)->dim;
      shape.type = GeometryType::kBox;
      shape.size = Eigen::Vector3d(dim.x, dim.y, dim.z);
      break;
    }
    case urdf::Geometry::CYLINDER: {
      const auto* cylinder = static_cast<const urdf::Cylinder*>(geometry);
      shape.type = GeometryType::kCylinder;
      shape.radius = cylinder->radius;
      shape.length = cylinder->length;
      break;
    }
    default:
      shape.type = GeometryType::kMesh;
      return true;
  }
  if (!(shape.radius >= 0.0 && shape.length >= 0.0 && shape.size.x() >= 0.0 &&
        shape.size.y() >= 0.0 && shape.size.z() >= 0.0)) {
    fail(where, "collision geometry with a negative size");
  }
  return true;
}

// The capsule of a collision shape (link_capsule.hpp); false for a mesh.
bool to_capsule(const LinkCollision& shape, LinkCapsule& capsule) {
  capsule.frame = shape.frame;
  capsule.a = capsule.b = shape.X_FS.translation();
  switch (shape.type) {
    case GeometryType::kSphere:
      capsule.radius = shape.radius;
      return true;
    case GeometryType::kBox:
      capsule.radius = 0.5 * shape.size.norm();
      return true;
    case GeometryType::kCylinder: {
      const Eigen::Vector3d half = 0.5 * shape.length * shape.X_FS.linear().col(2);
      capsule.a = shape.X_FS.translation() - half;
      capsule.b = shape.X_FS.translation() + half;
      capsule.radius = shape.radius;
      return true;
    }
    case GeometryType::kMesh:
      break;
  }
  return false;
}

LinkInertial to_inertial(const urdf::Inertial& inertial) {
  LinkInertial result;
  result.mass = inertial.mass;
  result.X_FI = to_isometry(inertial.origin);
  result.I_I << inertial.ixx, inertial.ixy, inertial.ixz, inertial.ixy, inertial.iyy, inertial.iyz,
      inertial.ixz, inertial.iyz, inertial.izz;
  return result;
}

}  // namespace

SerialChain SerialChain::from_urdf_file(const std::string& path, const std::string& base_link,
                                        const std::string& tip_link) {
  std::ifstream file(path);
  if (!file) fail(path, "cannot open the file");
  std::stringstream text;
  text << file.rdbuf();
  return parse(text.str(), path, base_link, tip_link);
}

SerialChain SerialChain::from_urdf_string(const std::string& xml, const std::string& base_link,
                                          const std::string& tip_link) {
  return parse(xml, "<urdf string>", base_link, tip_link);
}

SerialChain SerialChain::parse(const std::string& xml, const std::string& source,
                               const std::string& base_link, const std::string& tip_link) {
  const urdf::ModelInterfaceSharedPtr model = urdf::parseURDF(xml);
  if (!model) fail(source, "not a valid URDF robot description (urdfdom could not parse it)");
  // urdfdom holds a link's children as shared_ptrs: in a URDF where a link is its own parent
  // they form a cycle that would outlive the model. Cut them when the model goes.
  struct CutChildren {
    urdf::ModelInterface& model;
    ~CutChildren() {
      for (auto& entry : model.links_) entry.second->child_links.clear();
    }
  } cut_children{*model};
  if (!model->getLink(base_link)) fail(source, "base link '" + base_link + "' not found");
  if (!model->getLink(tip_link)) fail(source, "tip link '" + tip_link + "' not found");

  // Walk up from the tip to the base, then reverse into base -> tip order.
  std::vector<urdf::LinkConstSharedPtr> links;
  for (urdf::LinkConstSharedPtr link = model->getLink(tip_link); link; link = link->getParent()) {
    if (links.size() > model->links_.size()) {  // urdfdom accepts a joint from a link to itself
      fail(source, "the links above '" + tip_link + "' form a cycle at link '" + link->name +
                       "'; expected a tree");
    }
    links.push_back(link);
    if (link->name == base_link) break;
  }
  if (links.back()->name != base_link) {
    fail(source, "tip link '" + tip_link + "' is not a descendant of base link '" + base_link +
                     "': no serial chain between them");
  }
  std::reverse(links.begin(), links.end());

  SerialChain chain;
  for (const urdf::LinkConstSharedPtr& link : links) {
    chain.frame_names_.push_back(link->name);
    const int frame = chain.num_frames() - 1;
    for (const urdf::CollisionSharedPtr& collision : link->collision_array) {
      LinkCollision shape;
      if (!to_collision(*collision, frame, source + ": link " + link->name, shape)) continue;
      chain.collisions_.push_back(shape);
      LinkCapsule capsule;
      if (to_capsule(shape, capsule)) chain.capsules_.push_back(capsule);
    }
    chain.inertials_.push_back(
        link->inertial ? std::optional<LinkInertial>(to_inertial(*link->inertial)) : std::nullopt);
    if (link->name == base_link) {
      chain.X_PF_.push_back(Eigen::Isometry3d::Identity());
      chain.frame_joint_.push_back(-1);
      continue;
    }
    const urdf::Joint& joint = *link->parent_joint;
    chain.X_PF_.push_back(to_isometry(joint.parent_to_joint_origin_transform));
    if (joint.type == urdf::Joint::FIXED) {
      chain.frame_joint_.push_back(-1);
      continue;
    }
    if (joint.type != urdf::Joint::REVOLUTE) {
      fail(source, "joint '" + joint.name + "' is " + joint_type_name(joint.type) +
                       "; expected revolute (with limits) or fixed on the chain " + base_link +
                       " -> " + tip_link);
    }
    if (!joint.limits) fail(source, "revolute joint '" + joint.name + "' has no <limit>");
    const urdf::JointLimits& limit = *joint.limits;
    if (!(limit.lower < limit.upper)) {
      std::ostringstream message;
      message << "joint '" << joint.name << "' limit lower = " << limit.lower
              << " upper = " << limit.upper << "; expected lower < upper (rad)";
      fail(source, message.str());
    }
    if (!(limit.velocity > 0.0) || !(limit.effort > 0.0)) {
      std::ostringstream message;
      message << "joint '" << joint.name << "' limit velocity = " << limit.velocity
              << " effort = " << limit.effort << "; expected both > 0 (rad/s, N m)";
      fail(source, message.str());
    }
    const Eigen::Vector3d axis(joint.axis.x, joint.axis.y, joint.axis.z);
    if (!(axis.norm() > 1e-9)) fail(source, "joint '" + joint.name + "' has a zero axis");

    chain.frame_joint_.push_back(chain.num_joints());
    chain.joint_frame_.push_back(chain.num_frames() - 1);
    chain.joint_names_.push_back(joint.name);
    chain.axes_.push_back(axis.normalized());
    chain.limits_.push_back({limit.lower, limit.upper, limit.velocity, limit.effort});
  }
  if (chain.num_joints() == 0) {
    fail(source, "no revolute joint between '" + base_link + "' and '" + tip_link + "'");
  }

  const int n = chain.num_joints();
  chain.lower_.resize(n);
  chain.upper_.resize(n);
  chain.velocity_.resize(n);
  for (int j = 0; j < n; ++j) {
    chain.lower_[j] = chain.limits_[j].lower;
    chain.upper_[j] = chain.limits_[j].upper;
    chain.velocity_[j] = chain.limits_[j].velocity;
  }
  return chain;
}

int SerialChain::frame_index(const std::string& link_name) const {
  const auto it = std::find(frame_names_.begin(), frame_names_.end(), link_name);
  return it == frame_names_.end() ? -1 : static_cast<int>(it - frame_names_.begin());
}

}  // namespace dmpfield
