#include "acerac/core/run/run_writers.h"

#include <algorithm>
#include <cmath>
#include <filesystem>

namespace acerac {

namespace {
// progress.csv's own columns, before the agent's metrics.
const std::vector<std::string> kProgressColumns = {"time_step", "steps_per_s", "train_return_mean",
                                                   "train_episodes", "wall_time_s"};
}  // namespace

const std::vector<std::string>& results_columns() {
    static const std::vector<std::string> cols = {"time_step",
                                                  "eval_return_mean",
                                                  "eval_return_std",
                                                  "eval_length_mean",
                                                  "wall_time_s",
                                                  "eval_action_msd",
                                                  "eval_action_hf_power",
                                                  "train_action_msd",
                                                  "train_action_hf_power",
                                                  "eval_action_mean_freq_hz",
                                                  "train_action_mean_freq_hz"};
    return cols;
}

ResultsWriter::ResultsWriter(const std::string& run_dir)
    : table_(run_dir + "/results.csv", results_columns()) {}

LastEvalRow ResultsWriter::restore(const CsvTableRecord& record, const std::string& checkpoint) {
    table_.restore(record, checkpoint);
    if (record.bytes > 0 && table_.columns() != results_columns()) {
        throw std::runtime_error(checkpoint + " recorded a results.csv with other columns");
    }
    return last_row();
}

LastEvalRow ResultsWriter::resume_at(int64_t step) {
    table_.load_existing();
    table_.keep_rows_until(static_cast<double>(step));
    table_.flush();
    return last_row();
}

LastEvalRow ResultsWriter::last_row() const {
    const std::vector<double> row = table_.last_row();  // results_columns() order
    if (row.size() < 5) return {};
    return {true, row[1], row[2], row[3], row[4], static_cast<int64_t>(row[0])};
}

void ResultsWriter::write(int64_t step, const EvalResult& e, const SmoothnessStats& behaviour,
                          double wall_time_s) {
    table_.add_row({static_cast<double>(step), e.return_mean, e.return_std, e.length_mean,
                    wall_time_s, e.smoothness.msd, e.smoothness.hf_power_share, behaviour.msd,
                    behaviour.hf_power_share, e.smoothness.mean_freq_hz, behaviour.mean_freq_hz});
    table_.flush();
}

ProgressWriter::ProgressWriter(const std::string& run_dir) : path_(run_dir + "/progress.csv") {}

void ProgressWriter::restore(const CsvTableRecord& record, const std::string& checkpoint) {
    table_ = std::make_unique<CsvTable>(path_, std::vector<std::string>{});
    table_->restore(record, checkpoint);
    if (record.bytes == 0) table_.reset();  // created again with the next row
}

void ProgressWriter::resume_at(int64_t step) {
    if (!std::filesystem::exists(path_)) return;
    table_ = std::make_unique<CsvTable>(path_, std::vector<std::string>{});
    table_->load_existing(/*any_header=*/true);
    table_->keep_rows_until(static_cast<double>(step));
    table_->flush();
}

void ProgressWriter::add_metrics(const Metrics& metrics) {
    for (const auto& [name, value] : metrics.values) {
        const size_t i = std::find(names_.begin(), names_.end(), name) - names_.begin();
        if (i == names_.size()) names_.push_back(name), sums_.push_back(0.0), counts_.push_back(0);
        sums_[i] += value;
        ++counts_[i];
    }
}

void ProgressWriter::write(int64_t step, double steps_per_s,
                           const std::vector<EndedEpisode>& episodes, double wall_time_s) {
    if (!table_) table_ = std::make_unique<CsvTable>(path_, kProgressColumns);
    std::vector<std::string> added;
    for (const auto& name : names_) {
        const auto& cols = table_->columns();
        if (std::find(cols.begin(), cols.end(), name) == cols.end()) added.push_back(name);
    }
    table_->add_columns(added);
    double return_mean = std::nan("");
    if (!episodes.empty()) {
        return_mean = 0;
        for (const EndedEpisode& e : episodes) return_mean += e.episode_return;
        return_mean /= static_cast<double>(episodes.size());
    }
    std::vector<double> row = {static_cast<double>(step), steps_per_s, return_mean,
                               static_cast<double>(episodes.size()), wall_time_s};
    const auto& cols = table_->columns();
    for (size_t c = row.size(); c < cols.size(); ++c) {
        const size_t i = std::find(names_.begin(), names_.end(), cols[c]) - names_.begin();
        row.push_back(i < names_.size() && counts_[i] > 0 ? sums_[i] / counts_[i] : std::nan(""));
    }
    table_->add_row(row);
    table_->flush();
    std::fill(sums_.begin(), sums_.end(), 0.0);
    std::fill(counts_.begin(), counts_.end(), 0L);
}

}  // namespace acerac
