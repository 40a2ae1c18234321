// libFuzzer target: the config reader accepts a file or rejects it with std::invalid_argument.
#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>

#include "acerac/core/base/config_file.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    try {
        acerac::parse_config(std::string(reinterpret_cast<const char*>(data), size), "fuzz.ini");
    } catch (const std::invalid_argument&) {
    }
    return 0;
}
