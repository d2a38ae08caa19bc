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

GroundContactForce::GroundContactForce(std::vector<SoleSphere> spheres,
                                       const GroundContactParams& params)
    : spheres_(std::move(spheres)), params_(params) {}

bool GroundContactForce::SphereForce(const SimTK::State& state, std::size_t i, Vec3& f_W,
                                     Vec3& p_W) const {
  const SoleSphere& s = spheres_[i];
  const Vec3 c_W = s.body.findStationLocationInGround(state, s.p_BS);
  const double depth = params_.radius - c_W[2];
  if (depth <= 0.0) return false;
  // Contact point: middle of the overlap, on the sphere's vertical through its centre.
  p_W = Vec3(c_W[0], c_W[1], -0.5 * depth);
  const Vec3 p_B = s.body.findStationAtGroundPoint(state, p_W);
  const Vec3 v = s.body.findStationVelocityInGround(state, p_B);
  const double fn = HuntCrossleyForce(params_.stiffness, params_.dissipation, depth, -v[2]);
  if (fn <= 0.0) return false;
  f_W = Vec3(0, 0, fn);
  const double vt2 = v[0] * v[0] + v[1] * v[1];
  if (vt2 > 0.0) {
    const double vt = std::sqrt(vt2);
    const double sr = vt / params_.transition_velocity;
    const double mu = std::min(sr, 1.0) *
                          (params_.dynamic_friction +
                           2.0 * (params_.static_friction - params_.dynamic_friction) / (1.0 + sr * sr)) +
                      params_.viscous_friction * vt;
    const double ft = mu * fn / vt;
    f_W[0] = -ft * v[0];
    f_W[1] = -ft * v[1];
  }
  return true;
}

void GroundContactForce::calcForce(const SimTK::State& state,
                                   SimTK::Vector_<SpatialVec>& body_forces,
                                   SimTK::Vector_<Vec3>& /*particle_forces*/,
                                   SimTK::Vector& /*mobility_forces*/) const {
  for (std::size_t i = 0; i < spheres_.size(); ++i) {
    Vec3 f(0), p(0);
    if (!SphereForce(state, i, f, p)) continue;
    const SoleSphere& s = spheres_[i];
    const Vec3 r = p - s.body.getBodyOriginLocation(state);
    body_forces[s.body.getMobilizedBodyIndex()] += SpatialVec(SimTK::cross(r, f), f);
  }
}

SimTK::Real GroundContactForce::calcPotentialEnergy(const SimTK::State& state) const {
  // Elastic part of the Hertz law: integral of k d^1.5 = 0.4 k d^2.5.
  double e = 0.0;
  for (const SoleSphere& s : spheres_) {
    const double depth = params_.radius - s.body.findStationLocationInGround(state, s.p_BS)[2];
    if (depth > 0.0) e += 0.4 * params_.stiffness * depth * depth * std::sqrt(depth);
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
