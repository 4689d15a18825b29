#pragma once
/// @file
/// Runs an experiment's trials as separate `fruitcover run` processes, several at a time, into one
/// folder layout; resumes by skipping complete trials and redoing broken ones.
///
/// A trial runs in `<folder>.partial/` and is renamed to its folder only when the process exited
/// cleanly and left complete results, so a trial folder is always complete: killing the
/// experiment (the trial processes die with it) leaves at most `.partial` folders, which the next
/// run removes and redoes. A failed trial is kept as `<folder>.failed/` with its log.

#include "fruitcover/experiment/spec.hpp"

#include <filesystem>
#include <functional>
#include <string>
#include <vector>

namespace fruitcover::experiment {

/// How to run the trials.
struct RunOptions {
  std::filesystem::path executable;  ///< the fruitcover program that runs one trial
  int jobs = 1;                      ///< trials running at once (processes)
  Shard shard;                       ///< the slice of the trial list this run does
  /// Check every (scenario, planner) this run needs with `fruitcover run --check` before the
  /// first trial (a bad scene or variant option is one clear error, not N failed trials).
  bool preflight = true;
};

/// Where a run stands, for a progress display.
struct RunProgress {
  std::size_t total = 0;             ///< trials of this shard
  std::size_t skipped = 0;           ///< complete before this run
  std::size_t done = 0;              ///< completed by this run
  std::size_t failed = 0;
  std::size_t running = 0;
  double elapsed_s = 0.0;
  double eta_s = -1.0;               ///< −1 until a trial of this run has finished
};

/// What a run did.
struct RunReport {
  RunProgress final;
  std::vector<std::string> failures;  ///< per failed trial: folder, exit status, last log line
};

/// True when `dir` holds a complete trial: summary.json, metrics.csv, config.yaml, map.ot and
/// trajectory.csv, non-empty, with metrics.csv holding one row per motion of the summary and its
/// last row the summary's detections and plan duration (an altered or mixed folder is not).
bool trialComplete(const std::filesystem::path& dir);
/// Why `dir` is not a complete trial ("" when it is): the missing file, or the first defect of
/// summary.json or metrics.csv (a corrupt cell named by file, line and column).
std::string trialIncompleteReason(const std::filesystem::path& dir);

/// Creates `out_dir` and writes `out_dir/experiment.yaml`, or checks that the one there describes
/// `spec` (InputError otherwise): what a run, or a job array's submission, starts with. True when
/// it wrote experiment.yaml now (the folder held no experiment).
bool prepareExperimentFolder(const ExperimentSpec& spec, const std::filesystem::path& out_dir);

/// Removes the experiment.yaml a refused run wrote (prepareExperimentFolder gave true and no
/// trial ran), so that the corrected command is not refused as "a different experiment".
void forgetRefusedExperiment(const std::filesystem::path& out_dir);

/// Checks every (scenario, planner) of `spec` with `executable run --check` (InputError listing
/// the ones that fail): what a job array's submission does once, before any task waits in a queue.
void checkExperiment(const ExperimentSpec& spec, const std::filesystem::path& out_dir,
                     const std::filesystem::path& executable);

/// Runs every trial of `spec` in `options.shard` that is not complete in `out_dir`. Writes (or, on
/// a rerun, checks) `out_dir/experiment.yaml`; throws InputError when it describes a different
/// experiment, when another run holds the same shard of `out_dir` or runs it with another shard
/// count, or when a scene or planner of the pending trials does not pass `run --check`.
/// `progress` is called after every start and end of a trial.
RunReport runExperiment(const ExperimentSpec& spec, const std::filesystem::path& out_dir, const RunOptions& options,
                        const std::function<void(const RunProgress&)>& progress = {});

}  // namespace fruitcover::experiment
