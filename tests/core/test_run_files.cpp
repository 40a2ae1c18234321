// Run-folder files: write_file_atomic and CsvTable (header, columns added later, rows kept on
// resume, the file's own header adopted).
#include <unistd.h>

#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>
#include <string>

#include "acerac/core/run/run_files.h"
#include "tests/support/temp_dir.h"

namespace fs = std::filesystem;
using acerac::CsvTable;
using acerac::read_file;
using acerac::write_file_atomic;
using acerac::testing::TempDir;

TEST_CASE("write_file_atomic replaces the whole file and leaves no temporary", "[run_files]") {
    TempDir dir("atomic");
    const std::string p = dir.file("a.txt");
    write_file_atomic(p, std::string(10000, 'x'));
    write_file_atomic(p, "short\n");
    CHECK(read_file(p) == "short\n");
    CHECK(dir.entries() == 1);  // the temporary was renamed, not left behind
    CHECK_THROWS_WITH(write_file_atomic(dir.file("no/such/dir/b.txt"), "x"),
                      Catch::Contains("cannot write"));
    CHECK_THROWS_WITH(read_file(dir.file("missing.txt")), Catch::Contains("missing.txt"));
}

TEST_CASE("CsvTable writes its header and rows - columns added later are nan before",
          "[run_files]") {
    TempDir dir("csv");
    const std::string p = dir.file("t.csv");
    CsvTable t(p, {"time_step", "a"});
    t.flush();
    CHECK(read_file(p) == "time_step,a\n");
    t.add_row({0, 1.5});
    t.add_row({10, -2});
    CHECK_THROWS_AS(t.add_row({1, 2, 3}), std::logic_error);
    t.add_columns({"b", "c"});
    t.add_row({20, 3, 4, 5});
    t.flush();
    CHECK(read_file(p) == "time_step,a,b,c\n0,1.5,nan,nan\n10,-2,nan,nan\n20,3,4,5\n");
    CHECK(t.rows() == 3);
    CHECK(dir.entries() == 1);
}

TEST_CASE("CsvTable resumes: load_existing checks or adopts the header, keep_rows_until cuts",
          "[run_files]") {
    TempDir dir("resume");
    const std::string p = dir.file("t.csv");
    write_file_atomic(p, "time_step,a\n0,1\n100,2\n200,3\n300,4\n");
    CsvTable t(p, {"time_step", "a"});
    t.load_existing();
    CHECK(t.rows() == 4);
    t.keep_rows_until(200);  // rows after the checkpoint's step go
    t.add_row({300, 9});
    t.flush();
    CHECK(read_file(p) == "time_step,a\n0,1\n100,2\n200,3\n300,9\n");

    CsvTable other(p, {"time_step", "b"});
    CHECK_THROWS_WITH(other.load_existing(), Catch::Contains("unexpected header"));
    CsvTable any(p, {});
    any.load_existing(/*any_header=*/true);
    CHECK(any.columns() == std::vector<std::string>{"time_step", "a"});
    CHECK(any.rows() == 4);
    write_file_atomic(p, "");
    CHECK_THROWS_WITH(any.load_existing(true), Catch::Contains("empty file"));
}
