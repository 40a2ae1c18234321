// Binary writer/reader for the Bullet envs' saved states: fixed-size values in native byte order
// (states are for checkpoints on the same machine type), every read bounds-checked so truncated
// or corrupt bytes give std::runtime_error instead of reading past the end.
#pragma once

#include <LinearMath/btQuaternion.h>
#include <LinearMath/btVector3.h>

#include <cstdint>
#include <cstring>
#include <stdexcept>
#include <string>
#include <type_traits>

namespace acerac::envs::bullet {

class StateWriter {
  public:
    explicit StateWriter(std::string& out) : out_(out) {}

    template <class T>
    void put(const T& value) {
        static_assert(std::is_trivially_copyable_v<T>, "raw values only");
        out_.append(reinterpret_cast<const char*>(&value), sizeof value);
    }
    void put_string(const std::string& s) {
        put(static_cast<uint32_t>(s.size()));
        out_.append(s);
    }
    void put_vector(const btVector3& v) {
        for (int i = 0; i < 3; ++i) put(static_cast<double>(v[i]));
    }
    void put_quaternion(const btQuaternion& q) {
        for (int i = 0; i < 4; ++i) put(static_cast<double>(q[i]));
    }

  private:
    std::string& out_;
};

class StateReader {
  public:
    // `what` prefixes the error messages (e.g. "Hopper state").
    StateReader(const std::string& in, std::string what) : in_(in), what_(std::move(what)) {}

    template <class T>
    T get() {
        static_assert(std::is_trivially_copyable_v<T>, "raw values only");
        need(sizeof(T));
        T value;
        std::memcpy(&value, in_.data() + pos_, sizeof value);
        pos_ += sizeof value;
        return value;
    }
    bool get_bool() {
        const uint8_t b = get<uint8_t>();
        if (b > 1) fail("corrupt flag");
        return b != 0;
    }
    // An integer that must lie in [lo, hi].
    int get_int(int lo, int hi, const char* name) {
        const int32_t v = get<int32_t>();
        if (v < lo || v > hi) fail(std::string("corrupt ") + name + " " + std::to_string(v));
        return v;
    }
    std::string get_string(size_t max_size) {
        const uint32_t n = get<uint32_t>();
        if (n > max_size) fail("corrupt string length");
        need(n);
        std::string s = in_.substr(pos_, n);
        pos_ += n;
        return s;
    }
    btVector3 get_vector() {
        const double x = get<double>(), y = get<double>(), z = get<double>();
        return btVector3(x, y, z);
    }
    btQuaternion get_quaternion() {
        const double x = get<double>(), y = get<double>(), z = get<double>(), w = get<double>();
        return btQuaternion(x, y, z, w);
    }
    size_t position() const { return pos_; }
    void expect_end() const {
        if (pos_ != in_.size()) fail(std::to_string(in_.size() - pos_) + " unexpected extra bytes");
    }
    [[noreturn]] void fail(const std::string& why) const {
        throw std::runtime_error(what_ + ": " + why + " (at byte " + std::to_string(pos_) + " of " +
                                 std::to_string(in_.size()) + ")");
    }

  private:
    void need(size_t n) const {
        if (in_.size() - pos_ < n) fail("truncated");
    }

    const std::string& in_;
    std::string what_;
    size_t pos_ = 0;
};

}  // namespace acerac::envs::bullet
