// libFuzzer target: the checkpoint format's parser (docs/checkpoints.md#format). The input's
// checksum is recomputed first, so the mutations reach the header and layout checks instead of
// all failing the CRC; a bad file is rejected with std::runtime_error.
#include <torch/types.h>

#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>

#include "acerac/core/archive/checkpoint_file.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    std::string bytes(reinterpret_cast<const char*>(data), size);
    if (bytes.size() >= 4) {
        const uint32_t crc = acerac::crc32_of(bytes.data(), bytes.size() - 4);
        for (int i = 0; i < 4; ++i) bytes[bytes.size() - 4 + i] = static_cast<char>(crc >> (8 * i));
    }
    try {
        const acerac::TensorArchive archive = acerac::load_checkpoint_bytes(bytes, "fuzz.pt");
        for (const auto& key : archive.keys()) {
            torch::Tensor t;
            archive.read(key, t);
            if (t.numel() > 0) (void)t.sum().item<double>();  // touch every byte
        }
    } catch (const std::runtime_error&) {
    }
    return 0;
}
