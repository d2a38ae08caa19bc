#include "dynamics/dynamics.h"

#include <stdexcept>
#include <string>
#include <utility>

namespace stork::dyn {
namespace {

using Eigen::Matrix3d;
using Eigen::Vector3d;

Matrix3d Skew(const Vector3d& x) {
  Matrix3d S;
  S << 0.0, -x.z(), x.y(),
       x.z(), 0.0, -x.x(),
       -x.y(), x.x(), 0.0;
  return S;
}

// Spatial motion cross product (w, v) x (a, b) = (w x a, w x b + v x a).
Vector6d CrossMotion(const Vector6d& m1, const Vector6d& m2) {
  Vector6d out;
  out.head<3>() = m1.head<3>().cross(m2.head<3>());
  out.tail<3>() = m1.head<3>().cross(m2.tail<3>()) + m1.tail<3>().cross(m2.head<3>());
  return out;
}

// Spatial force cross product (w, v) x* (n, f) = (w x n + v x f, w x f).
Vector6d CrossForce(const Vector6d& m, const Vector6d& f) {
  Vector6d out;
  out.head<3>() = m.head<3>().cross(f.head<3>()) + m.tail<3>().cross(f.tail<3>());
  out.tail<3>() = m.head<3>().cross(f.tail<3>());
  return out;
}

// Spatial inertia of body i about O times a motion vector (w, v_O): (L_O, p) with
// p = m (v_O + w x c), L_O = I_C w + c x p, c = r_OC.
Vector6d ApplyInertia(double mass, const Vector3d& c, const Matrix3d& I_C, const Vector6d& m) {
  Vector6d out;
  out.tail<3>() = mass * (m.tail<3>() + m.head<3>().cross(c));
  out.head<3>() = I_C * m.head<3>() + c.cross(out.tail<3>());
  return out;
}

void CheckData(const Model& model, const Data& data, const char* where) {
  if (data.nv != model.nv || data.num_bodies != model.num_bodies()) {
    throw std::invalid_argument(std::string(where) + ": Data was built for another model (nv " +
                                std::to_string(data.nv) + ", model nv " +
                                std::to_string(model.nv) + ")");
  }
}

void CheckSize(Eigen::Index got, int expected, const char* what, const char* where) {
  if (got != expected) {
    throw std::invalid_argument(std::string(where) + ": " + what + " has size " +
                                std::to_string(got) + ", expected " + std::to_string(expected));
  }
}

void CheckFrame(const Model& model, int frame, const char* where) {
  if (frame < 0 || frame >= static_cast<int>(model.frames.size())) {
    throw std::out_of_range(std::string(where) + ": frame index " + std::to_string(frame) +
                            " out of range");
  }
}

}  // namespace

Data::Data(const Model& model, std::vector<int> frames)
    : nq(model.nq), nv(model.nv), num_bodies(model.num_bodies()), task_frames(std::move(frames)) {
  const auto nb = static_cast<std::size_t>(num_bodies);
  R_WB.assign(nb, Matrix3d::Identity());
  p_WB.assign(nb, Vector3d::Zero());
  total_mass = model.TotalMass();
  M = Eigen::MatrixXd::Zero(nv, nv);
  A_G = Matrix6Xd::Zero(6, nv);
  J_Cm = Matrix3Xd::Zero(3, nv);
  h = Eigen::VectorXd::Zero(nv);
  for (int f : task_frames) CheckFrame(model, f, "dyn::Data");
  X_WF.assign(task_frames.size(), Eigen::Isometry3d::Identity());
  J_F.assign(task_frames.size(), Matrix6Xd::Zero(6, nv));
  J_F_dot_v.assign(task_frames.size(), Vector6d::Zero());
  axis_W.assign(nb, Vector3d::Zero());
  r_OB.assign(nb, Vector3d::Zero());
  r_OC.assign(nb, Vector3d::Zero());
  I_C_W.assign(nb, Matrix3d::Zero());
  S_lin.assign(nb, Vector3d::Zero());
  V.assign(nb, Vector6d::Zero());
  A_bias.assign(nb, Vector6d::Zero());
  F.assign(nb, Vector6d::Zero());
  c_mass.assign(nb, 0.0);
  c_first.assign(nb, Vector3d::Zero());
  c_I_O.assign(nb, Matrix3d::Zero());
  c_F.assign(nb, Vector6d::Zero());
}

void ForwardKinematics(const Model& model, Data& data, const Eigen::Ref<const Eigen::VectorXd>& q) {
  CheckData(model, data, "dyn::ForwardKinematics");
  CheckSize(q.size(), model.nq, "q", "dyn::ForwardKinematics");
  Eigen::Quaterniond quat_WB(q[3], q[4], q[5], q[6]);
  const double norm = quat_WB.norm();
  if (!(norm > 1e-9)) {
    throw std::invalid_argument("dyn::ForwardKinematics: base quaternion q[3..6] is zero");
  }
  quat_WB.coeffs() /= norm;
  data.R_WB[0] = quat_WB.toRotationMatrix();
  data.p_WB[0] = q.head<3>();
  data.p_WO = data.p_WB[0];
  data.r_OB[0].setZero();
  const int nb = model.num_bodies();
  for (int i = 1; i < nb; ++i) {
    const Body& body = model.bodies[static_cast<std::size_t>(i)];
    const Joint& joint = model.joints[static_cast<std::size_t>(body.joint)];
    const auto ip = static_cast<std::size_t>(body.parent);
    const auto ii = static_cast<std::size_t>(i);
    const Matrix3d R_WJ = data.R_WB[ip] * body.R_PJ;
    data.p_WB[ii] = data.p_WB[ip] + data.R_WB[ip] * body.p_PJ;
    data.R_WB[ii] = R_WJ * Eigen::AngleAxisd(q[joint.q_index], joint.axis).toRotationMatrix();
    data.axis_W[ii] = R_WJ * joint.axis;
    data.r_OB[ii] = data.p_WB[ii] - data.p_WO;
    data.S_lin[ii] = data.r_OB[ii].cross(data.axis_W[ii]);
  }
  for (int i = 0; i < nb; ++i) {
    const Body& body = model.bodies[static_cast<std::size_t>(i)];
    const auto ii = static_cast<std::size_t>(i);
    data.r_OC[ii] = data.r_OB[ii] + data.R_WB[ii] * body.p_BC;
    data.I_C_W[ii].noalias() = data.R_WB[ii] * body.I_C_B * data.R_WB[ii].transpose();
  }
  data.velocities_valid = false;
}

void ForwardVelocities(const Model& model, Data& data, const Eigen::Ref<const Eigen::VectorXd>& v) {
  CheckData(model, data, "dyn::ForwardVelocities");
  CheckSize(v.size(), model.nv, "v", "dyn::ForwardVelocities");
  // Base: spatial velocity about O (= base origin now) is (w_WB, v_WB); its spatial acceleration
  // at v-dot = 0 is (0, -w x v) because O is fixed in W while the base origin moves.
  data.V[0].head<3>() = v.segment<3>(3);
  data.V[0].tail<3>() = v.head<3>();
  data.A_bias[0].head<3>().setZero();
  data.A_bias[0].tail<3>() = -v.segment<3>(3).cross(v.head<3>());
  const int nb = model.num_bodies();
  for (int i = 1; i < nb; ++i) {
    const Body& body = model.bodies[static_cast<std::size_t>(i)];
    const Joint& joint = model.joints[static_cast<std::size_t>(body.joint)];
    const auto ip = static_cast<std::size_t>(body.parent);
    const auto ii = static_cast<std::size_t>(i);
    const double qd = v[joint.v_index];
    Vector6d S_qd;
    S_qd.head<3>() = data.axis_W[ii] * qd;
    S_qd.tail<3>() = data.S_lin[ii] * qd;
    data.V[ii] = data.V[ip] + S_qd;
    // S-dot qd = V x S qd in a fixed frame; V_parent x S qd equals it since S x S = 0.
    data.A_bias[ii] = data.A_bias[ip] + CrossMotion(data.V[ip], S_qd);
  }
  data.velocities_valid = true;
}

void CompositeRigidBody(const Model& model, Data& data) {
  CheckData(model, data, "dyn::CompositeRigidBody");
  const int nb = model.num_bodies();
  for (int i = 0; i < nb; ++i) {
    const auto ii = static_cast<std::size_t>(i);
    const double m = model.bodies[ii].mass;
    const Vector3d& c = data.r_OC[ii];
    data.c_mass[ii] = m;
    data.c_first[ii] = m * c;
    data.c_I_O[ii] = data.I_C_W[ii];
    data.c_I_O[ii].noalias() -= m * c * c.transpose();
    data.c_I_O[ii].diagonal().array() += m * c.squaredNorm();
  }
  for (int i = nb - 1; i > 0; --i) {
    const auto ii = static_cast<std::size_t>(i);
    const auto ip = static_cast<std::size_t>(model.bodies[ii].parent);
    data.c_mass[ip] += data.c_mass[ii];
    data.c_first[ip] += data.c_first[ii];
    data.c_I_O[ip] += data.c_I_O[ii];
  }

  const double m_tot = data.c_mass[0];
  const Vector3d& first = data.c_first[0];
  const Vector3d c_G = first / m_tot;  // CoM relative to O
  Eigen::MatrixXd& M = data.M;
  Matrix6Xd& A_G = data.A_G;
  for (int i = nb - 1; i > 0; --i) {
    const auto ii = static_cast<std::size_t>(i);
    const Body& body = model.bodies[ii];
    const int vi = model.joints[static_cast<std::size_t>(body.joint)].v_index;
    const Vector3d& a = data.axis_W[ii];
    const Vector3d& b = data.S_lin[ii];
    // Composite inertia of the subtree times S_i: F = (L_O, p) (Featherstone's CRBA, eq. 6.17
    // in "Rigid Body Dynamics Algorithms"; here every quantity is in W about O).
    Vector6d& F = data.c_F[ii];
    F.tail<3>() = data.c_mass[ii] * b + a.cross(data.c_first[ii]);
    F.head<3>() = data.c_I_O[ii] * a + data.c_first[ii].cross(b);
    M(vi, vi) = a.dot(F.head<3>()) + b.dot(F.tail<3>());
    for (int j = body.parent; j > 0; j = model.bodies[static_cast<std::size_t>(j)].parent) {
      const auto jj = static_cast<std::size_t>(j);
      const int vj = model.joints[static_cast<std::size_t>(model.bodies[jj].joint)].v_index;
      const double Mij = data.axis_W[jj].dot(F.head<3>()) + data.S_lin[jj].dot(F.tail<3>());
      M(vi, vj) = Mij;
      M(vj, vi) = Mij;
    }
    // Base rows: [force; torque about the base origin].
    M.block<3, 1>(0, vi) = F.tail<3>();
    M.block<3, 1>(3, vi) = F.head<3>();
    M.block<1, 3>(vi, 0) = F.tail<3>().transpose();
    M.block<1, 3>(vi, 3) = F.head<3>().transpose();
    // Centroidal momentum matrix column (Wensing & Orin 2016, eq. 25): shift L_O to the CoM.
    A_G.block<3, 1>(0, vi) = F.tail<3>();
    A_G.block<3, 1>(3, vi) = F.head<3>() - c_G.cross(F.tail<3>());
  }
  const Matrix3d first_x = Skew(first);
  M.topLeftCorner<3, 3>() = m_tot * Matrix3d::Identity();
  M.block<3, 3>(0, 3) = -first_x;
  M.block<3, 3>(3, 0) = first_x;
  // Rounding makes the composite inertia asymmetric in the last bit; M and I_G are kept exactly
  // symmetric.
  const Matrix3d I_O = 0.5 * (data.c_I_O[0] + data.c_I_O[0].transpose());
  M.block<3, 3>(3, 3) = I_O;

  data.I_G = I_O;
  data.I_G.noalias() += m_tot * c_G * c_G.transpose();
  data.I_G.diagonal().array() -= m_tot * c_G.squaredNorm();
  data.I_G = 0.5 * (data.I_G + data.I_G.transpose()).eval();
  A_G.block<3, 3>(0, 0) = m_tot * Matrix3d::Identity();
  A_G.block<3, 3>(0, 3) = -first_x;
  A_G.block<3, 3>(3, 0).setZero();
  A_G.block<3, 3>(3, 3) = data.I_G;
  data.p_WCm = data.p_WO + c_G;
  data.J_Cm = A_G.topRows<3>() / m_tot;
}

void NonlinearEffects(const Model& model, Data& data) {
  CheckData(model, data, "dyn::NonlinearEffects");
  if (!data.velocities_valid) {
    throw std::logic_error("dyn::NonlinearEffects: call ForwardVelocities after ForwardKinematics");
  }
  // Gravity as an upward acceleration of the ground (Featherstone's trick).
  Vector6d a_g = Vector6d::Zero();
  a_g[5] = model.gravity;
  const int nb = model.num_bodies();
  Vector6d momentum_O = Vector6d::Zero();
  Vector3d first = Vector3d::Zero();
  for (int i = 0; i < nb; ++i) {
    const auto ii = static_cast<std::size_t>(i);
    const double m = model.bodies[ii].mass;
    const Vector6d IV = ApplyInertia(m, data.r_OC[ii], data.I_C_W[ii], data.V[ii]);
    const Vector6d a = data.A_bias[ii] + a_g;
    data.F[ii] = ApplyInertia(m, data.r_OC[ii], data.I_C_W[ii], a) + CrossForce(data.V[ii], IV);
    momentum_O += IV;
    first += m * data.r_OC[ii];
  }
  for (int i = nb - 1; i > 0; --i) {
    const auto ii = static_cast<std::size_t>(i);
    const Body& body = model.bodies[ii];
    data.F[static_cast<std::size_t>(body.parent)] += data.F[ii];
    const int vi = model.joints[static_cast<std::size_t>(body.joint)].v_index;
    data.h[vi] = data.axis_W[ii].dot(data.F[ii].head<3>()) + data.S_lin[ii].dot(data.F[ii].tail<3>());
  }
  const Vector6d& F0 = data.F[0];
  data.h.head<3>() = F0.tail<3>();
  data.h.segment<3>(3) = F0.head<3>();

  const double m_tot = data.total_mass;
  const Vector3d c_G = first / m_tot;
  // Rate of change of the momentum about O at v-dot = 0 is the base wrench without gravity
  // (Wensing & Orin 2016, eq. 12); shift to the CoM (c-dot is parallel to p, so no extra term).
  const Vector3d g_up(0.0, 0.0, model.gravity);
  const Vector3d p_dot = F0.tail<3>() - m_tot * g_up;
  const Vector3d L_O_dot = F0.head<3>() - first.cross(g_up);
  data.A_G_dot_v.head<3>() = p_dot;
  data.A_G_dot_v.tail<3>() = L_O_dot - c_G.cross(p_dot);
  data.h_G.head<3>() = momentum_O.tail<3>();
  data.h_G.tail<3>() = momentum_O.head<3>() - c_G.cross(momentum_O.tail<3>());
  data.v_WCm = momentum_O.tail<3>() / m_tot;
}

Eigen::Isometry3d FramePose(const Model& model, const Data& data, int frame) {
  CheckFrame(model, frame, "dyn::FramePose");
  const Frame& f = model.frames[static_cast<std::size_t>(frame)];
  const auto b = static_cast<std::size_t>(f.body);
  Eigen::Isometry3d X_WF;
  X_WF.linear() = data.R_WB[b] * f.R_BF;
  X_WF.translation() = data.p_WB[b] + data.R_WB[b] * f.p_BF;
  X_WF.makeAffine();
  return X_WF;
}

void FrameJacobian(const Model& model, const Data& data, int frame, Matrix6Xd& J) {
  CheckFrame(model, frame, "dyn::FrameJacobian");
  if (J.cols() != model.nv) J.resize(6, model.nv);
  const Frame& f = model.frames[static_cast<std::size_t>(frame)];
  const auto b = static_cast<std::size_t>(f.body);
  const Vector3d r_OF = data.r_OB[b] + data.R_WB[b] * f.p_BF;
  J.setZero();
  for (int j = f.body; j > 0; j = model.bodies[static_cast<std::size_t>(j)].parent) {
    const auto jj = static_cast<std::size_t>(j);
    const int vj = model.joints[static_cast<std::size_t>(model.bodies[jj].joint)].v_index;
    J.block<3, 1>(0, vj) = data.S_lin[jj] + data.axis_W[jj].cross(r_OF);
    J.block<3, 1>(3, vj) = data.axis_W[jj];
  }
  J.block<3, 3>(0, 0).setIdentity();
  J.block<3, 3>(0, 3) = -Skew(r_OF);
  J.block<3, 3>(3, 3).setIdentity();
}

Vector6d FrameVelocity(const Model& model, const Data& data, int frame) {
  CheckFrame(model, frame, "dyn::FrameVelocity");
  const Frame& f = model.frames[static_cast<std::size_t>(frame)];
  const auto b = static_cast<std::size_t>(f.body);
  const Vector3d r_OF = data.r_OB[b] + data.R_WB[b] * f.p_BF;
  const Vector6d& V = data.V[b];
  Vector6d out;
  out.head<3>() = V.tail<3>() + V.head<3>().cross(r_OF);
  out.tail<3>() = V.head<3>();
  return out;
}

Vector6d FrameBias(const Model& model, const Data& data, int frame) {
  CheckFrame(model, frame, "dyn::FrameBias");
  const Frame& f = model.frames[static_cast<std::size_t>(frame)];
  const auto b = static_cast<std::size_t>(f.body);
  const Vector3d r_OF = data.r_OB[b] + data.R_WB[b] * f.p_BF;
  const Vector6d& V = data.V[b];
  const Vector6d& A = data.A_bias[b];
  const Vector3d v_F = V.tail<3>() + V.head<3>().cross(r_OF);
  Vector6d out;
  // Classical acceleration of the frame origin from the spatial acceleration about O.
  out.head<3>() = A.tail<3>() + A.head<3>().cross(r_OF) + V.head<3>().cross(v_F);
  out.tail<3>() = A.head<3>();
  return out;
}

void Update(const Model& model, Data& data, const Eigen::Ref<const Eigen::VectorXd>& q,
            const Eigen::Ref<const Eigen::VectorXd>& v) {
  CheckData(model, data, "dyn::Update");
  CheckSize(q.size(), model.nq, "q", "dyn::Update");
  CheckSize(v.size(), model.nv, "v", "dyn::Update");
  ForwardKinematics(model, data, q);
  ForwardVelocities(model, data, v);
  CompositeRigidBody(model, data);
  NonlinearEffects(model, data);
  for (std::size_t k = 0; k < data.task_frames.size(); ++k) {
    const int frame = data.task_frames[k];
    data.X_WF[k] = FramePose(model, data, frame);
    FrameJacobian(model, data, frame, data.J_F[k]);
    data.J_F_dot_v[k] = FrameBias(model, data, frame);
  }
}

}  // namespace stork::dyn
