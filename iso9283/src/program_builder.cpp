#include "cellbench/iso9283/program_builder.hpp"

#include <Eigen/Geometry>
#include <cmath>
#include <string>
#include <utility>

#include "cellbench/iso9283/iso9283_error.hpp"
#include "cellbench/iso9283/settling_characteristics.hpp"

// GCC 12 at -O3 reports a false -Wrestrict inside std::string for short literal assignments and
// "literal" + std::string (GCC bug 105651); the code is plain std::string use.
#if defined(__GNUC__) && !defined(__clang__) && __GNUC__ == 12
#pragma GCC diagnostic ignored "-Wrestrict"
#endif

namespace cellbench::iso9283 {
namespace {

std::string pose_name(int k) { return "P" + std::to_string(k); }

}  // namespace

ProgramBuilder::ProgramBuilder(const TestCube& cube, ProgramOptions options)
    : cube_(cube),
      options_(std::move(options)),
      poses_(cube_.poses(options_.plane, options_.fraction)) {
  if (options_.pose_order.empty()) {
    throw Iso9283Error(Iso9283ErrorKind::kInvalidInput, "pose order must not be empty");
  }
  for (int k : options_.pose_order) {
    if (k < 1 || k > 5) {
      throw Iso9283Error(Iso9283ErrorKind::kInvalidInput,
                         "pose order may only name P1..P5, got P" + std::to_string(k));
    }
  }
  if (!(options_.velocity_percent > 0.0 && options_.velocity_percent <= 100.0)) {
    throw Iso9283Error(Iso9283ErrorKind::kInvalidInput, "velocity must be in (0, 100] % of rated");
  }
}

Velocity ProgramBuilder::velocity(double percent) const {
  Velocity v;
  v.percent_of_rated = percent;
  if (options_.path_velocity_mm_s) {
    v.mm_s = options_.path_velocity_mm_s;
  } else if (options_.rated_velocity_mm_s) {
    v.mm_s = *options_.rated_velocity_mm_s * percent / 100.0;
  }
  return v;
}

MotionSegment ProgramBuilder::move(MotionType type, const std::string& label,
                                   const Eigen::Vector3d& target, double dwell,
                                   bool measure) const {
  MotionSegment m;
  m.type = type;
  m.label = label;
  m.target_mm = target;
  m.abc_deg = options_.abc_deg;
  m.velocity = velocity(options_.velocity_percent);
  m.dwell_s = dwell;
  m.measure = measure;
  return m;
}

TestProgram ProgramBuilder::base(const std::string& name, const std::string& ch,
                                 const std::string& clause, std::size_t cycles) const {
  TestProgram p;
  p.name = name;
  p.characteristic = ch;
  p.clause = clause;
  p.cycles = cycles;
  p.warm_up = options_.warm_up;
  p.load = options_.load;
  p.p_flange_mp_mm = options_.p_flange_mp_mm;
  return p;
}

Eigen::Vector3d ProgramBuilder::plane_u() const {
  return (poses_.pose(3) - poses_.pose(2)).normalized();
}

Eigen::Vector3d ProgramBuilder::plane_v() const {
  return poses_.plane.normal.cross(plane_u()).normalized();
}

std::vector<Eigen::Vector3d> ProgramBuilder::rectangle_corners() const {
  return {poses_.pose(2), poses_.pose(3), poses_.pose(4), poses_.pose(5)};
}

TestProgram ProgramBuilder::pose_accuracy_repeatability() const {
  TestProgram p =
      base("pose accuracy and repeatability", "AP/RP", "7.2.1/7.2.2", options_.pose_cycles);
  std::string order;
  for (int k : options_.pose_order) {
    p.cycle.push_back(move(MotionType::kPtp, pose_name(k), poses_.pose(k), options_.dwell_s, true));
    order += (order.empty() ? "" : "->") + pose_name(k);
  }
  p.notes =
      "cycle order " + order + "; each pose approached from the previous one, same every cycle";
  return p;
}

TestProgram ProgramBuilder::multidirectional() const {
  TestProgram p =
      base("multi-directional pose accuracy variation", "vAP", "7.2.3", options_.pose_cycles);
  static const char* const kIds[3] = {"+X", "+Y", "+Z"};
  for (int h = 0; h < 3; ++h) {
    const Eigen::Vector3d dir = Eigen::Vector3d::Unit(h);
    for (int k : options_.multidirectional_poses) {
      const Eigen::Vector3d target = poses_.pose(k);
      MotionSegment pre = move(MotionType::kPtp, pose_name(k) + " pre " + kIds[h],
                               target - options_.approach_distance_mm * dir, 0.0, false);
      MotionSegment at = move(MotionType::kLin, pose_name(k), target, options_.dwell_s, true);
      at.approach_direction = dir;
      at.direction_id = kIds[h];
      p.cycle.push_back(pre);
      p.cycle.push_back(at);
    }
  }
  p.notes = "approach along +X, +Y, +Z from " + std::to_string(options_.approach_distance_mm) +
            " mm before each pose [U]";
  return p;
}

TestProgram ProgramBuilder::distance() const {
  TestProgram p = base("distance accuracy and repeatability", "AD/RD", "7.3", options_.pose_cycles);
  p.cycle.push_back(move(MotionType::kPtp, "P2", poses_.pose(2), options_.dwell_s, true));
  p.cycle.push_back(move(MotionType::kPtp, "P4", poses_.pose(4), options_.dwell_s, true));
  p.notes = "distance P2-P4 on one diagonal";
  return p;
}

TestProgram ProgramBuilder::stabilisation_overshoot() const {
  TestProgram p =
      base("position stabilisation time and overshoot", "t/OV", "7.4/7.5", options_.dynamic_cycles);
  for (int k : options_.pose_order) {
    MotionSegment m =
        move(MotionType::kPtp, pose_name(k), poses_.pose(k), options_.settle_dwell_s, true);
    m.record_path = true;
    p.cycle.push_back(m);
  }
  p.notes = "high-rate samples recorded during each approach and dwell [U: poses]";
  return p;
}

TestProgram ProgramBuilder::drift() const {
  TestProgram p = pose_accuracy_repeatability();
  p.name = "drift of pose characteristics";
  p.characteristic = "dAP/dRP";
  p.clause = "7.6";
  p.duration_s = options_.drift_duration_s;
  p.notes += "; cycled for " + std::to_string(options_.drift_duration_s) + " s from cold start [U]";
  return p;
}

TestProgram ProgramBuilder::exchangeability() const {
  TestProgram p = pose_accuracy_repeatability();
  p.name = "exchangeability";
  p.characteristic = "E";
  p.clause = "7.7";
  p.notes += "; run unchanged on each robot of the type on the same mounting [U]";
  return p;
}

TestProgram ProgramBuilder::linear_path() const {
  TestProgram p =
      base("path accuracy and repeatability, linear", "AT/RT", "8.2/8.3", options_.path_cycles);
  p.setup.push_back(move(MotionType::kPtp, "P2", poses_.pose(2), 0.0, false));
  MotionSegment m = move(MotionType::kLin, "P2->P4", poses_.pose(4), 0.0, false);
  m.record_path = true;
  p.cycle.push_back(m);
  p.cycle.push_back(move(MotionType::kLin, "P4->P2 (return)", poses_.pose(2), 0.0, false));
  return p;
}

TestProgram ProgramBuilder::circle(bool large) const {
  const double d_large = options_.large_circle_diameter_fraction * cube_.side_mm();
  const double r = 0.5 * (large ? d_large : d_large * options_.small_circle_diameter_ratio);
  TestProgram p = base(
      std::string("path accuracy and repeatability, ") + (large ? "large" : "small") + " circle",
      "AT/RT", "8.2/8.3", options_.path_cycles);
  const Eigen::Vector3d c = poses_.pose(1);
  const Eigen::Vector3d u = plane_u();
  const Eigen::Vector3d v = plane_v();
  p.setup.push_back(move(MotionType::kPtp, "circle start", c + r * u, 0.0, false));
  MotionSegment h1 = move(MotionType::kCirc, "half circle 1", c - r * u, 0.0, false);
  h1.via_mm = c + r * v;
  h1.record_path = true;
  h1.blend_mm = options_.blend_mm;
  MotionSegment h2 = move(MotionType::kCirc, "half circle 2", c + r * u, 0.0, false);
  h2.via_mm = c - r * v;
  h2.record_path = true;
  p.cycle = {h1, h2};
  p.notes = "centre P1, diameter " + std::to_string(2 * r) + " mm in the test plane [U]";
  return p;
}

TestProgram ProgramBuilder::rectangle(bool blended) const {
  TestProgram p =
      base(std::string("cornering deviations, ") + (blended ? "blended" : "sharp") + " corners",
           "CR/CO", "8.5", options_.dynamic_cycles);
  const auto e = rectangle_corners();
  const Eigen::Vector3d start = 0.5 * (e[3] + e[0]);
  p.setup.push_back(move(MotionType::kPtp, "rectangle start (E4-E1 midpoint)", start, 0.0, false));
  for (int k = 0; k < 4; ++k) {
    MotionSegment m = move(MotionType::kLin, "E" + std::to_string(k + 1),
                           e[static_cast<std::size_t>(k)], 0.0, false);
    m.blend_mm = blended ? options_.blend_mm : 0.0;
    m.record_path = true;
    p.cycle.push_back(m);
  }
  MotionSegment back = move(MotionType::kLin, "rectangle start", start, 0.0, false);
  back.record_path = true;
  p.cycle.push_back(back);
  p.notes = "E1..E4 = P2..P5 [U]; path starts at the E4-E1 midpoint so all corners are interior";
  return p;
}

TestProgram ProgramBuilder::reorientation() const {
  TestProgram p =
      base("path accuracy on reorientation", "AT/RT (orientation)", "8.4", options_.path_cycles);
  const Eigen::Vector3d delta = Eigen::Vector3d::Constant(options_.reorientation_deg);
  MotionSegment start = move(MotionType::kPtp, "P2", poses_.pose(2), 0.0, false);
  start.abc_deg = options_.abc_deg - delta;
  p.setup.push_back(start);
  MotionSegment m = move(MotionType::kLin, "P2->P4 reorienting", poses_.pose(4), 0.0, false);
  m.abc_deg = options_.abc_deg + delta;
  m.record_path = true;
  p.cycle.push_back(m);
  MotionSegment back = move(MotionType::kLin, "P4->P2 (return)", poses_.pose(2), 0.0, false);
  back.abc_deg = start.abc_deg;
  p.cycle.push_back(back);
  p.notes = "A, B, C change by +/-" + std::to_string(options_.reorientation_deg) + " deg [U]";
  return p;
}

TestProgram ProgramBuilder::path_velocity() const {
  TestProgram p = linear_path();
  p.name = "path velocity characteristics";
  p.characteristic = "AV/RV/FV";
  p.clause = "8.6";
  p.notes = "run at 100, 50 and 10 % of rated path velocity (one program each)";
  return p;
}

TestProgram ProgramBuilder::minimum_posing_time() const {
  TestProgram p = base("minimum posing time", "posing time", "9", options_.dynamic_cycles);
  p.setup.push_back(move(MotionType::kPtp, "P1", poses_.pose(1), options_.settle_dwell_s, false));
  Eigen::Vector3d at = poses_.pose(1);
  int k = 0;
  for (double step : minimum_posing_time_steps_mm()) {
    at += Eigen::Vector3d::Constant(step);
    MotionSegment m =
        move(MotionType::kPtp, "P1+" + std::to_string(++k), at, options_.settle_dwell_s, true);
    m.record_path = true;
    p.cycle.push_back(m);
  }
  p.cycle.push_back(
      move(MotionType::kPtp, "P1 (return)", poses_.pose(1), options_.settle_dwell_s, false));
  p.notes = "steps of -10, +20, -50, +100, -200, +500, -1000 mm along x, y and z at once";
  return p;
}

TestProgram ProgramBuilder::weaving() const {
  TestProgram p = linear_path();
  p.name = "weaving deviations";
  p.characteristic = "WS/WF";
  p.clause = "11.1";
  p.cycles = options_.dynamic_cycles;
  Weave w = options_.weave;
  if (w.direction.isZero()) {
    w.direction = poses_.plane.normal.cross(poses_.pose(4) - poses_.pose(2)).normalized();
  }
  p.cycle.front().weave = w;
  return p;
}

std::vector<TestProgram> ProgramBuilder::all() const {
  return {pose_accuracy_repeatability(),
          multidirectional(),
          distance(),
          stabilisation_overshoot(),
          drift(),
          exchangeability(),
          linear_path(),
          circle(true),
          circle(false),
          rectangle(false),
          rectangle(true),
          reorientation(),
          path_velocity(),
          minimum_posing_time(),
          weaving()};
}

}  // namespace cellbench::iso9283
