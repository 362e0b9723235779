#include "iiwa_sim/arm_model.hpp"

#include <memory>
#include <stdexcept>

#include <urdf_parser/urdf_parser.h>
#include <Eigen/Eigenvalues>
#include "dmpfield/kinematics/urdf_pose.hpp"

namespace dmpfield::sim {
namespace {

CollisionShape to_shape(const urdf::Collision& collision, const Eigen::Isometry3d& X_LF,
                        const std::string& where) {
  CollisionShape shape;
  shape.X_LS = X_LF * to_isometry(collision.origin);
  const urdf::Geometry* geometry = collision.geometry.get();
  if (geometry == nullptr) throw std::runtime_error(where + ": collision without geometry");
  switch (geometry->type) {
    case urdf::Geometry::SPHERE:
      shape.type = ShapeType::kSphere;
      shape.radius = static_cast<const urdf::Sphere*>(geometry)->radius;
      break;
    case urdf::Geometry::BOX: {
      const urdf::Vector3& dim = static_cast<const urdf::Box*>(geometry)->dim;
      shape.type = ShapeType::kBox;
      shape.size = Eigen::Vector3d(dim.x, dim.y, dim.z);
      break;
    }
    case urdf::Geometry::CYLINDER: {
      const auto* cylinder = static_cast<const urdf::Cylinder*>(geometry);
      shape.type = ShapeType::kCylinder;
      shape.radius = cylinder->radius;
      shape.length = cylinder->length;
      break;
    }
    default:
      throw std::runtime_error(where +
                               ": mesh collision geometry is not supported, expected a sphere, "
                               "box or cylinder");
  }
  if (!(shape.radius >= 0.0 && shape.length >= 0.0 && shape.size.minCoeff() >= 0.0)) {
    throw std::runtime_error(where + ": collision geometry with a negative size");
  }
  return shape;
}

}  // namespace

void merge_mass(double mass, const Eigen::Vector3d& p_Cm, const Eigen::Matrix3d& I_Cm,
                ArmBody& body) {
  const double total = body.mass + mass;
  if (total <= 0.0) return;
  const Eigen::Vector3d p_total = (body.mass * body.p_LCm + mass * p_Cm) / total;
  const auto shifted = [&p_total](double m, const Eigen::Vector3d& p, const Eigen::Matrix3d& I) {
    const Eigen::Vector3d d = p - p_total;
    return Eigen::Matrix3d(I +
                           m * (d.squaredNorm() * Eigen::Matrix3d::Identity() - d * d.transpose()));
  };
  body.I_Cm = shifted(body.mass, body.p_LCm, body.I_Cm) + shifted(mass, p_Cm, I_Cm);
  body.p_LCm = p_total;
  body.mass = total;
}

ArmModel load_arm_model(const std::string& path, const std::string& base_link,
                        const std::string& tip_link) {
  ArmModel model{SerialChain::from_urdf_file(path, base_link, tip_link), {}, path};
  const SerialChain& chain = model.chain;
  const urdf::ModelInterfaceSharedPtr urdf = urdf::parseURDFFile(path);
  if (!urdf) throw std::runtime_error(path + ": cannot parse the URDF");

  model.bodies.resize(chain.num_joints() + 1);
  model.bodies[0].frame = 0;
  for (int j = 0; j < chain.num_joints(); ++j) model.bodies[j + 1].frame = chain.joint_frame(j);

  int owner = 0;
  Eigen::Isometry3d X_LF = Eigen::Isometry3d::Identity();
  for (int f = 0; f < chain.num_frames(); ++f) {
    if (f > 0 && chain.frame_joint(f) >= 0) {
      owner = chain.frame_joint(f) + 1;
      X_LF.setIdentity();
    } else if (f > 0) {
      X_LF = X_LF * chain.parent_transform(f);
    }
    ArmBody& body = model.bodies[owner];
    const std::string where = path + ": link " + chain.frame_name(f);
    if (body.name.empty()) body.name = chain.frame_name(f);
    const urdf::LinkConstSharedPtr link = urdf->getLink(chain.frame_name(f));
    if (!link) throw std::runtime_error(where + " not found");
    if (link->inertial) {
      const urdf::Inertial& inertial = *link->inertial;
      Eigen::Matrix3d I;
      I << inertial.ixx, inertial.ixy, inertial.ixz, inertial.ixy, inertial.iyy, inertial.iyz,
          inertial.ixz, inertial.iyz, inertial.izz;
      const Eigen::Isometry3d X_LI = X_LF * to_isometry(inertial.origin);
      merge_mass(inertial.mass, X_LI.translation(), X_LI.linear() * I * X_LI.linear().transpose(),
                 body);
    }
    for (const urdf::CollisionSharedPtr& collision : link->collision_array) {
      body.shapes.push_back(to_shape(*collision, X_LF, where));
    }
  }

  for (std::size_t b = 1; b < model.bodies.size(); ++b) {
    const ArmBody& body = model.bodies[b];
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eigen(body.I_Cm);
    if (!(body.mass > 0.0) || !(eigen.eigenvalues().minCoeff() > 0.0)) {
      throw std::runtime_error(path + ": link " + body.name +
                               " (and the links fixed to it) needs a mass > 0 and a positive "
                               "definite inertia for the simulator");
    }
  }
  return model;
}

}  // namespace dmpfield::sim
