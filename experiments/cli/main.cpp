// acerac: the command-line entry point (train, evaluate, rollout, replay, envs, algos).
#include <malloc.h>

#include <csignal>

#include "experiments/cli/commands.h"

int main(int argc, char** argv) {
    // glibc would mmap/munmap every tensor >= 128 KiB; page faults dominate an update in these VMs
    // (3x slower; docs/performance.md#allocator-thresholds). Keep large blocks in the heap instead.
    mallopt(M_MMAP_THRESHOLD, 256 << 20);
    mallopt(M_TRIM_THRESHOLD, 512 << 20);
    // Past a file size limit (ulimit -f) a write then fails with EFBIG, which the writers report
    // in one line, instead of the signal killing the run mid-write.
    std::signal(SIGXFSZ, SIG_IGN);
    return acerac::cli::run_command_line(argc, argv);
}
