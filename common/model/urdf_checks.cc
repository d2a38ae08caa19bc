#include "model/urdf_checks.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include <Eigen/Dense>

namespace stork::dyn {
namespace {

[[noreturn]] void Refuse(const std::string& path, const char* who, const std::string& what) {
  throw std::runtime_error(std::string(who) + ": URDF '" + path + "': " + what);
}

std::string Number(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

void CheckInertial(const urdf::Link& link, const std::string& path, const char* who) {
  if (!link.inertial) return;
  const urdf::Inertial& in = *link.inertial;
  const std::string where = "link '" + link.name + "': ";
  if (!std::isfinite(in.mass) || !(in.mass > 0.0)) {
    Refuse(path, who, where + "mass must be finite and > 0 kg, got " + Number(in.mass));
  }
  Eigen::Matrix3d I;
  I << in.ixx, in.ixy, in.ixz, in.ixy, in.iyy, in.iyz, in.ixz, in.iyz, in.izz;
  if (!I.allFinite()) Refuse(path, who, where + "inertia has a value that is not finite");
  const Eigen::Vector3d eig = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(I, Eigen::EigenvaluesOnly)
                                  .eigenvalues();
  if (!(eig.minCoeff() > 0.0)) {
    Refuse(path, who, where + "inertia is not positive definite (smallest principal moment " +
                          Number(eig.minCoeff()) + " kg m^2)");
  }
  // A rigid body's principal moments satisfy the triangle inequality: I1 + I2 >= I3.
  const double tol = 1e-9 * eig.sum();
  if (eig[0] + eig[1] < eig[2] - tol) {
    Refuse(path, who, where + "inertia violates the triangle inequality (principal moments " +
                          Number(eig[0]) + ", " + Number(eig[1]) + ", " + Number(eig[2]) + ")");
  }
}

void CheckJoint(const urdf::Joint& joint, const std::string& path, const char* who) {
  if (!joint.limits) return;
  const urdf::JointLimits& l = *joint.limits;
  const std::string where = "joint '" + joint.name + "': ";
  if (joint.type == urdf::Joint::REVOLUTE &&
      !(std::isfinite(l.lower) && std::isfinite(l.upper) && l.lower <= l.upper)) {
    Refuse(path, who, where + "limit lower must be <= upper (both finite), got lower " +
                          Number(l.lower) + ", upper " + Number(l.upper));
  }
  if (!std::isfinite(l.effort) || l.effort < 0.0) {
    Refuse(path, who, where + "limit effort must be finite and >= 0 N m, got " + Number(l.effort));
  }
  if (!std::isfinite(l.velocity) || l.velocity < 0.0) {
    Refuse(path, who, where + "limit velocity must be finite and >= 0 rad/s, got " +
                          Number(l.velocity));
  }
}

}  // namespace

void CheckUrdfPhysical(const urdf::ModelInterface& model, const std::string& path, const char* who) {
  for (const auto& [name, link] : model.links_) {
    if (link) CheckInertial(*link, path, who);
  }
  for (const auto& [name, joint] : model.joints_) {
    if (joint) CheckJoint(*joint, path, who);
  }
}

}  // namespace stork::dyn
