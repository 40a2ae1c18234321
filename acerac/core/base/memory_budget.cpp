#include "acerac/core/base/memory_budget.h"

#include <malloc.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <stdexcept>
#include <string>

namespace acerac {

namespace {

double meminfo_available() {
    std::ifstream in("/proc/meminfo");
    std::string key;
    double kib = 0;
    std::string unit;
    while (in >> key >> kib) {
        std::getline(in, unit);
        if (key == "MemAvailable:") return kib * 1024.0;
    }
    const long pages = ::sysconf(_SC_AVPHYS_PAGES), page = ::sysconf(_SC_PAGESIZE);
    if (pages > 0 && page > 0) return static_cast<double>(pages) * static_cast<double>(page);
    return std::numeric_limits<double>::infinity();  // unknown: never refuse
}

// What is left under this process's cgroup v2 limit (infinity without one).
double cgroup_available() {
    std::ifstream cg("/proc/self/cgroup");
    std::string line, group;
    while (std::getline(cg, line))
        if (line.rfind("0::", 0) == 0) group = line.substr(3);
    if (group.empty()) return std::numeric_limits<double>::infinity();
    const std::string dir = "/sys/fs/cgroup" + (group == "/" ? std::string() : group);
    std::ifstream max_in(dir + "/memory.max"), current_in(dir + "/memory.current");
    std::string max_text;
    double current = 0;
    if (!(max_in >> max_text) || max_text == "max" || !(current_in >> current)) {
        return std::numeric_limits<double>::infinity();
    }
    const double max = std::strtod(max_text.c_str(), nullptr);
    return max > current ? max - current : 0.0;
}

}  // namespace

double available_memory_bytes() {
    if (const char* text = std::getenv("ACERAC_AVAILABLE_MEMORY")) {
        char* end = nullptr;
        const double v = std::strtod(text, &end);
        if (end != text && *end == '\0' && v >= 0) return v;
        throw std::invalid_argument(std::string("ACERAC_AVAILABLE_MEMORY: '") + text +
                                    "' is not a number of bytes");
    }
    return std::min(meminfo_available(), cgroup_available());
}

double heap_in_use_bytes() {
    const struct mallinfo2 info = ::mallinfo2();
    return static_cast<double>(info.uordblks) + static_cast<double>(info.hblkhd);
}

std::string format_bytes(double bytes) {
    const char* units[] = {"B", "KiB", "MiB", "GiB", "TiB", "PiB", "EiB"};
    int u = 0;
    while (bytes >= 1024.0 && u < 6) bytes /= 1024.0, ++u;
    char buf[48];
    std::snprintf(buf, sizeof buf, u == 0 ? "%.0f %s" : "%.3g %s", bytes, units[u]);
    return buf;
}

void require_memory(double bytes, const std::string& what, const std::string& how) {
    const double available = available_memory_bytes();
    if (!(bytes <= available)) {
        throw std::invalid_argument(what + " needs about " + format_bytes(bytes) + " (" + how +
                                    "), more than the " + format_bytes(available) + " available");
    }
}

}  // namespace acerac
