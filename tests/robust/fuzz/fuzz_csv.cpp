// libFuzzer target: the CSV reader accepts a file or rejects it with std::invalid_argument.
#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>

#include "acerac/core/base/csv_reader.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    try {
        const acerac::CsvData d =
            acerac::parse_csv(std::string(reinterpret_cast<const char*>(data), size), "fuzz.csv");
        d.require_numbers(acerac::CsvNumber::kAny);
    } catch (const std::invalid_argument&) {
    }
    return 0;
}
