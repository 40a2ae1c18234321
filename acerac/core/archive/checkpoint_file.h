// Reading a checkpoint file safely (docs/checkpoints.md): it must be a regular file whose size
// fits in memory, not a checkpoint of the old torch-zip format, and then a well-formed
// TensorArchive whose checksum matches; anything else gives one line, never a crash, a hang or a
// huge allocation.
#pragma once

#include <string>

#include "acerac/core/archive/tensor_archive.h"

namespace acerac {

// The file's archive; throws std::runtime_error "corrupt or truncated checkpoint PATH: reason",
// "cannot read checkpoint PATH: reason" (not a regular file, unreadable) or "checkpoint PATH is in
// the torch-zip format ...", and std::invalid_argument when it is larger than the memory available.
TensorArchive load_checkpoint(const std::string& path);
// The same from the file's bytes (`name` in messages).
TensorArchive load_checkpoint_bytes(const std::string& bytes, const std::string& name);

// The previous checkpoint kept beside `path` (checkpoint.pt -> checkpoint.prev.pt).
std::string previous_checkpoint_path(const std::string& path);

}  // namespace acerac
