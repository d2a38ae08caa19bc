#include "sim/contact_forces.h"

#include <algorithm>
#include <cmath>

namespace stork::sim {

using SimTK::SpatialVec;
using SimTK::Vec3;

SphereBoxContact ComputeSphereBoxContact(const Vec3& p_BxS, double radius, const Vec3& h) {
  SphereBoxContact c;
  Vec3 closest;
  bool inside = true;
  for (int i = 0; i < 3; ++i) {
    closest[i] = std::clamp(p_BxS[i], -h[i], h[i]);
    if (closest[i] != p_BxS[i]) inside = false;
  }
  if (!inside) {
    const Vec3 d = p_BxS - closest;
    const double dist = d.norm();
    if (dist >= radius) return c;
    c.touching = true;
    c.depth = radius - dist;
    c.normal = d / dist;
    c.point = closest - 0.5 * c.depth * c.normal;  // middle of the overlap
    return c;
  }
  // Centre inside the box: leave through the nearest face.
  int axis = 0;
  double best = h[0] - std::abs(p_BxS[0]);
  for (int i = 1; i < 3; ++i) {
    const double gap = h[i] - std::abs(p_BxS[i]);
    if (gap < best) {
      best = gap;
      axis = i;
    }
  }
  const double sign = p_BxS[axis] >= 0.0 ? 1.0 : -1.0;
  c.touching = true;
  c.depth = radius + best;
  c.normal = Vec3(0);
  c.normal[axis] = sign;
  // Overlap spans from the sphere's deepest point (centre - r n) to the face: take its middle.
  c.point = p_BxS + (0.5 * (best - radius)) * c.normal;
  return c;
}

SphereBoxForce::SphereBoxForce(const SimTK::GeneralForceSubsystem& forces,
                               const SimTK::MobilizedBody& box_body, const SimTK::Transform& X_BBx,
                               const Vec3& half_extents, const SimTK::MobilizedBody& ball_body,
                               double stiffness, double dissipation)
    : forces_(forces),
      box_body_(box_body),
      X_BBx_(X_BBx),
      half_extents_(half_extents),
      ball_body_(ball_body),
      stiffness_(stiffness),
      dissipation_(dissipation) {}

bool SphereBoxForce::Evaluate(const SimTK::State& state, Vec3& f_ball_W, Vec3& p_contact_W) const {
  if (!enabled_) return false;
  const SimTK::Transform X_WBx = box_body_.getBodyTransform(state) * X_BBx_;
  const Vec3 p_WS = ball_body_.getBodyOriginLocation(state);
  const Vec3 p_BxS = ~X_WBx * p_WS;
  const SphereBoxContact c = ComputeSphereBoxContact(p_BxS, radius_, half_extents_);
  if (!c.touching) return false;
  const Vec3 n_W = X_WBx.R() * c.normal;
  p_contact_W = X_WBx * c.point;
  // Relative velocity of the ball's material point vs the box's material point at the contact.
  const Vec3 v_ball = ball_body_.getBodyOriginVelocity(state);  // point mass: no spin term
  const Vec3 v_box = box_body_.findStationVelocityInGround(
      state, box_body_.findStationAtGroundPoint(state, p_contact_W));
  const double depth_rate = -SimTK::dot(v_ball - v_box, n_W);
  const double fn = HuntCrossleyForce(stiffness_, dissipation_, c.depth, depth_rate);
  if (fn <= 0.0) return false;
  f_ball_W = fn * n_W;
  return true;
}

Vec3 SphereBoxForce::ForceOnBox(const SimTK::State& state) const {
  Vec3 f(0), p(0);
  if (!Evaluate(state, f, p)) return Vec3(0);
  return -f;
}

void SphereBoxForce::calcForce(const SimTK::State& state,
                               SimTK::Vector_<SpatialVec>& body_forces,
                               SimTK::Vector_<Vec3>& /*particle_forces*/,
                               SimTK::Vector& /*mobility_forces*/) const {
  Vec3 f(0), p(0);
  if (!Evaluate(state, f, p)) return;
  body_forces[ball_body_.getMobilizedBodyIndex()][1] += ball_force_scale_ * f;
  const Vec3 r = p - box_body_.getBodyOriginLocation(state);
  body_forces[box_body_.getMobilizedBodyIndex()] += SpatialVec(SimTK::cross(r, -f), -f);
}

SimTK::Real SphereBoxForce::calcPotentialEnergy(const SimTK::State&) const { return 0.0; }

void SphereBoxForce::realizeTopology(SimTK::State& state) const {
  z_impulse_ = forces_.allocateZ(state, SimTK::Vector(3, 0.0));
}

void SphereBoxForce::realizeAcceleration(const SimTK::State& state) const {
  const Vec3 f = ForceOnBox(state);
  SimTK::Vector& zdot = forces_.updZDot(state);
  for (int i = 0; i < 3; ++i) zdot[z_impulse_ + i] = f[i];
}

Vec3 SphereBoxForce::Impulse(const SimTK::State& state) const {
  const SimTK::Vector& z = forces_.getZ(state);
  return Vec3(z[z_impulse_], z[z_impulse_ + 1], z[z_impulse_ + 2]);
}

void SphereBoxForce::ResetImpulse(SimTK::State& state) const {
  SimTK::Vector& z = forces_.updZ(state);
  for (int i = 0; i < 3; ++i) z[z_impulse_ + i] = 0.0;
}

GroundContactForce::GroundContactForce(const SimTK::GeneralForceSubsystem& forces,
                                       std::vector<SoleSphere> spheres,
                                       const GroundContactParams& params)
    : forces_(forces), spheres_(std::move(spheres)), params_(params) {}

void GroundContactForce::realizeTopology(SimTK::State& state) const {
  anchors_index_ = forces_.allocateDiscreteVariable(
      state, SimTK::Stage::Dynamics, new SimTK::Value<std::vector<Anchor>>(std::vector<Anchor>(spheres_.size())));
}

const std::vector<GroundContactForce::Anchor>* GroundContactForce::Anchors(
    const SimTK::State& state) const {
  if (params_.friction != FrictionModel::kBristle) return nullptr;
  return &forces_.getDiscreteVariable(state, anchors_index_).getValue<std::vector<Anchor>>();
}

bool GroundContactForce::Touch(const SimTK::Transform& X_WB, const SpatialVec& V_WB, std::size_t i,
                               Contact& c) const {
  const Vec3 c_W = X_WB * spheres_[i].p_BS;
  c.depth = params_.radius - c_W[2];
  if (c.depth <= 0.0) return false;
  // Contact point: middle of the overlap, on the sphere's vertical through its centre.
  c.p_W = Vec3(c_W[0], c_W[1], -0.5 * c.depth);
  c.v_W = V_WB[1] + SimTK::cross(V_WB[0], c.p_W - X_WB.p());
  c.fn = HuntCrossleyForce(params_.stiffness, params_.dissipation, c.depth, -c.v_W[2]);
  return c.fn > 0.0;
}

SimTK::Vec2 GroundContactForce::Friction(const SimTK::Transform& X_WB, const Contact& c,
                                         const Anchor& a) const {
  const GroundContactParams& g = params_;
  const double vx = c.v_W[0], vy = c.v_W[1];
  const double vt2 = vx * vx + vy * vy;
  if (g.friction == FrictionModel::kRegularised) {
    if (!(vt2 > 0.0)) return SimTK::Vec2(0, 0);
    const double vt = std::sqrt(vt2);
    const double sr = vt / g.transition_velocity;
    const double mu = std::min(sr, 1.0) *
                          (g.dynamic_friction +
                           2.0 * (g.static_friction - g.dynamic_friction) / (1.0 + sr * sr)) +
                      g.viscous_friction * vt;
    const double ft = mu * c.fn / vt;
    return SimTK::Vec2(-ft * vx, -ft * vy);
  }
  const double kt = g.tangential_stiffness_ratio * 1.5 * g.stiffness * std::sqrt(c.depth);
  const double bt = kt * g.tangential_dissipation * c.depth;
  SimTK::Vec2 f(-bt * vx, -bt * vy);
  if (a.valid) {
    const Vec3 s_W = X_WB * a.s_B;
    f[0] -= kt * (s_W[0] - a.a_W[0]);
    f[1] -= kt * (s_W[1] - a.a_W[1]);
  }
  const double limit =
      (a.sliding ? g.dynamic_friction + g.viscous_friction * std::sqrt(vt2) : g.static_friction) * c.fn;
  const double fm2 = f[0] * f[0] + f[1] * f[1];
  if (fm2 > limit * limit) f *= limit / std::sqrt(fm2);
  return f;
}

bool GroundContactForce::Evaluate(const SimTK::State& state, const std::vector<Anchor>* anchors,
                                  std::size_t i, Vec3& f_W, Vec3& p_W) const {
  const SoleSphere& s = spheres_[i];
  const SimTK::Transform& X_WB = s.body.getBodyTransform(state);
  Contact c;
  if (!Touch(X_WB, s.body.getBodyVelocity(state), i, c)) return false;
  static const Anchor kNone;
  const SimTK::Vec2 ft = Friction(X_WB, c, anchors ? (*anchors)[i] : kNone);
  f_W = Vec3(ft[0], ft[1], c.fn);
  p_W = c.p_W;
  return true;
}

bool GroundContactForce::SphereForce(const SimTK::State& state, std::size_t i, Vec3& f_W,
                                     Vec3& p_W) const {
  return Evaluate(state, Anchors(state), i, f_W, p_W);
}

void GroundContactForce::UpdateAnchors(SimTK::State& state) const {
  if (params_.friction != FrictionModel::kBristle) return;
  const GroundContactParams& g = params_;
  std::vector<Anchor>& anchors =
      forces_.updDiscreteVariable(state, anchors_index_).updValue<std::vector<Anchor>>();
  for (std::size_t i = 0; i < spheres_.size(); ++i) {
    Anchor& a = anchors[i];
    const SoleSphere& s = spheres_[i];
    const SimTK::Transform& X_WB = s.body.getBodyTransform(state);
    Contact c;
    if (!Touch(X_WB, s.body.getBodyVelocity(state), i, c)) {
      a = Anchor();  // lift-off forgets the anchor
      continue;
    }
    if (!a.valid) {  // touch-down: anchor the material point at the contact
      a.valid = true;
      a.sliding = false;
      a.s_B = ~X_WB * c.p_W;
      a.a_W = SimTK::Vec2(c.p_W[0], c.p_W[1]);
      continue;
    }
    const Vec3 s_W = X_WB * a.s_B;
    const SimTK::Vec2 d(s_W[0] - a.a_W[0], s_W[1] - a.a_W[1]);
    const double kt = g.tangential_stiffness_ratio * 1.5 * g.stiffness * std::sqrt(c.depth);
    const double fs = kt * d.norm();
    const double vt = std::sqrt(c.v_W[0] * c.v_W[0] + c.v_W[1] * c.v_W[1]);
    if (!a.sliding && fs > g.static_friction * c.fn) {
      a.sliding = true;
    } else if (a.sliding && vt < g.transition_velocity) {
      a.sliding = false;  // slip stopped: stuck again where it is
    }
    if (!a.sliding) continue;
    const double limit = (g.dynamic_friction + g.viscous_friction * vt) * c.fn;
    if (fs > limit) {
      // Slip: re-anchor at the current contact point with the spring at the dynamic limit.
      const double keep = limit / fs;
      a.s_B = ~X_WB * c.p_W;
      a.a_W = SimTK::Vec2(c.p_W[0] - keep * d[0], c.p_W[1] - keep * d[1]);
    }
  }
}

int GroundContactForce::SlidingSpheres(const SimTK::State& state) const {
  const std::vector<Anchor>* anchors = Anchors(state);
  if (!anchors) return 0;
  int n = 0;
  for (const Anchor& a : *anchors) n += a.valid && a.sliding ? 1 : 0;
  return n;
}

void GroundContactForce::calcForce(const SimTK::State& state,
                                   SimTK::Vector_<SpatialVec>& body_forces,
                                   SimTK::Vector_<Vec3>& /*particle_forces*/,
                                   SimTK::Vector& /*mobility_forces*/) const {
  const std::vector<Anchor>* anchors = Anchors(state);
  for (std::size_t i = 0; i < spheres_.size(); ++i) {
    Vec3 f(0), p(0);
    if (!Evaluate(state, anchors, i, f, p)) continue;
    const SoleSphere& s = spheres_[i];
    const Vec3 r = p - s.body.getBodyTransform(state).p();
    body_forces[s.body.getMobilizedBodyIndex()] += SpatialVec(SimTK::cross(r, f), f);
  }
}

SimTK::Real GroundContactForce::calcPotentialEnergy(const SimTK::State& state) const {
  // Elastic part of the Hertz law (integral of k d^1.5 = 0.4 k d^2.5) and of the bristle springs.
  const std::vector<Anchor>* anchors = Anchors(state);
  double e = 0.0;
  for (std::size_t i = 0; i < spheres_.size(); ++i) {
    const SoleSphere& s = spheres_[i];
    const SimTK::Transform& X_WB = s.body.getBodyTransform(state);
    const double depth = params_.radius - (X_WB * s.p_BS)[2];
    if (depth <= 0.0) continue;
    e += 0.4 * params_.stiffness * depth * depth * std::sqrt(depth);
    if (anchors && (*anchors)[i].valid) {
      const Anchor& a = (*anchors)[i];
      const Vec3 s_W = X_WB * a.s_B;
      const double kt = params_.tangential_stiffness_ratio * 1.5 * params_.stiffness * std::sqrt(depth);
      e += 0.5 * kt * (SimTK::square(s_W[0] - a.a_W[0]) + SimTK::square(s_W[1] - a.a_W[1]));
    }
  }
  return e;
}

void PushForce::calcForce(const SimTK::State& state, SimTK::Vector_<SpatialVec>& body_forces,
                          SimTK::Vector_<Vec3>& /*particle_forces*/,
                          SimTK::Vector& /*mobility_forces*/) const {
  if (!active_) return;
  const SimTK::MobilizedBody& b = matter_.getMobilizedBody(body_);
  b.applyForceToBodyPoint(state, p_BP_, f_W_, body_forces);
}

}  // namespace stork::sim
