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

/// True when `dir` holds a complete trial: a parsable summary.json with the final metrics and a
/// metrics.csv with its header and at least one row.
bool trialComplete(const std::filesystem::path& dir);

/// Runs every trial of `spec` in `options.shard` that is not complete in `out_dir`. Writes (or, on
/// a rerun, checks) `out_dir/experiment.yaml`; throws InputError when it describes a different
/// experiment or when another run holds the same shard of `out_dir`. `progress` is called after
/// every start and end of a trial.
RunReport runExperiment(const ExperimentSpec& spec, const std::filesystem::path& out_dir, const RunOptions& options,
                        const std::function<void(const RunProgress&)>& progress = {});

}  // namespace fruitcover::experiment
