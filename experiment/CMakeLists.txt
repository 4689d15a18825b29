# experiment: batches of trials as separate processes (jobs, shards, resume) and the report over
# them (curves, Table I with significance tests, results.json).
fruitcover_add_library(experiment
  SOURCES src/spec.cpp src/runner.cpp src/plot.cpp src/report.cpp src/report_document.cpp src/slurm.cpp
  DEPS fruitcover::statistics fruitcover::outputs fruitcover::core
  PRIVATE_DEPS nlohmann_json::nlohmann_json PkgConfig::PLPLOT)

fruitcover_add_test(experiment_tests
  SOURCES test/spec_test.cpp test/report_test.cpp test/slurm_test.cpp
  DEPS fruitcover::experiment fruitcover::session nlohmann_json::nlohmann_json)

# `experiment --slurm` on a real single-node Slurm (scripts/slurm-local.sh; needs root, runs once).
find_program(FRUITCOVER_SLURMCTLD slurmctld PATHS /usr/sbin)
find_program(FRUITCOVER_SBATCH sbatch)
if(FRUITCOVER_SLURMCTLD AND FRUITCOVER_SBATCH)
  add_test(NAME slurm_array
           COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/test/slurm_array_test.py --cli $<TARGET_FILE:fruitcover>
                   --slurm-local ${PROJECT_SOURCE_DIR}/scripts/slurm-local.sh --out ${PROJECT_BINARY_DIR}/artifacts/slurm)
  set_tests_properties(slurm_array PROPERTIES TIMEOUT 300 RUN_SERIAL TRUE LABELS "slurm;e2e")
elseif(DEFINED ENV{CI})
  message(FATAL_ERROR "CI: Slurm is missing for the job-array test (scripts/setup.sh installs slurmctld slurmd slurm-client munge)")
endif()
