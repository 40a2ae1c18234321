// checkpoint.pt, the state of a training run: the one place that knows its layout. The file is a
// TensorArchive (docs/checkpoints.md#format); the one it replaces is kept as checkpoint.prev.pt.
// Keys (docs/glossary.md#checkpoint-keys):
//   meta/algo, meta/env           which run it belongs to (strings; checked on load)
//   loop/counters                 [step, eval_index, next_eval, next_log, next_checkpoint]
//   loop/wall_time_s              training wall time so far (absent in old files)
//   loop/torch_rng                LibTorch's global CPU generator
//   loop/train_smoothness         the episode tracker's smoothness sums
//   loop/episode_actions<i>       env i's actions in its running episode
//   loop/ended_*                  episodes ended since the last progress row (absent in old files)
//   loop/{results,progress}_bytes, _line_crcs   the CSVs as written (absent in old files)
//   train_env, eval_env, agent    the parts' own archives
#pragma once

#include <cstdint>
#include <string>

#include "acerac/core/agent/agent.h"
#include "acerac/core/env/vec_env.h"
#include "acerac/core/run/episode_tracker.h"
#include "acerac/core/run/run_files.h"

namespace acerac {

// File name of the checkpoint inside a run folder.
inline const char* kCheckpointFile = "checkpoint.pt";

// Where the loop is, and when it next evaluates, writes progress and checkpoints.
struct LoopCounters {
    int64_t step = 0;
    int64_t eval_index = 0;  // evaluations done (evaluation k uses its own block of seeds)
    int64_t next_eval = 0;
    int64_t next_log = 0;
    int64_t next_checkpoint = 0;
    bool operator==(const LoopCounters& o) const {
        return step == o.step && eval_index == o.eval_index && next_eval == o.next_eval &&
               next_log == o.next_log && next_checkpoint == o.next_checkpoint;
    }
};

// What is saved and restored. The parts are borrowed; a null part is neither written nor read
// (acerac evaluate restores the agent alone).
struct CheckpointParts {
    LoopCounters counters;
    // Seconds of training so far, so results.csv's wall time runs on across a resume; NaN after
    // loading a file that predates it.
    double wall_time_s = 0;
    Agent* agent = nullptr;
    VecEnv* train_env = nullptr;
    // The eval env too: a Bullet env's reset depends on its history (its first reset differs,
    // contact manifolds persist), as in PyBullet.
    VecEnv* eval_env = nullptr;
    EpisodeTracker* episodes = nullptr;
    bool global_rng = true;  // LibTorch's global CPU generator
    // results.csv and progress.csv as written when the checkpoint was taken, so a resume can
    // prove they are unchanged (docs/training.md#resume-checks); tables_recorded is false after
    // loading a checkpoint that has no such record.
    CsvTableRecord results, progress;
    bool tables_recorded = false;
};

class Checkpoint {
  public:
    // algo and env (canonical name) identify the run: written by save, checked by load.
    Checkpoint(std::string path, std::string algo, std::string env);
    // The checkpoint file of a run folder.
    static std::string path_in(const std::string& run_dir);

    const std::string& path() const { return path_; }
    bool exists() const;
    // Writes every part atomically (a temporary file renamed over the old checkpoint, which is
    // kept as checkpoint.prev.pt).
    void save(const CheckpointParts& parts) const;
    // Restores counters and the non-null parts. Throws std::runtime_error with one line:
    // "corrupt or truncated checkpoint P: why; the last good checkpoint is Q (step N): ..." (a
    // damaged file), "checkpoint P is for --algo A --env E, not a on e" (another run's),
    // "checkpoint P does not match this run: ..." (missing keys, other sizes, non-finite values).
    void load(CheckpointParts& parts) const;

  private:
    std::string path_, algo_, env_;
};

// Before `train --resume DIR`: DIR's checkpoint.pt (if any) reads as Checkpoint::load reads it, so
// a bad file is reported at once, in one line, before the run starts. (results.csv and
// progress.csv are checked against the checkpoint's record as the run resumes.)
void check_resumable(const std::string& run_dir);

}  // namespace acerac
