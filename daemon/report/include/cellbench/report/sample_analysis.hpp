#pragma once

#include <array>
#include <cstddef>
#include <string>
#include <utility>
#include <vector>

namespace cellbench::report {

/// Positions in time order (robot base frame, mm; time in program seconds).
struct SampleTrack {
  std::vector<double> t_s;
  std::vector<std::array<double, 3>> p_mm;
};

/// One forward pass of a linear path test, as measured.
struct PathPass {
  int cycle = 0;          ///< 1-based among the passes kept
  std::size_t first = 0;  ///< index range [first, last] in the track
  std::size_t last = 0;
  std::vector<double> s_mm;          ///< arc length of each normal plane crossed
  std::vector<double> deviation_mm;  ///< |crossing point - command point| at that plane
  std::vector<double> speed_mm_s;    ///< path speed at the crossing (ISO 8.6 finite difference)
  double max_deviation_mm = 0.0;
  std::size_t missing = 0;  ///< planes not crossed
};

/// Cuts `track` into the passes from `from_mm` to `to_mm` along the straight command line: a pass
/// starts at the last sample within `start_fraction` of the line's length from its start before
/// the track reaches `1 - start_fraction` of the length, and ends there; samples further than
/// `capture_mm` from the line end a pass (the return, or a PTP move elsewhere). A pass broken off
/// (a pause) and restarted from the start is counted once, by its complete run.
[[nodiscard]] std::vector<PathPass> find_line_passes(const SampleTrack& track,
                                                     const std::array<double, 3>& from_mm,
                                                     const std::array<double, 3>& to_mm,
                                                     double capture_mm = 20.0,
                                                     double start_fraction = 0.02);

/// Fills s_mm, deviation_mm, speed_mm_s, max_deviation_mm and missing of each pass with the ISO
/// 9283 normal-plane association of the iso9283 library (the `planes` planes of the line, 5 %
/// margins, crossings interpolated between samples: the planes that AT/RT are computed on).
void measure_line_deviation(const SampleTrack& track, const std::array<double, 3>& from_mm,
                            const std::array<double, 3>& to_mm, std::vector<PathPass>& passes,
                            std::size_t planes = 100);

/// sigma per axis of the position noise of a track: the median absolute second difference of
/// each axis, pooled, divided by 0.6745 sqrt 6 (for white noise the second difference has sigma
/// sqrt 6 sigma; the median ignores the few samples that accelerate). NaN below 5 samples.
[[nodiscard]] double estimate_noise_mm(const SampleTrack& track);
/// The same over the index ranges [first, last] only (e.g. the stationary measurement windows:
/// a moving target's accelerations would add to the second differences); pooled over ranges.
[[nodiscard]] double estimate_noise_mm(
    const SampleTrack& track, const std::vector<std::pair<std::size_t, std::size_t>>& ranges);

/// Index ranges [first, last] of at least `min_samples` consecutive samples that all lie within
/// `radius_mm` of the mean of their range: where the target stood still (for estimate_noise_mm
/// when no measurement windows are known). Ranges are cut into blocks of `min_samples`.
[[nodiscard]] std::vector<std::pair<std::size_t, std::size_t>> stationary_ranges(
    const SampleTrack& track, double radius_mm = 0.1, std::size_t min_samples = 15);

/// Speed |dp/dt| over samples i - half_window .. i + half_window (central differences), at the
/// window's centre times; `t_out` receives those times.
[[nodiscard]] std::vector<double> speed_profile(const SampleTrack& track, std::size_t first,
                                                std::size_t last, std::size_t half_window,
                                                std::vector<double>& t_out);

}  // namespace cellbench::report
