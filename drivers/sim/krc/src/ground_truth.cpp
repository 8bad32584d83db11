#include "cellbench/sim_krc/ground_truth.hpp"

#include <random>

namespace cellbench::sim_krc {

GroundTruth GroundTruth::generate(const ImperfectionConfig& config, const Kr16Parameters& nominal) {
  GroundTruth g;
  g.config = config;
  g.nominal = nominal;
  g.truth = nominal;
  if (!config.enabled) return g;
  std::mt19937_64 rng(config.seed);
  std::normal_distribution<double> offset(0.0, config.joint_offset_sigma_deg);
  std::normal_distribution<double> length(0.0, config.link_length_sigma_mm);
  for (std::size_t i = 0; i < 6; ++i) {
    g.joint_offsets_deg[i] = offset(rng);
    DhJoint& j = g.truth.joints[i];
    if (j.a_mm != 0.0) j.a_mm += length(rng);
    if (j.d_mm != 0.0) j.d_mm += length(rng);
  }
  return g;
}

}  // namespace cellbench::sim_krc
