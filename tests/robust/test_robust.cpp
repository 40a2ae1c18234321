// Robustness of the core's file and size handling: the run-folder lock (held, released on exit and
// on kill -9), the shared CSV reader's line-numbered errors, memory estimates refusing absurd
// sizes, the checkpoint loader refusing truncated, corrupt and crafted files, and writes that
// fail past a file size limit.
#include <signal.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <torch/torch.h>
#include <unistd.h>

#include <catch2/catch.hpp>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "acerac/core/agent/replay.h"
#include "acerac/core/archive/checkpoint_file.h"
#include "acerac/core/base/csv_reader.h"
#include "acerac/core/base/memory_budget.h"
#include "acerac/core/base/run_failure.h"
#include "acerac/core/run/run_files.h"
#include "acerac/core/run/run_lock.h"
#include "robust_test_util.h"

namespace fs = std::filesystem;
using Catch::Contains;
using Catch::StartsWith;

TEST_CASE("run lock: one holder, named by pid - released on exit and on kill -9",
          "[robust][lock]") {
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

TEST_CASE("checkpoint loader: truncated, damaged, crafted and odd files give one line",
          "[robust][checkpoint]") {
    const std::string good = robust_test::sample_checkpoint();
    robust_test::TempDir tmp;
    const std::string path = tmp.path + "/checkpoint.pt";
    robust_test::write(path, good);
    CHECK_NOTHROW(acerac::load_checkpoint(path));

    auto error_of = [&](const std::string& bytes) -> std::string {
        robust_test::write(path, bytes);
        try {
            acerac::load_checkpoint(path);
        } catch (const std::runtime_error& e) {
            return std::string("runtime_error: ") + e.what();
        } catch (const std::invalid_argument& e) {
            return std::string("invalid_argument: ") + e.what();
        }
        return "";
    };
    const std::string corrupt = "runtime_error: corrupt or truncated checkpoint " + path + ": ";
    for (size_t cut : {size_t{0}, size_t{10}, good.size() / 3, good.size() / 2, good.size() - 1}) {
        INFO("truncated at " << cut);
        const std::string e = error_of(good.substr(0, cut));
        CHECK_THAT(e, StartsWith(corrupt));
        CHECK(e.find('\n') == std::string::npos);
    }
    CHECK_THAT(error_of(""), StartsWith(corrupt + "too short"));
    CHECK_THAT(error_of(std::string(4096, 'x')), StartsWith(corrupt + "checksum mismatch"));
    // Bit rot anywhere (header, tensor bytes, the checksum itself) fails the checksum.
    for (size_t at : {size_t{3}, size_t{40}, good.size() / 2, good.size() - 10, good.size() - 2}) {
        std::string flipped = good;
        flipped[at] = static_cast<char>(flipped[at] ^ 0x10);
        INFO("bit flipped at byte " << at);
        CHECK_THAT(error_of(flipped), StartsWith(corrupt + "checksum mismatch"));
    }
    // Crafted files with a valid checksum: every claim is checked before anything is allocated.
    const std::string header = robust_test::header_of(good);
    auto crafted = [&](const std::string& from, const std::string& to) {
        return error_of(robust_test::with_header(good, robust_test::replaced(header, from, to)));
    };
    CHECK_THAT(crafted("\"shape\":[16,", "\"shape\":[1000000000000,16,"),
               StartsWith(corrupt) && Contains("shape larger than the file"));
    CHECK_THAT(crafted("\"dtype\":\"F32\"", "\"dtype\":\"F128\""),
               Contains("unknown dtype 'F128'"));
    CHECK_THAT(crafted("{", "["), Contains("header is not valid JSON"));
    CHECK_THAT(crafted("\"data_offsets\":[0,", "\"data_offsets\":[1,"),
               Contains("holds 7 bytes, its shape 8"));
    // A record moved by a byte: a gap before it, an overlap after it.
    nlohmann::json moved = nlohmann::json::parse(header);
    for (auto& [key, entry] : moved.items()) {
        if (key == "__metadata__" || key == "crc32") continue;
        entry["data_offsets"][0] = entry["data_offsets"][0].get<uint64_t>() + 1;
        entry["data_offsets"][1] = entry["data_offsets"][1].get<uint64_t>() + 1;
        break;
    }
    CHECK_THAT(error_of(robust_test::with_header(good, moved.dump())),
               Contains("starts at byte 1 of the data, not 0"));
    CHECK_THAT(crafted("\"format_version\":\"1\"", "\"format_version\":\"7\""),
               Contains("format version '7'"));
    CHECK_THAT(crafted("\"crc32\"", "\"crc\\n32\""),
               Contains("record 'crc\\x0a32' has the unknown dtype 'U32'"));
    std::string long_header = good;
    long_header[7] = '\x7f';  // a header length of ~9e18 bytes
    CHECK_THAT(error_of(robust_test::resealed(long_header)), Contains("does not fit a file"));
    // A checkpoint of the torch-zip format that earlier versions wrote: what to do, in one line.
    const std::string old = robust_test::slurp(std::string(ACERAC_CORPUS_DIR) +
                                               "/checkpoint/torchscript_class_constant.pt");
    CHECK_THAT(error_of(old),
               StartsWith("runtime_error: checkpoint " + path + " is in the torch-zip format") &&
                   Contains("start it again"));
    // More than the available memory (here made small): refused with the estimate.
    ::setenv("ACERAC_AVAILABLE_MEMORY", "1000", 1);
    const std::string small = error_of(good);
    ::unsetenv("ACERAC_AVAILABLE_MEMORY");
    CHECK_THAT(small, Contains("invalid_argument: checkpoint " + path + " needs about") &&
                          Contains("1000 B available"));
    // Not a regular file: a FIFO would hang the read, /dev/zero would never end it.
    fs::remove(path);
    REQUIRE(::mkfifo(path.c_str(), 0600) == 0);
    CHECK_THROWS_WITH(acerac::load_checkpoint(path),
                      "cannot read checkpoint " + path + ": not a regular file");
    fs::remove(path);
    fs::create_symlink("/dev/zero", path);
    CHECK_THROWS_WITH(acerac::load_checkpoint(path),
                      "cannot read checkpoint " + path + ": not a regular file");
}

TEST_CASE("checkpoint loader: a non-finite value or another network's shape is refused",
          "[robust][checkpoint]") {
    robust_test::SmallRun run("sac", "Pendulum", 40);
    const std::string good = run.checkpoint();
    robust_test::TempDir tmp;
    const std::string path = tmp.path + "/checkpoint.pt";
    // A NaN in the first float of a parameter's bytes, written with a valid checksum.
    const std::string header = robust_test::header_of(good);
    const std::string key = "\"agent/learner/actor/";
    const size_t entry = header.find(key);
    REQUIRE(entry != std::string::npos);
    const size_t offsets = header.find("\"data_offsets\":[", entry) + 16;
    const size_t begin = std::stoull(header.substr(offsets));
    std::string nan = good;
    const float bad = std::nanf("");
    std::memcpy(&nan[8 + header.size() + begin], &bad, sizeof bad);
    robust_test::write(path, robust_test::resealed(nan));
    robust_test::SmallRun target("sac", "Pendulum", 0);
    CHECK_THROWS_WITH(target.load(path),
                      StartsWith("corrupt or truncated checkpoint " + path + ": agent/learner/") &&
                          Contains("holds non-finite numbers; no earlier checkpoint is kept"));
    robust_test::write(path, good);
    CHECK_NOTHROW(target.load(path));
    robust_test::SmallRun other("sac", "Hopper", 0);  // other sizes
    CHECK_THROWS_WITH(other.load(path), Contains("is for --algo sac --env Pendulum"));
}

TEST_CASE("CSV tables: rows appended, a failed append cut back, restored only as written",
          "[robust][write]") {
    robust_test::TempDir dir;
    const std::string path = dir.path + "/progress.csv";
    auto inode = [&] {
        struct stat st {};
        return ::stat(path.c_str(), &st) == 0 ? static_cast<long>(st.st_ino) : 0L;
    };
    acerac::CsvTable table(path, {"time_step", "x"});
    for (int i = 0; i < 3; ++i) table.add_row({i * 10.0, 0.5 * i});
    table.flush();
    const acerac::CsvTableRecord first = table.record();
    const std::string first_text = robust_test::slurp(path);
    CHECK(first_text == "time_step,x\n0,0\n10,0.5\n20,1\n");
    CHECK(first.bytes == static_cast<int64_t>(first_text.size()));
    CHECK(first.line_crcs.size() == 4);
    const long before = inode();
    for (int i = 3; i < 5; ++i) table.add_row({i * 10.0, 0.5 * i});
    table.flush();
    CHECK(inode() == before);  // appended, not rewritten (a rewrite renames a new file in)
    CHECK(robust_test::slurp(path) == first_text + "30,1.5\n40,2\n");
    const acerac::CsvTableRecord second = table.record();

    // A failed append (past `ulimit -f`, SIGXFSZ ignored) is cut back to the last whole row.
    struct rlimit limit {};
    REQUIRE(::getrlimit(RLIMIT_FSIZE, &limit) == 0);
    struct rlimit small = limit;
    small.rlim_cur = static_cast<rlim_t>(second.bytes + 10);
    const auto old_handler = ::signal(SIGXFSZ, SIG_IGN);
    for (int i = 5; i < 100; ++i) table.add_row({i * 10.0, 0.5 * i});
    REQUIRE(::setrlimit(RLIMIT_FSIZE, &small) == 0);
    std::string error;
    try {
        table.flush();
    } catch (const acerac::RunFailure& e) {
        error = e.what();
    }
    ::setrlimit(RLIMIT_FSIZE, &limit);
    ::signal(SIGXFSZ, old_handler);
    CHECK(error == "cannot write " + path + ": " + std::strerror(EFBIG));
    CHECK(static_cast<int64_t>(fs::file_size(path)) == second.bytes);

    // Restored from the first record: the file is cut to its lines (later ones are recomputed).
    acerac::CsvTable resumed(path, {});
    resumed.restore(first, "ck.pt");
    CHECK(resumed.rows() == 3);
    CHECK(resumed.columns() == std::vector<std::string>{"time_step", "x"});
    CHECK(robust_test::slurp(path) == first_text);
    resumed.add_row({30, 9});
    resumed.flush();
    CHECK(robust_test::slurp(path) == first_text + "30,9\n");
    // A line changed before the recorded end: refused, naming it, the file left as it is.
    robust_test::write(path, "time_step,x\n0,0\n10,0.25\n20,1\n");
    acerac::CsvTable tampered(path, {});
    CHECK_THROWS_WITH(tampered.restore(first, "ck.pt"),
                      path + ":3: differs from the line the run wrote before its checkpoint ck.pt");
    CHECK(robust_test::slurp(path) == "time_step,x\n0,0\n10,0.25\n20,1\n");
    robust_test::write(path, "time_step,x\n0,0\n");
    CHECK_THROWS_WITH(tampered.restore(first, "ck.pt"), Contains("fewer than the"));
    // Nothing recorded (no row written before the checkpoint): whatever is there goes.
    tampered.restore(acerac::CsvTableRecord{}, "ck.pt");
    CHECK_FALSE(fs::exists(path));
    // A new column: the next flush rewrites the file with the longer header.
    acerac::CsvTable grown(path, {"time_step"});
    grown.add_row({0});
    grown.flush();
    grown.add_columns({"loss"});
    grown.add_row({10, 0.5});
    grown.flush();
    CHECK(robust_test::slurp(path) == "time_step,loss\n0,nan\n10,0.5\n");
    CHECK(grown.record().line_crcs.size() == 3);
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
