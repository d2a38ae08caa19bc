#include "in_process_loop.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <stdexcept>


namespace stork::loop {
namespace {

std::string Join(const std::string& dir, const std::string& file) {
  return dir.empty() ? file : dir + "/" + file;
}

double Percentile(std::vector<double>& v, double p) {
  if (v.empty()) return 0.0;
  const std::size_t k =
      std::min(v.size() - 1, static_cast<std::size_t>(std::floor(p * static_cast<double>(v.size()))));
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
  return v[k];
}

std::string JsonEscape(const std::string& in) {
  std::string out;
  for (const char c : in) {
    if (c == '"' || c == '\\') {
      out += '\\';
      out += c;
    } else if (static_cast<unsigned char>(c) < 0x20) {
      out += ' ';
    } else {
      out += c;
    }
  }
  return out;
}

}  // namespace

std::string LoopSummary::ToJson() const {
  std::ostringstream o;
  o.precision(9);
  o << "{\n"
    << "  \"survived\": " << (survived ? "true" : "false") << ",\n"
    << "  \"failure\": \"" << failure << "\",\n"
    << "  \"failure_time\": " << failure_time << ",\n"
    << "  \"failure_detail\": \"" << JsonEscape(failure_detail) << "\",\n"
    << "  \"one_foot_time\": " << one_foot_time << ",\n"
    << "  \"hold_time\": " << hold_time << ",\n"
    << "  \"max_com_error_hold\": " << max_com_error_hold << ",\n"
    << "  \"max_com_error_hold_xy\": " << max_com_error_hold_xy << ",\n"
    << "  \"max_com_error_hold_z\": " << max_com_error_hold_z << ",\n"
    << "  \"impulse\": " << impulse << ",\n"
    << "  \"peak_force\": " << peak_force << ",\n"
    << "  \"contact_time\": " << contact_time << ",\n"
    << "  \"max_com_excursion\": " << max_com_excursion << ",\n"
    << "  \"recovery_time\": " << recovery_time << ",\n"
    << "  \"simulated_s\": " << simulated << ",\n"
    << "  \"wall_s\": " << wall << ",\n"
    << "  \"rtf\": " << rtf << ",\n"
    << "  \"wbc_us_p50\": " << wbc_us_p50 << ",\n"
    << "  \"wbc_us_p99\": " << wbc_us_p99 << ",\n"
    << "  \"wbc_us_p999\": " << wbc_us_p999 << ",\n"
    << "  \"wbc_us_max\": " << wbc_us_max << ",\n"
    << "  \"mpc_us_p50\": " << mpc_us_p50 << ",\n"
    << "  \"mpc_us_p99\": " << mpc_us_p99 << ",\n"
    << "  \"mpc_us_max\": " << mpc_us_max << ",\n"
    << "  \"safe_ticks\": " << safe_ticks << ",\n"
    << "  \"gap_ticks\": " << gap_ticks << ",\n"
    << "  \"level1_failures\": " << level1_failures << ",\n"
    << "  \"rejected_commands\": " << rejected_commands << ",\n"
    << "  \"clipped_commands\": " << clipped_commands << "\n"
    << "}\n";
  return o.str();
}

double BisectMass(double lo, double hi, double tolerance,
                  const std::function<bool(double)>& survives) {
  if (!survives(lo)) return lo - 1.0;
  if (survives(hi)) return hi;
  while (hi - lo > tolerance) {
    const double mid = 0.5 * (lo + hi);
    if (survives(mid)) {
      lo = mid;
    } else {
      hi = mid;
    }
  }
  return lo;
}

double RecoveryTime(const std::vector<RecoverySample>& samples, double contact_time) {
  if (samples.empty() || samples.back().t - contact_time < kRecoverySettleWindow) return -1.0;
  const double t_end = samples.back().t;
  Eigen::Vector2d settled = Eigen::Vector2d::Zero();
  int n = 0;
  for (const RecoverySample& s : samples) {
    if (s.t >= t_end - kRecoverySettleWindow) {
      settled += s.com;
      ++n;
    }
  }
  settled /= static_cast<double>(n);
  const auto ok = [&](const RecoverySample& s) {
    return s.com_velocity.norm() < kRecoverySpeed && (s.com - settled).norm() < kRecoveryDistance;
  };
  if (!ok(samples.back())) return -1.0;
  std::size_t first = samples.size() - 1;
  while (first > 0 && ok(samples[first - 1])) --first;
  return std::max(0.0, samples[first].t - contact_time);
}

std::uint64_t CommandGapFirstTick(const CommandGap& gap, double period) {
  return static_cast<std::uint64_t>(std::llround(gap.time / period));
}

void ValidateCommandGaps(const std::vector<CommandGap>& gaps, double period, double duration) {
  const auto n_ticks = static_cast<std::uint64_t>(std::llround(duration / period));
  std::uint64_t free_from = 1;  // tick 0's command comes first: the hold needs one
  for (const CommandGap& g : gaps) {
    const std::string what = "command gap " + std::to_string(g.time) + " s, " + std::to_string(g.ticks) +
                             " ticks (hold " + std::to_string(g.hold_ticks) + "): ";
    if (!std::isfinite(g.time) || g.time < 0.0 || g.ticks < 1 || g.hold_ticks < 0) {
      throw CommandGapError(what + "needs a finite time >= 0, ticks >= 1 and hold_ticks >= 0");
    }
    const std::uint64_t first = CommandGapFirstTick(g, period);
    if (first < free_from) {
      throw CommandGapError(what + "starts before tick " + std::to_string(free_from) +
                            " (gaps in time order, with at least one controller tick before each)");
    }
    const std::uint64_t end = first + static_cast<std::uint64_t>(g.ticks);
    if (end > n_ticks) {
      throw CommandGapError(what + "ends after the run (" + std::to_string(n_ticks) + " ticks)");
    }
    free_from = end + 1;
  }
}

InProcessLoop::InProcessLoop(const LoopOptions& options) : options_(options) {
  sim_config_ = sim::LoadSimConfig(Join(options_.config_dir, "sim.yaml"));
  sim_ = std::make_unique<sim::Simulator>(sim_config_);
  ValidateCommandGaps(options_.command_gaps, sim_config_.control_period, options_.duration);
  stack_ = std::make_unique<ControllerStack>(options_.config_dir, options_.scheme,
                                             options_.wbc_config, options_.planner_config);
}

InProcessLoop::~InProcessLoop() = default;

LoopSummary InProcessLoop::Run() {
  LoopSummary sum;
  sim_->Reset();
  stack_->Reset();
  const double period = sim_config_.control_period;
  const auto n_ticks = static_cast<std::uint64_t>(std::llround(options_.duration / period));
  std::vector<double> wbc_us, mpc_us;
  wbc_us.reserve(n_ticks);
  mpc_us.reserve(n_ticks);
  std::vector<RecoverySample> recovery;
  recovery.reserve(n_ticks);
  commands_.clear();
  if (record_commands_) commands_.reserve(n_ticks);

  std::ofstream csv;
  if (!options_.csv_path.empty()) {
    csv.open(options_.csv_path);
    if (!csv) throw std::runtime_error("cannot write " + options_.csv_path);
    csv << "t,phase,com_x,com_y,com_z,com_ref_x,com_ref_y,com_ref_z,swing_x,swing_y,swing_z,"
           "swing_ref_x,swing_ref_y,swing_ref_z,L_x,L_y,L_z,mpc_us,wbc_us,l1,l2,l3,plan_used,"
           "normal_left,normal_right,torso_tilt,excursion,res1,res2,res3,torso_err_x,torso_err_y,"
           "torso_err_z,q0,q1,q2,q3,q4,q5,q6,q7,q8,q9,stance_slip,stance_tilt,stance_friction_use,"
           "cop_x,cop_y,cop_cmd_x,cop_cmd_y,stance_yaw,tau_use,tau_use_joint,swing_ref_vx,"
           "swing_ref_vy,swing_ref_vz,swing_ref_ax,swing_ref_ay,swing_ref_az,mpc_com_x,mpc_com_y,"
           "mpc_com_z,mpc_swing_end_x,mpc_swing_end_y,mpc_swing_end_z,com_vx,com_vy,com_vz,leg_model,leg_true,tauz_cmd,tauz_meas,fz_meas\n";
    csv.precision(6);
  }

  bool ball_started = false;
  bool push_started = false;
  bool sim_error = false;
  SensorSample hooked_sense;
  const auto wall0 = std::chrono::steady_clock::now();
  const double hold_start = stack_->wbc().stand().hold_start_time();
  // Command gaps as tick ranges [first, end) (ValidateCommandGaps: in order, apart, inside the run,
  // none before tick 1); the gap in progress and the safe mode's state.
  std::size_t next_gap = 0;
  std::uint64_t gap_first = 0, gap_end = 0;
  int gap_hold_ticks = 0;
  bool in_safe = false;
  JointVector safe_q = JointVector::Zero(), last_tau = JointVector::Zero();
  sim::SafeModeGains safe_gains = sim::SafeModeGainsOf(sim_config_);
  safe_gains.ramp_ticks = options_.safe_mode_ramp_ticks;
  // One-foot time, hold time, excursion and recovery samples from the exact state; whether the
  // ball (or push) has made contact.
  const auto track_truth = [&](double t) {
    const sim::GroundTruthSample& truth = sim_->Truth();
    if (truth.one_foot_phase && sum.one_foot_time < 0.0) sum.one_foot_time = t;
    if (truth.one_foot_phase) sum.hold_time += period;
    const std::optional<sim::DisturbanceOutcome>& dist = sim_->CurrentDisturbance();
    const bool hit = dist && dist->contact_start_time >= 0.0;
    if (hit) {
      sum.max_com_excursion = std::max(sum.max_com_excursion, truth.com_excursion);
      RecoverySample r;
      r.t = t;
      r.com = truth.com_position.head<2>();
      r.com_velocity = truth.com_velocity.head<2>();
      recovery.push_back(r);
    }
    return hit;
  };
  // Steps the simulator; false ends the run (a fall that breaks the integrator, or the first
  // failed criterion with stop_on_failure).
  const auto step = [&]() {
    try {
      sim_->Step();
    } catch (const std::exception& e) {
      sum.failure_detail = e.what();
      sim_error = true;
      return false;
    }
    return !(options_.stop_on_failure && !sim_->verdict().alive);
  };
  for (std::uint64_t k = 0; k < n_ticks; ++k) {
    const double t = sim_->time();
    if (options_.ball && !ball_started && t >= options_.hit_time) {
      sim::BallSpec spec;
      spec.mass = options_.ball_mass;
      spec.from = options_.ball_from;
      const sim::DisturbanceOutcome o = sim_->StartBall(spec);
      if (o.state == sim::DisturbanceState::kRejected) {
        throw std::runtime_error("ball rejected: " + o.message);
      }
      ball_started = true;
    }
    if (options_.push && !push_started && t >= options_.push->time) {
      const PushOptions& po = *options_.push;
      sim::PushSpec p;
      p.force = po.force;
      p.duration = po.duration;
      p.direction =
          po.from == sim::BallFrom::kSide ? -Eigen::Vector3d::UnitY() : -Eigen::Vector3d::UnitX();
      p.body = "torso";
      // The point of the torso `height` above the ground, on its frame's vertical (as the ball).
      const FloatingBaseState& base = sim_->Truth().state;
      const Eigen::Vector3d offset_W(0.0, 0.0, po.height - base.base_position.z());
      p.point = base.base_orientation.conjugate() * offset_W;
      const sim::DisturbanceOutcome o = sim_->StartPush(p);
      if (o.state == sim::DisturbanceState::kRejected) {
        throw std::runtime_error("push rejected: " + o.message);
      }
      push_started = true;
    }
    if (next_gap < options_.command_gaps.size() &&
        k == CommandGapFirstTick(options_.command_gaps[next_gap], period)) {
      const CommandGap& g = options_.command_gaps[next_gap++];
      gap_first = k;
      gap_end = k + static_cast<std::uint64_t>(g.ticks);
      gap_hold_ticks = g.hold_ticks;
      in_safe = false;
    }
    if (k >= gap_first && k < gap_end) {
      // A stalled controller CPU: the simulator's zero-order hold, then its safe mode.
      ++sum.gap_ticks;
      JointVector tau = last_tau;
      if (k - gap_first >= static_cast<std::uint64_t>(gap_hold_ticks)) {
        const SensorSample& s = sim_->Sense();
        if (!in_safe) safe_q = s.joint_position;  // the angles when the safe mode begins
        in_safe = true;
        tau = sim::SafeModeTorque(options_.safe_mode, safe_gains, safe_q, s.joint_position, s.joint_velocity,
                                  &last_tau, k - gap_first - static_cast<std::uint64_t>(gap_hold_ticks));
      }
      sim_->ApplyCommand(k, tau.data(), kNumJoints);
      if (record_commands_) commands_.push_back(tau);
      track_truth(t);
      if (!step()) break;
      continue;
    }
    // SensorData k -> RobotState k -> SwingPlan k -> JointCommand k, applied at tick k.
    const SensorSample* sense = &sim_->Sense();
    if (options_.sensor_hook) {
      hooked_sense = *sense;
      options_.sensor_hook(hooked_sense);
      sense = &hooked_sense;
    }
    const sim::GroundTruthSample& truth = sim_->Truth();
    const wbc::WbcOutput& out =
        stack_->Step(*sense, options_.kalman_filter ? nullptr : &truth.state);
    const double mpc_time = stack_->mpc_time_us();
    if (stack_->planner_in_hold()) mpc_us.push_back(mpc_time);
    wbc_us.push_back(out.solve_time_us);
    if (out.safe_mode) ++sum.safe_ticks;
    if (out.level1_failed) ++sum.level1_failures;
    if (record_commands_) commands_.push_back(out.command.torque);
    if (options_.tick_hook) options_.tick_hook(k, *sense, out);
    if (sim_->ApplyCommand(out.command).accepted()) last_tau = sim_->applied_torque();  // feedforward

    // Bookkeeping on the exact state.
    const bool hit = track_truth(t);
    if (out.phase == wbc::StandPhase::kHold && t > hold_start + 1.0 && !hit) {
      // Relative to the stance foot, so that an estimator's base drift (which moves the target
      // with the measured foot) is not counted as CoM error: the true CoM against the target.
      const int st = static_cast<int>(stack_->wbc().stand().stance());
      const Eigen::Vector3d e = (out.com_target - out.stance_position) -
                                (truth.com_position - truth.foot_position[st]);
      sum.max_com_error_hold = std::max(sum.max_com_error_hold, e.norm());
      sum.max_com_error_hold_xy = std::max(sum.max_com_error_hold_xy, e.head<2>().norm());
      sum.max_com_error_hold_z = std::max(sum.max_com_error_hold_z, std::abs(e.z()));
    }
    if (csv) {
      csv << t << ',' << static_cast<int>(out.phase) << ',' << truth.com_position.x() << ','
          << truth.com_position.y() << ',' << truth.com_position.z() << ',' << out.com_target.x()
          << ',' << out.com_target.y() << ',' << out.com_target.z() << ','
          << out.swing_position.x() << ',' << out.swing_position.y() << ','
          << out.swing_position.z() << ',' << out.swing_target.x() << ',' << out.swing_target.y()
          << ',' << out.swing_target.z() << ',' << truth.centroidal_angular_momentum.x() << ','
          << truth.centroidal_angular_momentum.y() << ',' << truth.centroidal_angular_momentum.z()
          << ',' << mpc_time << ',' << out.solve_time_us << ','
          << static_cast<int>(out.level_status[0]) << ',' << static_cast<int>(out.level_status[1])
          << ',' << static_cast<int>(out.level_status[2]) << ',' << out.plan_used << ','
          << truth.foot_normal_force[0] << ',' << truth.foot_normal_force[1] << ','
          << truth.torso_tilt << ',' << truth.com_excursion << ',' << out.level_residual[0] << ','
          << out.level_residual[1] << ',' << out.level_residual[2] << ','
          << out.torso_error.x() << ',' << out.torso_error.y() << ',' << out.torso_error.z();
      for (int j = 0; j < kNumJoints; ++j) csv << ',' << truth.state.joint_position[j];
      // The WBC's commanded stance wrench: |tangential| / normal (W axes; the stance sole is flat).
      const int st = static_cast<int>(stack_->wbc().stand().stance());
      const Eigen::Vector3d f_st = out.solution.segment<3>(wbc::Layout::Wrench(st));
      const double use = f_st.z() > 1e-6 ? f_st.head<2>().norm() / f_st.z() : 0.0;
      csv << ',' << truth.stance_slip << ',' << truth.stance_tilt << ',' << use;
      // Stance centre of pressure relative to the sole centre, in the stance foot frame: measured
      // (the F/T wrench of SensorData, about the ankle axis 0.05 m above the sole) and commanded
      // (the WBC's wrench, in W about the foot frame origin).
      const auto cop = [&](const Eigen::Vector3d& f, const Eigen::Vector3d& tq) -> Eigen::Vector2d {
        const wbc::ContactConfig& c = stack_->wbc().config().contact;
        if (f.z() < 1.0) return {0.0, 0.0};
        return {(-tq.y() - c.sole_depth * f.x()) / f.z() - c.sole_centre_x,
                (tq.x() - c.sole_depth * f.y()) / f.z()};
      };
      const Eigen::Matrix3d R_st = truth.foot_orientation[st].toRotationMatrix();
      const Eigen::Vector2d cop_meas = cop(sense->foot_wrench[st].force, sense->foot_wrench[st].torque);
      const Eigen::Vector2d cop_cmd =
          cop(R_st.transpose() * f_st,
              R_st.transpose() * out.solution.segment<3>(wbc::Layout::Wrench(st) + 3));
      const Eigen::Vector3d hx = R_st.col(0);
      double tau_use = 0.0;
      int tau_joint = -1;
      for (int j = 0; j < kNumJoints; ++j) {
        const double lim = stack_->wbc().torque_limits()[j];
        const double u = lim > 0.0 ? std::abs(out.command.torque[j]) / lim : 0.0;
        if (u > tau_use) {
          tau_use = u;
          tau_joint = j;
        }
      }
      csv << ',' << cop_meas.x() << ',' << cop_meas.y() << ',' << cop_cmd.x() << ','
          << cop_cmd.y() << ',' << std::atan2(hx.y(), hx.x()) << ',' << tau_use << ','
          << tau_joint;
      const wbc::SwingReference& sr = stack_->last_swing_reference();
      csv << ',' << sr.v.x() << ',' << sr.v.y() << ',' << sr.v.z() << ',' << sr.a.x() << ','
          << sr.a.y() << ',' << sr.a.z();
      const planner::SwingPlanResult* plan = stack_->last_plan();
      if (plan != nullptr && plan->horizon > 0 && stack_->planner_in_hold()) {
        const int mid = std::min(plan->horizon - 1, 4);
        const int end = plan->horizon - 1;
        csv << ',' << plan->com_position(0, mid) << ',' << plan->com_position(1, mid) << ','
            << plan->com_position(2, mid) << ',' << plan->swing_position(0, end) << ','
            << plan->swing_position(1, end) << ',' << plan->swing_position(2, end);
      } else {
        csv << ",nan,nan,nan,nan,nan,nan";
      }
      csv << ',' << truth.com_velocity.x() << ',' << truth.com_velocity.y() << ','
          << truth.com_velocity.z();
      // The swing leg's Manhattan length |hip - p_sw|_1 of (16): the TP-MPC's hip (p_b + h_sw in
      // W) and the true hip (p_b + R_WT h_sw, the offset turning with the torso).
      if (const planner::SwingPlanner* pl = stack_->planner()) {
        const planner::ParticleState& x = pl->particles();
        const Eigen::Vector3d h = pl->tpmpc().SwingHipOffset();
        const Eigen::Matrix3d R_WT = truth.state.base_orientation.normalized().toRotationMatrix();
        csv << ',' << (x.p_b + h - x.p_sw).lpNorm<1>() << ',' << (x.p_b + R_WT * h - x.p_sw).lpNorm<1>();
      } else {
        csv << ",nan,nan";
      }
      // Stance yaw moment about the foot's z axis: commanded (WBC) and measured (F/T) [N m].
      csv << ',' << R_st.col(2).dot(out.solution.segment<3>(wbc::Layout::Wrench(st) + 3)) << ','
          << sense->foot_wrench[st].torque.z() << ',' << sense->foot_wrench[st].force.z() << '\n';
    }
    if (!step()) break;
  }
  const double wall =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  sum.simulated = sim_->time();
  sum.wall = wall;
  sum.rtf = wall > 0.0 ? sum.simulated / wall : 0.0;

  const sim::Verdict& verdict = sim_->verdict();
  sum.survived = verdict.alive;
  sum.failure = sim::ToString(verdict.failure);
  sum.failure_time = verdict.failure_time;
  if (const auto& dist = sim_->CurrentDisturbance()) {
    sum.impulse = dist->impulse_norm;
    sum.peak_force = dist->peak_force;
    sum.contact_time = dist->contact_start_time;
    if (dist->done && !dist->survived) {
      sum.survived = false;
      if (sum.failure == "none") sum.failure = sim::ToString(dist->failure);
    }
    if (dist->contact_start_time >= 0.0 && sum.survived && !sim_error) {
      sum.recovery_time = RecoveryTime(recovery, dist->contact_start_time);
    }
  } else if (options_.ball || options_.push) {
    sum.survived = false;
    if (verdict.alive) sum.failure = options_.ball ? "ball_not_released" : "push_not_started";
  }
  if (sim_error) {
    sum.survived = false;
    if (sum.failure == "none") sum.failure = "simulator_error";
    if (sum.failure_time < 0.0) sum.failure_time = sum.simulated;
  }
  // The stance itself must be reached.
  if (sum.one_foot_time < 0.0 && sum.survived) {
    sum.survived = false;
    sum.failure = "no_one_foot_stance";
  }
  const auto& gt = sim_->Truth();
  sum.rejected_commands = gt.rejected_commands;
  sum.clipped_commands = gt.clipped_commands;
  sum.wbc_us_p50 = Percentile(wbc_us, 0.5);
  sum.wbc_us_p99 = Percentile(wbc_us, 0.99);
  sum.wbc_us_p999 = Percentile(wbc_us, 0.999);
  sum.wbc_us_max = wbc_us.empty() ? 0.0 : *std::max_element(wbc_us.begin(), wbc_us.end());
  sum.mpc_us_p50 = Percentile(mpc_us, 0.5);
  sum.mpc_us_p99 = Percentile(mpc_us, 0.99);
  sum.mpc_us_max = mpc_us.empty() ? 0.0 : *std::max_element(mpc_us.begin(), mpc_us.end());
  return sum;
}

}  // namespace stork::loop
