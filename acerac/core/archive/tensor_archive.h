// TensorArchive: named tensors and strings, the in-memory form of a checkpoint, and its file
// format, which the project writes and parses itself (docs/checkpoints.md#format): the safetensors
// layout (8-byte little-endian header length, a JSON header of names, dtypes, shapes and byte
// offsets with string metadata, then the raw little-endian tensor bytes) whose last record,
// `crc32`, is the CRC-32 of every byte before it. No byte of a file reaches torch's unpickler:
// tensors are built from raw bytes after the header has been checked.
#pragma once

#include <torch/types.h>

#include <cstddef>
#include <functional>
#include <map>
#include <string>
#include <vector>

namespace acerac {

class TensorArchive {
  public:
    // A tensor under `key` (a detached, contiguous CPU view; written out by save_to).
    void write(const std::string& key, const torch::Tensor& value);
    // A string (the header's metadata) under `key`.
    void write(const std::string& key, const std::string& text);
    // Every entry of `sub` under "key/<its key>".
    void write(const std::string& key, const TensorArchive& sub);

    // The tensor under `key`; throws std::runtime_error "no record KEY" when absent.
    void read(const std::string& key, torch::Tensor& value) const;
    // The string under `key`; throws std::runtime_error when absent.
    void read(const std::string& key, std::string& text) const;
    // The entries under "key/", with that prefix removed; throws when there are none.
    void read(const std::string& key, TensorArchive& sub) const;
    // Whether a tensor is under `key`; reads it if so.
    bool try_read(const std::string& key, torch::Tensor& value) const;

    bool empty() const { return tensors_.empty() && strings_.empty(); }
    std::vector<std::string> keys() const;  // tensors', sorted

    // The file's bytes, in order, to `sink` (header, tensors in key order, crc32).
    void save_to(const std::function<void(const void*, size_t)>& sink) const;
    std::string to_bytes() const;
    // Parses a whole file; throws std::runtime_error "corrupt or truncated checkpoint NAME:
    // reason" for anything that is not a well-formed archive of this format.
    static TensorArchive from_bytes(const std::string& bytes, const std::string& name);

  private:
    std::map<std::string, torch::Tensor> tensors_;
    std::map<std::string, std::string> strings_;
};

// CRC-32 (zlib's, the polynomial of zip and PNG) of `size` bytes.
uint32_t crc32_of(const void* data, size_t size, uint32_t crc = 0);

}  // namespace acerac
