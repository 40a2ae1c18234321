// The two tables of a run folder (docs/glossary.md#metrics): results.csv, one row per
// evaluation, and progress.csv, one row every --log-every steps. Rows are appended; a checkpoint
// records each file as written (CsvTableRecord), and a resume proves the files still begin with
// exactly those lines, cuts them there and recomputes the rest (docs/training.md#resume-checks).
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "acerac/core/agent/metrics.h"
#include "acerac/core/run/episode_tracker.h"
#include "acerac/core/run/evaluation.h"
#include "acerac/core/run/run_files.h"
#include "acerac/core/run/smoothness.h"

namespace acerac {

// Column names of results.csv, in order. New columns go at the end: readers find them by name.
const std::vector<std::string>& results_columns();

// The last row kept when a run resumes: the progress line shows its return again, and a
// checkpoint without its own wall time continues the clock from it.
struct LastEvalRow {
    bool present = false;
    double return_mean = 0, return_std = 0, length_mean = 0, wall_time_s = 0;
    int64_t step = 0;
};

class ResultsWriter {
  public:
    explicit ResultsWriter(const std::string& run_dir);
    // Resuming from a checkpoint that recorded the file: exactly its lines (CsvTable::restore).
    LastEvalRow restore(const CsvTableRecord& record, const std::string& checkpoint);
    // Resuming from a checkpoint that did not: the file's rows up to `step` (throws when its
    // header is not results_columns()).
    LastEvalRow resume_at(int64_t step);
    CsvTableRecord record() const { return table_.record(); }
    void sync() const { table_.sync(); }
    // One evaluation row; `behaviour` is the smoothness of the training episodes since the
    // previous row.
    void write(int64_t step, const EvalResult& eval, const SmoothnessStats& behaviour,
               double wall_time_s);

  private:
    LastEvalRow last_row() const;

    CsvTable table_;
};

class ProgressWriter {
  public:
    explicit ProgressWriter(const std::string& run_dir);
    // Resuming: as ResultsWriter's (with the file's own columns).
    void restore(const CsvTableRecord& record, const std::string& checkpoint);
    void resume_at(int64_t step);
    CsvTableRecord record() const { return table_ ? table_->record() : CsvTableRecord{}; }
    void sync() const {
        if (table_) table_->sync();
    }
    // The metrics of one update; a row shows each metric's mean over the updates since the
    // previous row (NaN where it was not reported).
    void add_metrics(const Metrics& metrics);
    // One row: time_step, steps_per_s, train_return_mean (NaN when no episode ended),
    // train_episodes, wall_time_s, then the metrics. A metric's column appears with its first
    // row; earlier rows show NaN there.
    void write(int64_t step, double steps_per_s, const std::vector<EndedEpisode>& episodes,
               double wall_time_s);

  private:
    std::string path_;
    std::unique_ptr<CsvTable> table_;  // created with the first row (or by resume_at)
    std::vector<std::string> names_;   // metrics seen since the start, in order of appearance
    std::vector<double> sums_;
    std::vector<long> counts_;
};

}  // namespace acerac
