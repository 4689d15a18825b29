#pragma once
/// @file
/// metrics.csv declared once: its columns, in file order, with their units and descriptions, as
/// two value types (a step's facts and the map's scalar metrics) that list their own members
/// (core/output_columns.hpp), and the one reader every consumer uses (report, experiment runner,
/// viewer, Python). The trial writes the file from the same list, summary.json and Python's dicts
/// name the metrics from it, and docs/metrics.md's table is generated from it.
///
/// This room sits just above core so that the report, which must not link the simulator, reads
/// trial folders with the same declarations the simulator writes them with.

#include "fruitcover/core/csv_table.hpp"
#include "fruitcover/core/output_columns.hpp"

#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

namespace fruitcover::outputs {

/// The map's scalar metrics against the ground truth (eval computes them; docs/metrics.md says
/// how). The paper's names are computed as the authors' evaluator computes them.
struct MetricValues {
  // The paper's names, as the authors' evaluator computes them.
  int detected_rois = 0;              ///< matched fruits
  int detected_rois_ma0 = 0;          ///< matches with volume accuracy > 0
  int detected_rois_ma50 = 0;         ///< matches with volume accuracy > 0.5
  int gt_fruits = 0;
  int clusters = 0;                   ///< clusters of at least min_cluster_voxels
  int false_positive_clusters = 0;    ///< clusters matched to no fruit
  double covered_roi_volume = 0.0;    ///< |cluster cells ∩ truth cells| / |truth cells|
  double false_roi_volume = 0.0;      ///< |cluster cells outside the truth cells| / |cluster cells|
  std::int64_t roi_voxels_inside = 0;   ///< the map's ROI voxels inside the truth cells
  std::int64_t roi_voxels_outside = 0;  ///< and outside them
  double mean_match_distance = 0.0;   ///< m, the authors' mean centre distance over matches
  double mean_volume_accuracy = 0.0;  ///< the authors' mean volume accuracy over matches
  // Ours.
  double mean_surface_coverage = 0.0; ///< over all fruits
  double mean_center_error = 0.0;     ///< m, over detected fruits (0 when none)
  double mean_box_volume_accuracy = 0.0;  ///< over detected fruits (0 when none)
  // By instance: the map's fruit instances matched one-to-one to the fruits by centre distance.
  int instances = 0;                  ///< fruit instances the map reports
  int detected_fruits = 0;            ///< fruits matched to an instance
  int false_positive_instances = 0;   ///< instances matched to no fruit
  double mean_instance_center_error = 0.0;  ///< m, over matched fruits
  double mean_instance_volume_error = 0.0;  ///< relative, over matched fruits

  /// Every scalar metric, in metrics.csv's column order. `M` is MetricValues (or a type derived
  /// from it), const or not.
  template <class M, class Visitor>
  static void visitColumns(M& m, Visitor&& visit) {
    visit(OutputColumn{"detected_rois", "", "fruits matched one-to-one to a cluster (the authors' evaluator)"}, m.detected_rois);
    visit(OutputColumn{"gt_fruits", "", "ground-truth fruits in the scene"}, m.gt_fruits);
    visit(OutputColumn{"clusters", "", "ROI clusters of at least 10 voxels"}, m.clusters);
    visit(OutputColumn{"covered_roi_volume", "", "share of the truth cells inside cluster cells (the paper's)"},
          m.covered_roi_volume);
    visit(OutputColumn{"mean_surface_coverage", "", "per fruit, the share of its surface voxels held as ROI; mean over fruits"},
          m.mean_surface_coverage);
    visit(OutputColumn{"mean_center_error_m", "m", "cluster mean to the fruit mesh's box centre, mean over matched fruits"},
          m.mean_center_error);
    visit(OutputColumn{"mean_box_volume_accuracy", "",
                       "1 − |V_det − V_gt| / V_gt of whole-voxel cluster boxes against the mesh boxes, mean over matches"},
          m.mean_box_volume_accuracy);
    visit(OutputColumn{"detected_rois_ma0", "", "matches with the authors' volume accuracy > 0"}, m.detected_rois_ma0);
    visit(OutputColumn{"detected_rois_ma50", "", "matches with the authors' volume accuracy > 0.5"}, m.detected_rois_ma50);
    visit(OutputColumn{"false_positive_clusters", "", "clusters matched to no fruit"}, m.false_positive_clusters);
    visit(OutputColumn{"false_roi_volume", "", "share of the cluster cells outside the truth cells"}, m.false_roi_volume);
    visit(OutputColumn{"roi_voxels_inside", "", "the map's ROI voxels inside the truth cells"}, m.roi_voxels_inside);
    visit(OutputColumn{"roi_voxels_outside", "", "the map's ROI voxels outside the truth cells"}, m.roi_voxels_outside);
    visit(OutputColumn{"mean_match_distance_m", "m", "the authors' centre distance, mean over matches"}, m.mean_match_distance);
    visit(OutputColumn{"mean_volume_accuracy", "", "the authors' volume accuracy, mean over matches"}, m.mean_volume_accuracy);
    visit(OutputColumn{"instances", "", "fruit instances the map reports"}, m.instances);
    visit(OutputColumn{"detected_fruits", "", "fruits matched one-to-one to an instance within 2.5 cm"}, m.detected_fruits);
    visit(OutputColumn{"false_positive_instances", "", "instances matched to no fruit"}, m.false_positive_instances);
    visit(OutputColumn{"mean_instance_center_error_m", "m", "fitted centre to the mesh's box centre, mean over matched fruits"},
          m.mean_instance_center_error);
    visit(OutputColumn{"mean_instance_volume_error", "", "|V_fit − V_mesh| / V_mesh, mean over matched fruits"},
          m.mean_instance_volume_error);
  }
};

/// A step's facts in metrics.csv: which motion, what chose it, its cost, and 3D Move to See's
/// own figures (zero for other steps).
struct StepValues {
  int step = 0;
  std::string kind;               ///< start | roi | exploration | m2s | random | retreat | sweep
  double motion_duration_s = 0.0;
  double motion_length = 0.0;     ///< joint-space L1 of this motion
  double plan_duration_s = 0.0;   ///< summed so far
  double plan_length = 0.0;       ///< summed so far
  double arm_duration_s = 0.0;    ///< summed so far: plan duration without the base's share
  double base_duration_s = 0.0;   ///< summed so far: what the rail (or gantry) added
  double m2s_delta = 0.0;
  double m2s_area_before = 0.0;   ///< centre image target area (fraction) before / after a 3DMTS step
  double m2s_area_after = 0.0;
  /// Ground-truth check of a 3DMTS step: the fruit under the centre image's target (the largest
  /// contour before the step; 0 if none) and how many of its pixels the centre image shows before
  /// and after the step. It tells a step that revealed the target from one where the detector's
  /// largest contour switched to another fruit.
  int m2s_fruit = 0;
  int m2s_fruit_px_before = 0;
  int m2s_fruit_px_after = 0;
  /// What this motion gained per second of its duration (issue 37: which kind of step pays): the
  /// map's true ROI voxels, the fruits' mean surface coverage and the fruits detected by
  /// instance, each as the change since the row before ÷ motion_duration_s (0 for the start row).
  double roi_voxel_rate = 0.0;
  double surface_rate = 0.0;
  double fruit_rate = 0.0;

  /// The step's columns, in file order. `S` is StepValues (or a type derived from it), const or not.
  template <class S, class Visitor>
  static void visitColumns(S& r, Visitor&& visit) {
    visit(OutputColumn{"step", "", "row number: 0 is the start view, then one row per executed motion"}, r.step);
    visit(OutputColumn{"kind", "", "what chose the motion: start, roi, exploration, m2s (3D Move to See), random, retreat or sweep (a station view of the sweep or of the row planner's stretch)"},
          r.kind);
    visit(OutputColumn{"motion_duration_s", "s", "this motion's trajectory duration"}, r.motion_duration_s);
    visit(OutputColumn{"motion_length", "rad", "this motion's joint-space length (sum of |Δq| along it)"}, r.motion_length);
    visit(OutputColumn{"plan_duration_s", "s", "summed trajectory duration so far: the trial's budget runs on it"},
          r.plan_duration_s);
    visit(OutputColumn{"plan_length", "rad", "summed joint-space length so far"}, r.plan_length);
    visit(OutputColumn{"arm_duration_s", "s",
                       "summed so far, each motion timed with the rail (or gantry) held: plan duration without base "
                       "moves, the figure VMP reports"},
          r.arm_duration_s);
    visit(OutputColumn{"base_duration_s", "s",
                       "summed so far, what the rail (or gantry) added to the motions' durations: plan_duration_s − "
                       "arm_duration_s"},
          r.base_duration_s);
    visit(OutputColumn{"m2s_delta", "", "3D Move to See: the step's objective difference Δf (0 for other steps)"}, r.m2s_delta);
    visit(OutputColumn{"m2s_area_before", "", "3D Move to See: the centre image's target area (image share) before the step"},
          r.m2s_area_before);
    visit(OutputColumn{"m2s_area_after", "", "3D Move to See: the same after the step"}, r.m2s_area_after);
    visit(OutputColumn{"m2s_fruit", "", "3D Move to See: the ground-truth fruit under the target (0: none)"}, r.m2s_fruit);
    visit(OutputColumn{"m2s_fruit_px_before", "", "3D Move to See: that fruit's visible pixels in the centre image before"},
          r.m2s_fruit_px_before);
    visit(OutputColumn{"m2s_fruit_px_after", "", "3D Move to See: the same after the step"}, r.m2s_fruit_px_after);
    visit(OutputColumn{"roi_voxel_rate", "1/s",
                       "this motion's gain in true ROI voxels (roi_voxels_inside) per second of its duration"},
          r.roi_voxel_rate);
    visit(OutputColumn{"surface_rate", "1/s", "this motion's gain in mean_surface_coverage per second of its duration"},
          r.surface_rate);
    visit(OutputColumn{"fruit_rate", "1/s", "this motion's gain in detected_fruits per second of its duration"},
          r.fruit_rate);
  }
};

/// metrics.csv's columns of one row: the step's, then its metrics'. `Row` derives from
/// StepValues and has a `metrics` member deriving from MetricValues (sim::TrialRow does).
template <class Row, class Visitor>
void visitMetricsRow(Row& row, Visitor&& visit) {
  StepValues::visitColumns(row, visit);
  MetricValues::visitColumns(row.metrics, visit);
}

/// metrics.csv's columns as declared, in file order.
const std::vector<DeclaredColumn>& metricsCsvColumns();
/// The columns of MetricValues alone (summary.json's metric keys).
const std::vector<DeclaredColumn>& metricColumns();

/// Reads a metrics.csv: every declared column it has must hold its declared type in every row
/// (InputError naming the file, line and column otherwise), and `step`, `kind` and
/// `plan_duration_s` must be there. Columns declared after a trial was written may be missing
/// (older trials still load); columns not declared are refused.
CsvTable readMetricsCsv(const std::filesystem::path& path);
/// The same for metrics.csv's text; `source` names it in errors.
CsvTable parseMetricsCsv(std::string_view text, const std::string& source);

}  // namespace fruitcover::outputs
