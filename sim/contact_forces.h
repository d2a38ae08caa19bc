#pragma once
// Compliant contact laws written as Simbody custom forces:
//  - SphereBoxForce: a sphere (the pendulum ball) against a box fixed on a body (the torso's
//    URDF collision box). Simbody has no sphere-box contact, so the geometry is analytic.
//  - GroundContactForce: spheres on the soles against the ground half-space z <= 0.
// Both use the Hunt-Crossley normal law with the Hertz exponent, f_n = k d^1.5 (1 + 1.5 c d_dot)
// (clamped at 0), d the penetration depth [m], d_dot its rate [m/s].

#include <array>
#include <cmath>
#include <vector>

#include <Simbody.h>

namespace stork::sim {

/// Result of the analytic sphere-box law, everything in the box frame Bx (centre of the box).
struct SphereBoxContact {
  bool touching = false;
  double depth = 0.0;              ///< penetration [m], > 0 when touching
  SimTK::Vec3 normal{0, 0, 0};     ///< unit, from the box towards the sphere centre
  SimTK::Vec3 point{0, 0, 0};      ///< contact point: middle of the overlap [m]
};

/// Geometry of a sphere of radius `radius` centred at `p_BxS` against the box [-h, h] (box frame).
/// Outside the box the normal joins the closest box point to the centre; a centre inside the box
/// is pushed out through the nearest face.
SphereBoxContact ComputeSphereBoxContact(const SimTK::Vec3& p_BxS, double radius,
                                         const SimTK::Vec3& half_extents);

/// Hunt-Crossley normal force magnitude [N] for depth d [m] and depth rate d_dot [m/s].
inline double HuntCrossleyForce(double stiffness, double dissipation, double d, double d_dot) {
  if (d <= 0.0) return 0.0;
  const double f = stiffness * d * std::sqrt(d) * (1.0 + 1.5 * dissipation * d_dot);
  return f > 0.0 ? f : 0.0;
}

/// Frictionless sphere-box compliant contact between a ball body and a box on another body, with
/// the ball's share of the force multiplied by `ball_force_scale` (1 / ball mass for a unit-mass
/// ball body: the point-mass pendulum's dynamics are linear in its mass, so this is exact).
/// The force on the box body is integrated into z variables (impulse, in W) for measurement.
class SphereBoxForce : public SimTK::Force::Custom::Implementation {
 public:
  /// `X_BBx`: box centre frame in the box body's frame; `half_extents` [m].
  SphereBoxForce(const SimTK::GeneralForceSubsystem& forces, const SimTK::MobilizedBody& box_body,
                 const SimTK::Transform& X_BBx, const SimTK::Vec3& half_extents,
                 const SimTK::MobilizedBody& ball_body, double stiffness, double dissipation);

  /// Runtime parameters. Change them only between integrator steps and then invalidate the
  /// state's Dynamics stage (the simulator does: Integrator::reinitialize(Stage::Dynamics)).
  void set_enabled(bool on) { enabled_ = on; }
  void set_radius(double r) { radius_ = r; }
  void set_ball_force_scale(double s) { ball_force_scale_ = s; }
  bool enabled() const { return enabled_; }

  /// Force on the box body at its contact point, in W [N] (zero when not touching).
  /// `state` realised to Velocity.
  SimTK::Vec3 ForceOnBox(const SimTK::State& state) const;
  /// Integral of ForceOnBox since the z variables were last zeroed, in W [N s].
  SimTK::Vec3 Impulse(const SimTK::State& state) const;
  /// Zeroes the impulse integral (a z change: reinitialize the integrator afterwards).
  void ResetImpulse(SimTK::State& state) const;

  void calcForce(const SimTK::State& state, SimTK::Vector_<SimTK::SpatialVec>& body_forces,
                 SimTK::Vector_<SimTK::Vec3>& particle_forces,
                 SimTK::Vector& mobility_forces) const override;
  SimTK::Real calcPotentialEnergy(const SimTK::State& state) const override;
  void realizeTopology(SimTK::State& state) const override;
  void realizeAcceleration(const SimTK::State& state) const override;

 private:
  // Force on the ball in W and the contact point in W; false when not touching.
  bool Evaluate(const SimTK::State& state, SimTK::Vec3& f_ball_W, SimTK::Vec3& p_contact_W) const;

  const SimTK::GeneralForceSubsystem& forces_;
  SimTK::MobilizedBody box_body_;
  SimTK::Transform X_BBx_;
  SimTK::Vec3 half_extents_;
  SimTK::MobilizedBody ball_body_;
  double stiffness_;
  double dissipation_;
  double radius_ = 0.1;
  double ball_force_scale_ = 1.0;
  bool enabled_ = true;
  mutable SimTK::ZIndex z_impulse_;
};

/// One sole sphere: its foot (index 0 left, 1 right), body and centre in the body frame.
struct SoleSphere {
  int foot = 0;
  SimTK::MobilizedBody body;
  SimTK::Vec3 p_BS{0, 0, 0};
};

/// Friction law of GroundContactForce.
enum class FrictionModel {
  /// Elastic stick-slip (default): each touching sphere is tied to a ground anchor by a
  /// tangential spring-damper (Mindlin's tangential stiffness of the Hertz contact), bounded by
  /// Coulomb's law; anchors move only when the spring exceeds the friction limit (slip).
  kBristle,
  /// Simbody's regularised Stribeck law (a function of the slip velocity only; creeps).
  kRegularised,
};

/// Parameters of GroundContactForce (see GroundContactConfig).
struct GroundContactParams {
  double stiffness = 2e6;
  double dissipation = 1.0;
  double static_friction = 0.9;
  double dynamic_friction = 0.8;
  double viscous_friction = 0.0;
  double transition_velocity = 0.01;
  double radius = 0.01;
  FrictionModel friction = FrictionModel::kBristle;
  double tangential_stiffness_ratio = 2.0 / 3.0;  ///< k_t / k_n (Mindlin: 2 (1 - nu) / (2 - nu))
  double tangential_dissipation = 5.0;            ///< c_t [s/m]: damping = k_t c_t d
};

/// Sole spheres against the ground half-space z <= 0. Normal force: Hunt-Crossley (above).
///
/// Bristle friction (FrictionModel::kBristle): a touching sphere i carries an anchor, a material
/// station s_B of its body and a ground point a, both taken where the sphere touched down. The
/// tangential force is the spring-damper
///   f_t = -(k_t delta + b_t v_t),  delta = horizontal part of (X_WB s_B - a),
///   k_t = rho 1.5 k sqrt(d) (rho times the normal contact stiffness dF_n/dd: Mindlin's
///   tangential stiffness of a Hertz contact), b_t = k_t c_t d,
/// v_t the horizontal velocity of the body's material point at the contact, and |f_t| is clipped
/// to mu_s f_n (stuck) or (mu_d + mu_v |v_t|) f_n (sliding). The anchors are discrete state
/// variables updated between integrator steps (UpdateAnchors): a sphere whose spring exceeds
/// mu_s f_n starts sliding; while sliding its anchor is dragged so that the spring stays at the
/// dynamic limit, and it sticks again when its slip speed falls below transition_velocity;
/// lift-off forgets the anchor. A stuck sole holds a tangential load below mu_s f_n without
/// creeping (it deflects k_t^-1 f_t, ~10 um), and the spring is soft enough for a 1 ms explicit
/// step, unlike the regularised law's slope mu_s f_n / transition_velocity.
///
/// Regularised friction (FrictionModel::kRegularised, Simbody's CompliantContactSubsystem law):
/// f_t = -f_n [min(s, 1) (mu_d + 2 (mu_s - mu_d) / (1 + s^2)) + mu_v |v_t|] v_t / |v_t|,
/// s = |v_t| / transition_velocity.
class GroundContactForce : public SimTK::Force::Custom::Implementation {
 public:
  GroundContactForce(const SimTK::GeneralForceSubsystem& forces, std::vector<SoleSphere> spheres,
                     const GroundContactParams& params);

  /// Contact force of one sphere on its body, in W [N], and its point of application in W [m].
  /// `state` realised to Velocity. Returns false when the sphere does not touch.
  bool SphereForce(const SimTK::State& state, std::size_t i, SimTK::Vec3& f_W,
                   SimTK::Vec3& p_W) const;
  /// Moves the bristle anchors to the state (realised to Velocity): touch-down, slip, lift-off.
  /// Call between integrator steps (the stepper's post-step hook). No-op for kRegularised.
  void UpdateAnchors(SimTK::State& state) const;
  /// Spheres whose anchor is sliding now (diagnostics and tests).
  int SlidingSpheres(const SimTK::State& state) const;
  const std::vector<SoleSphere>& spheres() const { return spheres_; }
  const GroundContactParams& params() const { return params_; }

  void calcForce(const SimTK::State& state, SimTK::Vector_<SimTK::SpatialVec>& body_forces,
                 SimTK::Vector_<SimTK::Vec3>& particle_forces,
                 SimTK::Vector& mobility_forces) const override;
  SimTK::Real calcPotentialEnergy(const SimTK::State& state) const override;
  void realizeTopology(SimTK::State& state) const override;

  struct Anchor {
    bool valid = false;    ///< touching at the last update
    bool sliding = false;
    SimTK::Vec3 s_B{0, 0, 0};  ///< anchored material station in the body frame [m]
    SimTK::Vec2 a_W{0, 0};     ///< its ground anchor (x, y) in W [m]
  };

 private:
  struct Contact {
    SimTK::Vec3 p_W;   ///< contact point (middle of the overlap) in W
    SimTK::Vec3 v_W;   ///< velocity of the body's material point there
    double depth = 0;
    double fn = 0;
  };
  // Kinematics and normal force of sphere i; false when it does not touch (or f_n = 0).
  bool Touch(const SimTK::Transform& X_WB, const SimTK::SpatialVec& V_WB, std::size_t i,
             Contact& c) const;
  // Tangential force (x, y) for a touching sphere.
  SimTK::Vec2 Friction(const SimTK::Transform& X_WB, const Contact& c, const Anchor& a) const;
  bool Evaluate(const SimTK::State& state, const std::vector<Anchor>* anchors, std::size_t i,
                SimTK::Vec3& f_W, SimTK::Vec3& p_W) const;
  const std::vector<Anchor>* Anchors(const SimTK::State& state) const;

  const SimTK::GeneralForceSubsystem& forces_;
  std::vector<SoleSphere> spheres_;
  GroundContactParams params_;
  mutable SimTK::DiscreteVariableIndex anchors_index_;
};

/// Constant force of magnitude/direction set at run time on a body station (a push).
class PushForce : public SimTK::Force::Custom::Implementation {
 public:
  explicit PushForce(const SimTK::SimbodyMatterSubsystem& matter) : matter_(matter) {}
  /// Change only between steps, then invalidate Dynamics (see SphereBoxForce).
  void Set(SimTK::MobilizedBodyIndex body, const SimTK::Vec3& p_BP, const SimTK::Vec3& f_W) {
    body_ = body;
    p_BP_ = p_BP;
    f_W_ = f_W;
    active_ = true;
  }
  void Clear() { active_ = false; }
  bool active() const { return active_; }
  const SimTK::Vec3& force() const { return f_W_; }

  void calcForce(const SimTK::State& state, SimTK::Vector_<SimTK::SpatialVec>& body_forces,
                 SimTK::Vector_<SimTK::Vec3>& particle_forces,
                 SimTK::Vector& mobility_forces) const override;
  SimTK::Real calcPotentialEnergy(const SimTK::State&) const override { return 0.0; }

 private:
  const SimTK::SimbodyMatterSubsystem& matter_;
  SimTK::MobilizedBodyIndex body_;
  SimTK::Vec3 p_BP_{0, 0, 0};
  SimTK::Vec3 f_W_{0, 0, 0};
  bool active_ = false;
};

}  // namespace stork::sim
