// Sizes checked against the machine's memory before anything is allocated: a size whose estimate
// exceeds the available memory (--num-envs, --buffer-size, a batch, a checkpoint's tensors) is
// refused with one line giving the estimate, instead of swapping or being killed later.
#pragma once

#include <cstdint>
#include <string>

namespace acerac {

// Bytes the process can still get: MemAvailable of /proc/meminfo (sysconf's free pages when that
// is missing), capped by a cgroup v2 memory.max. $ACERAC_AVAILABLE_MEMORY (bytes) overrides it.
double available_memory_bytes();

// Throws std::invalid_argument "WHAT needs about X GiB (HOW), more than the Y GiB available" when
// bytes > available_memory_bytes(). `how` says how the estimate was made, e.g. "100000 x 2.1 MiB".
void require_memory(double bytes, const std::string& what, const std::string& how);

// Heap bytes this process has allocated now (glibc's mallinfo2): the difference around building
// one object measures what each further one will take.
double heap_in_use_bytes();

// "1.5 GiB", "340 KiB", "12 B".
std::string format_bytes(double bytes);

}  // namespace acerac
