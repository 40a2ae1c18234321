// Robustness of the core's file and size handling: the run-folder lock (held, released on exit and
// on kill -9), the shared CSV reader's line-numbered errors, memory estimates refusing absurd
// sizes, the checkpoint loader refusing truncated, corrupt and crafted files, and writes that
// fail past a file size limit.
#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <torch/torch.h>
#include <unistd.h>

#include <catch2/catch.hpp>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "acerac/core/checkpoint_file.h"
#include "acerac/core/csv_reader.h"
#include "acerac/core/memory_budget.h"
#include "acerac/core/replay.h"
#include "acerac/core/run_failure.h"
#include "acerac/core/run_files.h"
#include "acerac/core/run_lock.h"
#include "robust_test_util.h"

namespace fs = std::filesystem;
using Catch::Contains;

TEST_CASE("run lock: one holder, named by pid; released on exit and on kill -9", "[robust][lock]") {
    robust_test::TempDir dir;
    CHECK(acerac::RunLock::holder(dir.path) == 0);  // no lock file yet
    {
        acerac::RunLock lock(dir.path);
        CHECK(acerac::RunLock::holder(dir.path) == ::getpid());
        // A second lock (another open file description, as another process has) is refused.
        CHECK_THROWS_WITH(acerac::RunLock(dir.path),
                          Contains("in use by process " + std::to_string(::getpid())));
        CHECK_THROWS_AS(acerac::RunLock::require_unused(dir.path), std::invalid_argument);
    }
    CHECK(acerac::RunLock::holder(dir.path) == 0);  // the file stays, the lock is gone
    CHECK(fs::exists(dir.path + "/.lock"));
    CHECK_NOTHROW(acerac::RunLock(dir.path));

    // A child holds the lock, then is killed by SIGKILL: its stale lock file never blocks.
    int ready[2];
    REQUIRE(::pipe(ready) == 0);
    const pid_t child = ::fork();
    REQUIRE(child >= 0);
    if (child == 0) {
        try {
            acerac::RunLock lock(dir.path);
            const char c = 'x';
            (void)!::write(ready[1], &c, 1);
            ::pause();
        } catch (...) {
        }
        ::_exit(3);
    }
    char c = 0;
    REQUIRE(::read(ready[0], &c, 1) == 1);
    CHECK(acerac::RunLock::holder(dir.path) == child);
    CHECK_THROWS_WITH(acerac::RunLock(dir.path),
                      Contains("in use by process " + std::to_string(child)));
    ::kill(child, SIGKILL);
    int status = 0;
    ::waitpid(child, &status, 0);
    ::close(ready[0]);
    ::close(ready[1]);
    CHECK(acerac::RunLock::holder(dir.path) == 0);
    CHECK_NOTHROW(acerac::RunLock(dir.path));
}

TEST_CASE("path_is_inside: what writes into a run folder", "[robust][lock]") {
    robust_test::TempDir dir;
    fs::create_directories(dir.path + "/run/videos");
    CHECK(acerac::path_is_inside(dir.path + "/run/videos/a.mp4", dir.path + "/run"));
    CHECK(acerac::path_is_inside(dir.path + "/run/new/b.gif", dir.path + "/run/"));
    CHECK(acerac::path_is_inside(dir.path + "/other/../run/c.mp4", dir.path + "/run"));
    CHECK_FALSE(acerac::path_is_inside(dir.path + "/run2/a.mp4", dir.path + "/run"));
    CHECK_FALSE(acerac::path_is_inside(dir.path + "/a.mp4", dir.path + "/run"));
    fs::create_symlink(dir.path + "/run", dir.path + "/link");
    CHECK(acerac::path_is_inside(dir.path + "/link/v.mp4", dir.path + "/run"));
}

TEST_CASE("CSV reader: rows, and malformed lines with FILE:LINE and the reason", "[robust][csv]") {
    const auto d = acerac::parse_csv("a,b\n1,2\n\n 3 , nan \n", "t.csv");
    REQUIRE(d.rows.size() == 2);
    CHECK(d.header == std::vector<std::string>{"a", "b"});
    CHECK(d.lines == std::vector<int>{2, 4});
    CHECK(d.number(1, 0) == 3.0);
    CHECK(std::isnan(d.number(1, 1, acerac::CsvNumber::kAny)));
    CHECK_THROWS_WITH(d.number(1, 1),
                      Contains("t.csv:4") && Contains("'b'") && Contains("not finite"));
    struct Case {
        const char* text;
        const char* expect;
    };
    const Case cases[] = {
        {"a,b\n1,2\n3\n", "t.csv:3: 1 fields, the header has 2"},
        {"a,b\n1,2,3\n", "t.csv:2: 3 fields"},
        {"a,a\n1,2\n", "t.csv:1: column 'a' given twice"},
        {"a,,b\n", "t.csv:1: empty column name"},
        {"", "t.csv:1: empty file"},
        {"\n\n", "empty file"},
    };
    for (const auto& c : cases) {
        INFO(c.text);
        CHECK_THROWS_WITH(acerac::parse_csv(c.text, "t.csv"), Contains(c.expect));
    }
    CHECK_THROWS_WITH(acerac::parse_csv(std::string("a\n1\n\0\n", 6), "t.csv"),
                      Contains("t.csv:3: NUL byte"));
    const auto bad = acerac::parse_csv("a,b\n1,x\n2,1e999\n", "t.csv");
    CHECK_THROWS_WITH(bad.require_numbers(acerac::CsvNumber::kAny),
                      Contains("t.csv:2: column 'b': 'x' is not a number"));
    CHECK_THROWS_WITH(bad.number(1, 1, acerac::CsvNumber::kAny),
                      Contains("t.csv:3") && Contains("not a number"));
    CHECK_THROWS_WITH(acerac::parse_csv("a\n,\n", "t.csv"), Contains("t.csv:2: 2 fields"));
}

TEST_CASE("resuming refuses a results.csv with a malformed row, naming the line", "[robust][csv]") {
    robust_test::TempDir dir;
    const std::string path = dir.path + "/results.csv";
    acerac::CsvTable table(path, {"time_step", "x"});
    table.add_row({0, 1.5});
    table.add_row({100, std::nan("")});
    table.flush();
    acerac::CsvTable again(path, {"time_step", "x"});
    again.load_existing();
    CHECK(again.rows() == 2);
    robust_test::write(path, "time_step,x\n0,1.5\n100\n");
    CHECK_THROWS_WITH(again.load_existing(), Contains(path + ":3: 1 fields"));
    robust_test::write(path, "time_step,x\n0,1.5\n1oo,2\n");
    CHECK_THROWS_WITH(again.load_existing(), Contains(path + ":3: column 'time_step'"));
    robust_test::write(path, "time_step,y\n0,1.5\n");
    CHECK_THROWS_WITH(again.load_existing(), Contains(path + ":1: unexpected header"));
}

TEST_CASE("memory estimates refuse what the machine cannot hold", "[robust][memory]") {
    const double available = acerac::available_memory_bytes();
    CHECK(available > 0);
    CHECK_NOTHROW(acerac::require_memory(1e6, "a little", "test"));
    CHECK_THROWS_WITH(
        acerac::require_memory(available * 2 + 1e12, "--thing 7", "7 x huge"),
        Contains("--thing 7 needs about") && Contains("(7 x huge)") && Contains("available"));
    CHECK(acerac::format_bytes(1536) == "1.5 KiB");
    CHECK(acerac::format_bytes(12) == "12 B");
    // The replay knows its fields' sizes: [capacity, envs, 17] float32 + [capacity, envs] bool.
    const std::vector<acerac::ReplayField> fields = {{"obs", {17}, torch::kFloat32},
                                                     {"done", {}, torch::kBool}};
    CHECK(acerac::ReplayStorage::transition_bytes(fields) == 17 * 4 + 1);
    CHECK(acerac::ReplayStorage::bytes_needed(1000, 2, fields) == 1000 * 2 * 69.0);
    CHECK_THROWS_WITH(acerac::ReplayStorage(int64_t{1} << 50, 1, fields, "--buffer-size X"),
                      Contains("--buffer-size X needs about") && Contains("69 B"));
    CHECK_NOTHROW(acerac::ReplayStorage(1000, 2, fields));
}

TEST_CASE("checkpoint loader: truncated, corrupt and size-claiming files give one line",
          "[robust][checkpoint]") {
    const std::string good = robust_test::sample_checkpoint();
    const auto dir = acerac::check_checkpoint_bytes(good, "good.pt");
    CHECK(dir.records >= 3);
    CHECK(dir.data_bytes > 0);
    CHECK(dir.data_bytes < static_cast<double>(good.size()));
    robust_test::TempDir tmp;
    const std::string path = tmp.path + "/checkpoint.pt";
    robust_test::write(path, good);
    torch::serialize::InputArchive ok;
    CHECK_NOTHROW(acerac::load_checkpoint(ok, path));

    auto error_of = [&](const std::string& bytes) -> std::string {
        robust_test::write(path, bytes);
        torch::serialize::InputArchive ar;
        try {
            acerac::load_checkpoint(ar, path);
        } catch (const std::runtime_error& e) {
            return std::string("runtime_error: ") + e.what();
        } catch (const std::invalid_argument& e) {
            return std::string("invalid_argument: ") + e.what();
        }
        return "";
    };
    for (size_t cut : {size_t{0}, size_t{10}, good.size() / 3, good.size() / 2, good.size() - 1}) {
        INFO("truncated at " << cut);
        const std::string e = error_of(good.substr(0, cut));
        CHECK_THAT(e, Contains("runtime_error: corrupt or truncated checkpoint " + path));
        CHECK(e.find('\n') == std::string::npos);
    }
    CHECK_THAT(error_of(std::string(4096, 'x')), Contains("no zip directory"));
    CHECK_THAT(error_of(""), Contains("too short"));
    CHECK_THAT(error_of("nope"), Contains("cannot read checkpoint") || Contains("too short"));

    // A record whose directory entry claims 4 GiB (what torch would allocate before reading).
    const std::string huge = robust_test::with_claimed_size(good, 0xFFFFFFF0u);
    CHECK_THAT(error_of(huge), Contains("claims 4 GiB") || Contains("claims 4.0"));
    // A consistent claim (compressed = uncompressed) beyond the file: past the end.
    CHECK_THAT(error_of(robust_test::with_claimed_size(good, 0xFFFFFFF0u, true)),
               Contains("past the end"));
    // More than the available memory (here made small): refused with the estimate.
    ::setenv("ACERAC_AVAILABLE_MEMORY", "1000", 1);
    const std::string small = error_of(good);
    ::unsetenv("ACERAC_AVAILABLE_MEMORY");
    CHECK_THAT(small, Contains("invalid_argument: checkpoint " + path + " needs about") &&
                          Contains("1000 B available"));
}

TEST_CASE("a write past the file size limit fails in one line and keeps the previous file",
          "[robust][write]") {
    robust_test::TempDir dir;
    const std::string path = dir.path + "/results.csv";
    acerac::write_file_atomic(path, "old\n");
    // As under `ulimit -f 4` with SIGXFSZ ignored (the CLI ignores it): write() fails with EFBIG.
    struct rlimit before {};
    REQUIRE(::getrlimit(RLIMIT_FSIZE, &before) == 0);
    struct rlimit limited = before;
    limited.rlim_cur = 4096;
    const auto old_handler = ::signal(SIGXFSZ, SIG_IGN);
    REQUIRE(::setrlimit(RLIMIT_FSIZE, &limited) == 0);
    std::string error_atomic, error_table;
    try {
        acerac::write_file_atomic(path, std::string(10000, 'x'));
    } catch (const acerac::RunFailure& e) {
        error_atomic = e.what();
    }
    acerac::CsvTable table(path, {"time_step", "value"});
    for (int i = 0; i < 1000; ++i) table.add_row({i * 1000.0, 0.125 * i});
    try {
        table.flush();
    } catch (const acerac::RunFailure& e) {
        error_table = e.what();
    }
    ::setrlimit(RLIMIT_FSIZE, &before);
    ::signal(SIGXFSZ, old_handler);
    const std::string want = "cannot write " + path + ": " + std::strerror(EFBIG);
    CHECK(error_atomic == want);
    CHECK(error_table == want);
    CHECK(robust_test::slurp(path) == "old\n");
    // No temporary file is left behind.
    int files = 0;
    for (const auto& entry : fs::directory_iterator(dir.path)) files += entry.is_regular_file();
    CHECK(files == 1);
    // Once the limit is lifted the same write succeeds.
    table.flush();
    CHECK(acerac::read_csv(path).texts.size() == 1000);
}
