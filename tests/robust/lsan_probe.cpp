// Leaks 77 bytes on purpose: its test passes only when LeakSanitizer reports the leak, so the
// sanitizer job cannot silently run with leak detection off (CMakePresets.json, `asan`).
#include <cstdlib>

namespace {
void* volatile kept = nullptr;
}

int main() {
    kept = std::malloc(77);
    kept = nullptr;  // the only pointer is gone: a leak at exit
    return 0;
}
