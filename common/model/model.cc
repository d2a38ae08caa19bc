#include "model/model.h"
#include "model/urdf_checks.h"

#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <stdexcept>
#include <utility>

#include <tinyxml.h>  // urdfdom's own XML parser (a dependency of urdfdom_model)
#include <urdf_parser/urdf_parser.h>

namespace stork::dyn {
namespace {

Eigen::Matrix3d ToRotation(const urdf::Rotation& r) {
  return Eigen::Quaterniond(r.w, r.x, r.y, r.z).normalized().toRotationMatrix();
}

Eigen::Vector3d ToVector(const urdf::Vector3& p) { return Eigen::Vector3d(p.x, p.y, p.z); }

void SetInertial(const urdf::Link& link, Body& body) {
  if (!link.inertial) return;
  const urdf::Inertial& in = *link.inertial;
  body.mass = in.mass;
  body.p_BC = ToVector(in.origin.position);
  Eigen::Matrix3d I_i;  // about C, in the inertial frame i
  I_i << in.ixx, in.ixy, in.ixz,
         in.ixy, in.iyy, in.iyz,
         in.ixz, in.iyz, in.izz;
  const Eigen::Matrix3d R_Bi = ToRotation(in.origin.rotation);
  body.I_C_B = R_Bi * I_i * R_Bi.transpose();
}

template <typename Container>
int FindByName(const Container& items, std::string_view name, const char* what) {
  for (std::size_t i = 0; i < items.size(); ++i) {
    if (items[i].name == name) return static_cast<int>(i);
  }
  throw std::out_of_range(std::string("dyn::Model: no ") + what + " named '" + std::string(name) +
                          "'");
}

/// urdfdom links its tree with owning pointers, and accepts (or, failing later, leaks) a kinematic
/// loop: a link that is the child of two joints or of itself, or a cycle of joints. Refused here on
/// the XML before urdfdom sees it; other XML errors are left to urdfdom to report.
void CheckNoKinematicLoop(const std::string& text, const std::string& urdf_path) {
  TiXmlDocument doc;
  doc.Parse(text.c_str());
  const TiXmlElement* robot = doc.Error() ? nullptr : doc.FirstChildElement("robot");
  if (!robot) return;
  auto fail = [&](const std::string& link) {
    throw std::runtime_error("LoadUrdfModel: link '" + link + "' of '" + urdf_path +
                             "' closes a kinematic loop (the child of two joints, of itself, or a "
                             "cycle of joints); only trees are supported");
  };
  std::map<std::string, std::string> parent_of;  // child link -> parent link, from each <joint>
  for (const TiXmlElement* j = robot->FirstChildElement("joint"); j; j = j->NextSiblingElement("joint")) {
    const TiXmlElement* p = j->FirstChildElement("parent");
    const TiXmlElement* c = j->FirstChildElement("child");
    const char* parent = p ? p->Attribute("link") : nullptr;
    const char* child = c ? c->Attribute("link") : nullptr;
    if (!parent || !child) continue;
    if (std::string(parent) == child || !parent_of.emplace(child, parent).second) fail(child);
  }
  for (const auto& entry : parent_of) {  // walking up from a link ends unless there is a cycle
    std::string at = entry.first;
    for (std::size_t steps = 0; parent_of.count(at) != 0; ++steps) {
      if (steps > parent_of.size()) fail(entry.first);
      at = parent_of.at(at);
    }
  }
}

}  // namespace

int Model::JointIndex(std::string_view name) const { return FindByName(joints, name, "joint"); }
int Model::FrameIndex(std::string_view name) const { return FindByName(frames, name, "frame"); }
int Model::BodyIndex(std::string_view name) const { return FindByName(bodies, name, "body"); }

int Model::AddFrame(const std::string& name, const std::string& parent_frame,
                    const Eigen::Isometry3d& X_PF) {
  for (const Frame& f : frames) {
    if (f.name == name) throw std::invalid_argument("dyn::Model::AddFrame: frame '" + name + "' exists");
  }
  const Frame& parent = frames[static_cast<std::size_t>(FrameIndex(parent_frame))];
  Frame frame;
  frame.name = name;
  frame.body = parent.body;
  frame.R_BF = parent.R_BF * X_PF.linear();
  frame.p_BF = parent.p_BF + parent.R_BF * X_PF.translation();
  frames.push_back(std::move(frame));
  return static_cast<int>(frames.size()) - 1;
}

double Model::TotalMass() const {
  double m = 0.0;
  for (const Body& b : bodies) m += b.mass;
  return m;
}

Eigen::VectorXd Model::NeutralConfiguration() const {
  Eigen::VectorXd q = Eigen::VectorXd::Zero(nq);
  q[3] = 1.0;
  return q;
}

bool IsValidUtf8(const std::string& text) {
  const auto* p = reinterpret_cast<const unsigned char*>(text.data());
  const std::size_t n = text.size();
  for (std::size_t i = 0; i < n;) {
    const unsigned c = p[i];
    std::size_t len = 0;
    unsigned lo = 0x80, hi = 0xBF;  // allowed range of the second byte
    if (c < 0x80) {
      ++i;
      continue;
    } else if (c >= 0xC2 && c <= 0xDF) {
      len = 2;
    } else if (c >= 0xE0 && c <= 0xEF) {
      len = 3;
      if (c == 0xE0) lo = 0xA0;  // no overlong forms
      if (c == 0xED) hi = 0x9F;  // no surrogates
    } else if (c >= 0xF0 && c <= 0xF4) {
      len = 4;
      if (c == 0xF0) lo = 0x90;
      if (c == 0xF4) hi = 0x8F;
    } else {
      return false;
    }
    if (i + len > n || p[i + 1] < lo || p[i + 1] > hi) return false;
    for (std::size_t k = 2; k < len; ++k) {
      if (p[i + k] < 0x80 || p[i + k] > 0xBF) return false;
    }
    i += len;
  }
  return true;
}

Model LoadUrdfModel(const std::string& urdf_path, const std::vector<std::string>& joint_order,
                    double gravity) {
  std::ifstream file(urdf_path);
  if (!file) throw std::runtime_error("LoadUrdfModel: cannot open URDF '" + urdf_path + "'");
  std::stringstream text;
  text << file.rdbuf();
  if (!IsValidUtf8(text.str())) {
    throw std::runtime_error("LoadUrdfModel: URDF '" + urdf_path + "' is not valid UTF-8 text");
  }
  CheckNoKinematicLoop(text.str(), urdf_path);
  const urdf::ModelInterfaceSharedPtr urdf_model = urdf::parseURDF(text.str());
  if (!urdf_model) throw std::runtime_error("LoadUrdfModel: cannot parse URDF '" + urdf_path + "'");
  const urdf::LinkConstSharedPtr root = urdf_model->getRoot();
  if (!root) throw std::runtime_error("LoadUrdfModel: URDF '" + urdf_path + "' has no root link");
  // urdfdom's links own their children: a URDF with a kinematic loop (which urdfdom accepts) is an
  // ownership cycle. Drop the child lists on the way out, however we leave, so nothing leaks.
  struct BreakOwnershipCycles {
    const urdf::ModelInterfaceSharedPtr& model;
    ~BreakOwnershipCycles() {
      for (const auto& [name, link] : model->links_) {
        link->child_links.clear();
        link->child_joints.clear();
      }
    }
  } break_cycles{urdf_model};
  CheckUrdfPhysical(*urdf_model, urdf_path, "LoadUrdfModel");

  std::set<std::string> movable;
  for (const auto& [name, joint] : urdf_model->joints_) {
    if (joint->type != urdf::Joint::REVOLUTE && joint->type != urdf::Joint::CONTINUOUS) {
      throw std::runtime_error("LoadUrdfModel: joint '" + name + "' in '" + urdf_path +
                               "' has an unsupported type (only revolute and continuous)");
    }
    if (ToVector(joint->axis).norm() < 1e-12) {
      throw std::runtime_error("LoadUrdfModel: joint '" + name + "' in '" + urdf_path +
                               "' has a zero axis");
    }
    movable.insert(name);
  }
  std::map<std::string, int> order_index;
  for (std::size_t i = 0; i < joint_order.size(); ++i) {
    if (movable.count(joint_order[i]) == 0) {
      throw std::runtime_error("LoadUrdfModel: joint '" + joint_order[i] +
                               "' of joint_order is not a movable joint of '" + urdf_path + "'");
    }
    if (!order_index.emplace(joint_order[i], static_cast<int>(i)).second) {
      throw std::runtime_error("LoadUrdfModel: joint '" + joint_order[i] +
                               "' appears twice in joint_order");
    }
  }
  for (const std::string& name : movable) {
    if (order_index.count(name) == 0) {
      throw std::runtime_error("LoadUrdfModel: joint '" + name + "' of '" + urdf_path +
                               "' is missing from joint_order");
    }
  }

  Model model;
  model.gravity = gravity;
  const int nj = static_cast<int>(joint_order.size());
  model.nq = 7 + nj;
  model.nv = 6 + nj;
  model.joints.resize(static_cast<std::size_t>(nj));

  Body base;
  base.name = root->name;
  SetInertial(*root, base);
  model.bodies.push_back(std::move(base));

  // Depth-first, parents before children.
  std::vector<std::pair<urdf::LinkConstSharedPtr, int>> stack;
  stack.emplace_back(root, 0);
  // urdfdom accepts a link that is the child of two joints (a kinematic loop): refuse it here,
  // else the walk below would never end.
  std::set<std::string> reached = {root->name};
  while (!stack.empty()) {
    const auto [link, parent_index] = stack.back();
    stack.pop_back();
    // Reverse so that the first child is visited first.
    for (auto it = link->child_joints.rbegin(); it != link->child_joints.rend(); ++it) {
      const urdf::Joint& uj = **it;
      const urdf::LinkConstSharedPtr child = urdf_model->getLink(uj.child_link_name);
      if (!child || !reached.insert(child->name).second) {
        throw std::runtime_error("LoadUrdfModel: link '" + uj.child_link_name + "' of '" +
                                 urdf_path + "' is the child of more than one joint (joint '" +
                                 uj.name + "'): kinematic loops are not supported");
      }
      const int k = order_index.at(uj.name);
      Body body;
      body.name = child->name;
      body.parent = parent_index;
      body.joint = k;
      body.R_PJ = ToRotation(uj.parent_to_joint_origin_transform.rotation);
      body.p_PJ = ToVector(uj.parent_to_joint_origin_transform.position);
      SetInertial(*child, body);
      model.bodies.push_back(std::move(body));
      const int body_index = model.num_bodies() - 1;

      Joint& joint = model.joints[static_cast<std::size_t>(k)];
      joint.name = uj.name;
      joint.body = body_index;
      joint.q_index = 7 + k;
      joint.v_index = 6 + k;
      joint.axis = ToVector(uj.axis).normalized();
      joint.continuous = uj.type == urdf::Joint::CONTINUOUS;
      if (uj.limits) {
        joint.lower = uj.limits->lower;
        joint.upper = uj.limits->upper;
        joint.effort_limit = uj.limits->effort;
        joint.velocity_limit = uj.limits->velocity;
      }
      if (uj.dynamics) joint.damping = uj.dynamics->damping;
      stack.emplace_back(child, body_index);
    }
  }
  for (const Body& b : model.bodies) {
    Frame f;
    f.name = b.name;
    f.body = static_cast<int>(&b - model.bodies.data());
    model.frames.push_back(std::move(f));
  }
  return model;
}

}  // namespace stork::dyn
