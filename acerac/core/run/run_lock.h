// One process per run folder: a run holds an exclusive flock on <run_dir>/.lock for its whole
// life, with its pid written into the file. The kernel drops the lock when the process dies (also
// by kill -9), so a lock file left by a dead run never blocks; the file itself stays (removing it
// would let two processes lock two different inodes of the same name).
#pragma once

#include <string>

namespace acerac {

class RunLock {
  public:
    // Locks run_dir (which must exist). Throws std::invalid_argument naming the holder's pid when
    // another process holds it, RunFailure (a failed write) when the lock file cannot be created.
    explicit RunLock(const std::string& run_dir);
    ~RunLock();
    RunLock(const RunLock&) = delete;
    RunLock& operator=(const RunLock&) = delete;

    // The pid of the process holding run_dir's lock, or 0 when none does (no lock file, or its
    // writer is gone). Does not create the lock file.
    static long holder(const std::string& run_dir);
    // Throws std::invalid_argument naming the holder when a process holds run_dir's lock (for
    // commands that write into a run folder without running it, e.g. recordings).
    static void require_unused(const std::string& run_dir);

  private:
    // With the lock held the folder is ours: the temporary files of atomic writes that a killed
    // process left behind (NAME.tmp, NAME.tmp<pid>) go.
    static void remove_stale_temp_files(const std::string& run_dir);
    int fd_ = -1;
};

// True when `path` (existing or not) lies inside folder `dir`, symlinks resolved: a command that
// writes there (e.g. `evaluate --record OUT`) holds the folder's RunLock while it does.
bool path_is_inside(const std::string& path, const std::string& dir);

// Name of the lock file inside a run folder.
inline const char* kRunLockFile = ".lock";

}  // namespace acerac
