#pragma once
/// @file
/// Wall time by phase of a trial's work (rendering, detection, map insertion, frontiers, gains,
/// motion planning, ...), so that timing.csv can say where a trial's time goes. Timing only: no
/// result ever depends on it.

#include <array>
#include <chrono>
#include <cstddef>
#include <string_view>

namespace fruitcover {

/// The phases, in the order timing.csv lists them.
enum class Phase : std::size_t {
  Render,          ///< the RGB-D frame
  ArrayRender,     ///< the 3×3 camera array
  Detection,       ///< the ROI colour mask of the RGB-D frame
  ScanBuilding,    ///< back-projection, fruit segments, voxel filter
  MapInsert,       ///< ray casting and log-odds updates
  Obstacles,       ///< the motion planner's obstacle grid from the map
  MoveToSee,       ///< 3D Move to See's array objectives and gradient
  Frontiers,       ///< ROI and general frontiers
  Proximity,       ///< the information gain's proximity grid
  Sampling,        ///< viewpoint candidates (without their gains)
  Gain,            ///< information gain of the candidates
  MotionPlanning,  ///< IK, straight-line checks, RRTConnect, shortcutting
  Metrics,         ///< the evaluator, after every motion (simulation only)
  Output,          ///< per-step bookkeeping of the outputs (viewer history, view images)
  kCount
};

inline constexpr std::size_t kPhaseCount = static_cast<std::size_t>(Phase::kCount);

/// The timing.csv column of each phase (milliseconds).
inline constexpr std::array<std::string_view, kPhaseCount> kPhaseColumns = {
    "render_ms",   "array_render_ms", "detection_ms", "scan_building_ms", "map_insert_ms",       "obstacles_ms", "move_to_see_ms",
    "frontiers_ms", "proximity_ms",   "sampling_ms",  "gain_ms",          "motion_planning_ms", "metrics_ms",   "output_ms"};

/// Milliseconds per phase, summed. A value type.
struct PhaseTimes {
  std::array<double, kPhaseCount> ms{};

  void add(Phase phase, double milliseconds) { ms[static_cast<std::size_t>(phase)] += milliseconds; }
  double operator[](Phase phase) const { return ms[static_cast<std::size_t>(phase)]; }
  PhaseTimes& operator+=(const PhaseTimes& other) {
    for (std::size_t i = 0; i < kPhaseCount; ++i) ms[i] += other.ms[i];
    return *this;
  }
  double total() const {
    double sum = 0.0;
    for (const double v : ms) sum += v;
    return sum;
  }
};

/// Adds the wall time from its construction to its destruction to one phase.
class ScopedPhase {
 public:
  ScopedPhase(PhaseTimes& times, Phase phase) : times_(times), phase_(phase), start_(std::chrono::steady_clock::now()) {}
  ~ScopedPhase() {
    times_.add(phase_, std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start_).count());
  }
  ScopedPhase(const ScopedPhase&) = delete;
  ScopedPhase& operator=(const ScopedPhase&) = delete;

 private:
  PhaseTimes& times_;
  Phase phase_;
  std::chrono::steady_clock::time_point start_;
};

}  // namespace fruitcover
