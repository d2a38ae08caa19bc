#include "simbody_model.h"

#include <set>
#include <stdexcept>

#include <urdf_parser/urdf_parser.h>

#include "model/urdf_checks.h"

namespace stork::sim {
namespace {

SimTK::Transform ToTransform(const urdf::Pose& pose) {
  const urdf::Rotation& r = pose.rotation;
  const SimTK::Rotation R(SimTK::Quaternion(r.w, r.x, r.y, r.z));
  return SimTK::Transform(R, SimTK::Vec3(pose.position.x, pose.position.y, pose.position.z));
}

// URDF inertia is about the CoM, expressed in the inertial frame i (rotated by R_Li in the link
// frame L); Simbody wants the inertia about the body origin, expressed in the body frame.
SimTK::MassProperties ToMassProperties(const urdf::Link& link) {
  if (!link.inertial) return SimTK::MassProperties(0.0, SimTK::Vec3(0), SimTK::Inertia(0));
  const urdf::Inertial& in = *link.inertial;
  const SimTK::Transform X_Li = ToTransform(in.origin);
  const SimTK::Inertia I_Ci_i(SimTK::Vec3(in.ixx, in.iyy, in.izz), SimTK::Vec3(in.ixy, in.ixz, in.iyz));
  const SimTK::Inertia I_C_L = I_Ci_i.reexpress(~X_Li.R());
  const SimTK::Vec3& p_LC = X_Li.p();
  return SimTK::MassProperties(in.mass, p_LC, I_C_L.shiftFromMassCenter(p_LC, in.mass));
}

}  // namespace

void SimbodyRobot::SetState(SimTK::State& s, const Eigen::VectorXd& q,
                            const Eigen::VectorXd& v) const {
  if (q.size() != nq() || v.size() != nv()) {
    throw std::invalid_argument("SimbodyRobot::SetState: expected q of size " +
                                std::to_string(nq()) + " and v of size " + std::to_string(nv()) +
                                ", got " + std::to_string(q.size()) + " and " +
                                std::to_string(v.size()));
  }
  SimTK::Vec7 q_base;
  q_base[0] = q[3];  // w
  q_base[1] = q[4];  // x
  q_base[2] = q[5];  // y
  q_base[3] = q[6];  // z
  q_base[4] = q[0];
  q_base[5] = q[1];
  q_base[6] = q[2];
  base.setQ(s, q_base);
  SimTK::Vec6 u_base;
  for (int i = 0; i < 3; ++i) {
    u_base[i] = v[3 + i];      // w_WT in W
    u_base[3 + i] = v[i];      // v_WT in W
  }
  base.setU(s, u_base);
  for (std::size_t j = 0; j < joints.size(); ++j) {
    joints[j].setOneQ(s, 0, q[7 + static_cast<int>(j)]);
    joints[j].setOneU(s, 0, v[6 + static_cast<int>(j)]);
  }
}

void SimbodyRobot::GetState(const SimTK::State& s, Eigen::VectorXd& q, Eigen::VectorXd& v) const {
  q.resize(nq());
  v.resize(nv());
  const SimTK::Vec7& q_base = base.getQ(s);
  const SimTK::Vec6& u_base = base.getU(s);
  q[0] = q_base[4];
  q[1] = q_base[5];
  q[2] = q_base[6];
  q[3] = q_base[0];
  q[4] = q_base[1];
  q[5] = q_base[2];
  q[6] = q_base[3];
  for (int i = 0; i < 3; ++i) {
    v[i] = u_base[3 + i];
    v[3 + i] = u_base[i];
  }
  for (std::size_t j = 0; j < joints.size(); ++j) {
    q[7 + static_cast<int>(j)] = joints[j].getOneQ(s, 0);
    v[6 + static_cast<int>(j)] = joints[j].getOneU(s, 0);
  }
}

std::vector<int> SimbodyRobot::UIndexOfV(const SimTK::State& s) const {
  std::vector<int> index(static_cast<std::size_t>(nv()));
  const int u0 = base.getFirstUIndex(s);
  for (int i = 0; i < 3; ++i) {
    index[static_cast<std::size_t>(i)] = u0 + 3 + i;      // v_WT
    index[static_cast<std::size_t>(3 + i)] = u0 + i;      // w_WT
  }
  for (std::size_t j = 0; j < joints.size(); ++j) index[6 + j] = joints[j].getFirstUIndex(s);
  return index;
}

std::unique_ptr<SimbodyRobot> BuildSimbodyRobot(const std::string& urdf_path,
                                                const std::vector<std::string>& joint_order,
                                                double gravity) {
  const urdf::ModelInterfaceSharedPtr urdf_model = urdf::parseURDFFile(urdf_path);
  if (!urdf_model) throw std::runtime_error("BuildSimbodyRobot: cannot parse URDF '" + urdf_path + "'");
  const urdf::LinkConstSharedPtr root = urdf_model->getRoot();
  if (!root) throw std::runtime_error("BuildSimbodyRobot: URDF '" + urdf_path + "' has no root link");
  dyn::CheckUrdfPhysical(*urdf_model, urdf_path, "BuildSimbodyRobot");

  // Check the joint types and that joint_order names exactly the movable joints.
  std::set<std::string> movable;
  for (const auto& [name, joint] : urdf_model->joints_) {
    if (joint->type != urdf::Joint::REVOLUTE && joint->type != urdf::Joint::CONTINUOUS) {
      throw std::runtime_error("BuildSimbodyRobot: joint '" + name + "' in '" + urdf_path +
                               "' has an unsupported type (only revolute and continuous)");
    }
    movable.insert(name);
  }
  std::map<std::string, std::size_t> order_index;
  for (std::size_t i = 0; i < joint_order.size(); ++i) {
    if (movable.count(joint_order[i]) == 0) {
      throw std::runtime_error("BuildSimbodyRobot: joint '" + joint_order[i] +
                               "' of joint_order is not a movable joint of '" + urdf_path + "'");
    }
    if (!order_index.emplace(joint_order[i], i).second) {
      throw std::runtime_error("BuildSimbodyRobot: joint '" + joint_order[i] +
                               "' appears twice in joint_order");
    }
  }
  for (const std::string& name : movable) {
    if (order_index.count(name) == 0) {
      throw std::runtime_error("BuildSimbodyRobot: joint '" + name + "' of '" + urdf_path +
                               "' is missing from joint_order");
    }
  }

  auto robot = std::make_unique<SimbodyRobot>();
  robot->system.setUpDirection(SimTK::ZAxis);
  robot->gravity = SimTK::Force::Gravity(robot->forces, robot->matter, -SimTK::ZAxis, gravity);
  robot->base = SimTK::MobilizedBody::Free(robot->matter.Ground(),
                                           SimTK::Body::Rigid(ToMassProperties(*root)));
  robot->link_index[root->name] = robot->base.getMobilizedBodyIndex();
  robot->joints.resize(joint_order.size());
  robot->joint_names = joint_order;

  // urdfdom accepts a kinematic loop (a link that is the child of two joints, of itself, or a cycle
  // of joints): the walk below would meet a link twice (and never end) or never reach it, and
  // Simbody would fail later with an internal error naming neither. Refused, naming the link.
  auto refuse_loop = [&](const std::string& link_name, const char* how) {
    for (const auto& [name, link] : urdf_model->links_) {  // urdfdom's links own their children
      link->child_links.clear();
      link->child_joints.clear();
    }
    throw std::runtime_error("BuildSimbodyRobot: link '" + link_name + "' of '" + urdf_path + "' " +
                             how + " '" + root->name +
                             "' (a kinematic loop or a second tree); only one tree is supported");
  };
  // Depth-first over the tree; Simbody requires parents before children.
  std::vector<std::pair<urdf::LinkConstSharedPtr, SimTK::MobilizedBodyIndex>> stack;
  stack.emplace_back(root, robot->base.getMobilizedBodyIndex());
  while (!stack.empty()) {
    const auto [link, link_mobod] = stack.back();
    stack.pop_back();
    for (const urdf::JointSharedPtr& joint : link->child_joints) {
      const urdf::LinkConstSharedPtr child = urdf_model->getLink(joint->child_link_name);
      if (!child || robot->link_index.count(child->name) != 0) {
        refuse_loop(joint->child_link_name, "is met twice on the walk from the root link");
      }
      const SimTK::Vec3 axis(joint->axis.x, joint->axis.y, joint->axis.z);
      if (axis.norm() < 1e-12) {
        throw std::runtime_error("BuildSimbodyRobot: joint '" + joint->name + "' has a zero axis");
      }
      // Pin rotates about the common z of F and M: rotate both so that z is the URDF axis.
      const SimTK::Rotation R_JZ(SimTK::UnitVec3(axis), SimTK::ZAxis);
      const SimTK::Transform X_PJ = ToTransform(joint->parent_to_joint_origin_transform);
      const SimTK::Transform X_PF = X_PJ * SimTK::Transform(R_JZ);
      const SimTK::Transform X_BM(R_JZ);
      SimTK::MobilizedBody& parent = robot->matter.updMobilizedBody(link_mobod);
      SimTK::MobilizedBody::Pin pin(parent, X_PF, SimTK::Body::Rigid(ToMassProperties(*child)),
                                    X_BM);
      robot->joints[order_index.at(joint->name)] = pin;
      robot->link_index[child->name] = pin.getMobilizedBodyIndex();
      stack.emplace_back(child, pin.getMobilizedBodyIndex());
    }
  }
  for (const auto& [name, link] : urdf_model->links_) {
    if (robot->link_index.count(name) == 0) refuse_loop(name, "is not reached from the root link");
  }
  return robot;
}

}  // namespace stork::sim
