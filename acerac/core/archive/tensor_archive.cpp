#include "acerac/core/archive/tensor_archive.h"

#include <zlib.h>

#include <algorithm>
#include <cstring>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <tuple>

namespace acerac {

static_assert(__BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__,
              "the checkpoint format stores tensors little-endian, as this machine does");

namespace {

using Json = nlohmann::json;

constexpr const char* kMetadataKey = "__metadata__";
constexpr const char* kChecksumKey = "crc32";
constexpr const char* kFormat = "acerac-checkpoint";
constexpr const char* kFormatVersion = "1";
constexpr size_t kMaxRank = 16;

struct DtypeName {
    torch::ScalarType type;
    const char* name;  // safetensors' spelling
};
constexpr DtypeName kDtypes[] = {
    {torch::kFloat32, "F32"}, {torch::kFloat64, "F64"}, {torch::kFloat16, "F16"},
    {torch::kInt64, "I64"},   {torch::kInt32, "I32"},   {torch::kInt16, "I16"},
    {torch::kInt8, "I8"},     {torch::kUInt8, "U8"},    {torch::kBool, "BOOL"}};

const char* dtype_name(torch::ScalarType type) {
    for (const auto& d : kDtypes)
        if (d.type == type) return d.name;
    throw std::logic_error(std::string("checkpoint: no file dtype for ") + c10::toString(type));
}

// Names and strings from a damaged file may hold anything: messages show them escaped.
std::string printable(const std::string& s) {
    std::string out;
    for (unsigned char c : s.substr(0, 80)) {
        if (c >= 32 && c < 127) {
            out += static_cast<char>(c);
        } else {
            char hex[8];
            std::snprintf(hex, sizeof hex, "\\x%02x", c);
            out += hex;
        }
    }
    return s.size() > 80 ? out + "..." : out;
}

bool reserved(const std::string& key) {
    return key.empty() || key == kMetadataKey || key == kChecksumKey || key == "format" ||
           key == "format_version";
}

void check_key(const std::string& key) {
    if (reserved(key)) {
        throw std::logic_error("checkpoint: '" + key + "' is not a usable record name");
    }
}

uint64_t get_u64(const std::string& bytes, size_t at) {
    uint64_t v = 0;
    for (int i = 7; i >= 0; --i) v = (v << 8) | static_cast<unsigned char>(bytes[at + i]);
    return v;
}

uint32_t get_u32(const std::string& bytes, size_t at) {
    uint32_t v = 0;
    for (int i = 3; i >= 0; --i) v = (v << 8) | static_cast<unsigned char>(bytes[at + i]);
    return v;
}

std::string le_bytes(uint64_t v, int n) {
    std::string out(n, '\0');
    for (int i = 0; i < n; ++i) out[i] = static_cast<char>((v >> (8 * i)) & 0xFF);
    return out;
}

std::string hex32(uint32_t v) {
    char s[16];
    std::snprintf(s, sizeof s, "%08x", v);
    return s;
}

// One header entry, checked: its dtype, shape and byte range within the data section.
struct Span {
    std::string key;
    torch::ScalarType type = torch::kUInt8;
    std::vector<int64_t> shape;
    uint64_t begin = 0, end = 0;
};

class Parser {
  public:
    Parser(const std::string& bytes, const std::string& name) : bytes_(bytes), name_(name) {}

    [[noreturn]] void corrupt(const std::string& why) const {
        throw std::runtime_error("corrupt or truncated checkpoint " + name_ + ": " + why);
    }

    TensorArchive parse() {
        const uint64_t size = bytes_.size();
        // 8 bytes of length, "{}" at least, 4 of checksum.
        if (size < 14) corrupt("too short (" + std::to_string(size) + " bytes)");
        const uint32_t stored = get_u32(bytes_, size - 4);
        const uint32_t computed = crc32_of(bytes_.data(), size - 4);
        if (stored != computed) {
            corrupt("checksum mismatch (CRC-32 of its first " + std::to_string(size - 4) +
                    " bytes is " + hex32(computed) + ", the file records " + hex32(stored) +
                    "): the file is damaged");
        }
        const uint64_t header_size = get_u64(bytes_, 0);
        if (header_size < 2 || header_size > size - 12) {
            corrupt("header length " + std::to_string(header_size) + " does not fit a file of " +
                    std::to_string(size) + " bytes");
        }
        data_at_ = 8 + header_size;
        data_size_ = size - data_at_;
        Json header;
        try {
            header = Json::parse(bytes_.begin() + 8, bytes_.begin() + data_at_);
        } catch (const Json::exception& e) {
            corrupt("header is not valid JSON (" + printable(e.what()) + ")");
        }
        if (!header.is_object()) corrupt("header is not a JSON object");
        TensorArchive out;
        read_metadata(header, out);
        std::vector<Span> spans;
        for (const auto& [key, entry] : header.items()) {
            if (key != kMetadataKey) spans.push_back(span_of(key, entry));
        }
        check_layout(spans);
        for (const Span& s : spans) {
            if (s.key == kChecksumKey) continue;
            torch::Tensor t = torch::empty(s.shape, torch::TensorOptions().dtype(s.type));
            if (s.end > s.begin) {
                std::memcpy(t.data_ptr(), bytes_.data() + data_at_ + s.begin, s.end - s.begin);
            }
            out.write(s.key, t);
        }
        return out;
    }

  private:
    void read_metadata(const Json& header, TensorArchive& out) const {
        const auto it = header.find(kMetadataKey);
        if (it == header.end() || !it->is_object()) corrupt("header has no __metadata__ object");
        bool format = false, version = false;
        for (const auto& [key, value] : it->items()) {
            if (!value.is_string()) corrupt("metadata '" + printable(key) + "' is not a string");
            const std::string& text = value.get_ref<const std::string&>();
            if (key == "format") {
                if (text != kFormat) corrupt("format '" + printable(text) + "', not " + kFormat);
                format = true;
            } else if (key == "format_version") {
                if (text != kFormatVersion) {
                    corrupt("format version '" + printable(text) + "'; this acerac reads " +
                            kFormatVersion);
                }
                version = true;
            } else if (reserved(key)) {
                corrupt("metadata with the reserved name '" + printable(key) + "'");
            } else {
                out.write(key, text);
            }
        }
        if (!format || !version) corrupt("metadata lacks format or format_version");
    }

    uint64_t unsigned_of(const Json& value, const std::string& what) const {
        if (!value.is_number_unsigned()) corrupt(what + " is not a non-negative integer");
        return value.get<uint64_t>();
    }

    Span span_of(const std::string& key, const Json& entry) const {
        const std::string where = "record '" + printable(key) + "'";
        if (key != kChecksumKey && reserved(key)) {
            corrupt("a record with the reserved name '" + printable(key) + "'");
        }
        if (!entry.is_object() || entry.size() != 3 || !entry.contains("dtype") ||
            !entry.contains("shape") || !entry.contains("data_offsets")) {
            corrupt(where + " is not {dtype, shape, data_offsets}");
        }
        Span s;
        s.key = key;
        const Json& dtype = entry["dtype"];
        if (!dtype.is_string()) corrupt(where + " has a dtype that is not a string");
        const std::string& type = dtype.get_ref<const std::string&>();
        const bool checksum = key == kChecksumKey;
        const auto known = std::find_if(std::begin(kDtypes), std::end(kDtypes),
                                        [&](const DtypeName& d) { return type == d.name; });
        size_t item = 4;  // U32, the checksum's
        if (checksum) {
            if (type != "U32") corrupt("the crc32 record has dtype " + printable(type));
        } else if (known == std::end(kDtypes)) {
            corrupt(where + " has the unknown dtype '" + printable(type) + "'");
        } else {
            s.type = known->type;
            item = c10::elementSize(s.type);
        }
        const Json& shape = entry["shape"];
        if (!shape.is_array() || shape.size() > kMaxRank) {
            corrupt(where + " has a shape that is not a list of at most 16 sizes");
        }
        uint64_t numel = 1;
        for (const Json& d : shape) {
            const uint64_t n = unsigned_of(d, where + "'s shape");
            if (n > data_size_ || __builtin_mul_overflow(numel, n, &numel) || numel > data_size_) {
                corrupt(where + " has a shape larger than the file");
            }
            s.shape.push_back(static_cast<int64_t>(n));
        }
        const Json& offsets = entry["data_offsets"];
        if (!offsets.is_array() || offsets.size() != 2) {
            corrupt(where + " has data_offsets that are not [begin, end]");
        }
        s.begin = unsigned_of(offsets[0], where + "'s data_offsets");
        s.end = unsigned_of(offsets[1], where + "'s data_offsets");
        if (s.begin > s.end || s.end > data_size_) {
            corrupt(where + " lies outside the data (" + std::to_string(s.begin) + " to " +
                    std::to_string(s.end) + " of " + std::to_string(data_size_) + " bytes)");
        }
        if (numel * item != s.end - s.begin) {  // numel <= data_size_: no overflow
            corrupt(where + " holds " + std::to_string(s.end - s.begin) + " bytes, its shape " +
                    std::to_string(numel * item));
        }
        if (checksum && (s.shape != std::vector<int64_t>{1} || s.end != data_size_)) {
            corrupt("the crc32 record is not the last 4 bytes");
        }
        return s;
    }

    // The records tile the data section exactly, in order: no gap, no overlap, nothing after.
    void check_layout(std::vector<Span>& spans) const {
        std::sort(spans.begin(), spans.end(), [](const Span& a, const Span& b) {
            return std::tie(a.begin, a.end) < std::tie(b.begin, b.end);
        });
        uint64_t at = 0;
        bool checksum = false;
        for (const Span& s : spans) {
            if (s.begin != at) {
                corrupt("record '" + printable(s.key) + "' starts at byte " +
                        std::to_string(s.begin) + " of the data, not " + std::to_string(at));
            }
            at = s.end;
            checksum = checksum || s.key == kChecksumKey;
        }
        if (!checksum) corrupt("no crc32 record");
        if (at != data_size_) corrupt("bytes after the last record");
    }

    const std::string& bytes_;
    const std::string& name_;
    uint64_t data_at_ = 0, data_size_ = 0;
};

}  // namespace

uint32_t crc32_of(const void* data, size_t size, uint32_t crc) {
    const auto* p = static_cast<const Bytef*>(data);
    while (size > 0) {  // zlib takes uInt lengths
        const uInt n = static_cast<uInt>(std::min<size_t>(size, 1u << 30));
        crc = static_cast<uint32_t>(::crc32(crc, p, n));
        p += n;
        size -= n;
    }
    return crc;
}

void TensorArchive::write(const std::string& key, const torch::Tensor& value) {
    check_key(key);
    if (!value.defined()) throw std::logic_error("checkpoint: undefined tensor for " + key);
    (void)dtype_name(value.scalar_type());
    tensors_[key] = value.detach().to(torch::kCPU).contiguous();
}

void TensorArchive::write(const std::string& key, const std::string& text) {
    check_key(key);
    strings_[key] = text;
}

void TensorArchive::write(const std::string& key, const TensorArchive& sub) {
    for (const auto& [k, t] : sub.tensors_) write(key + "/" + k, t);
    for (const auto& [k, s] : sub.strings_) write(key + "/" + k, s);
}

void TensorArchive::read(const std::string& key, torch::Tensor& value) const {
    if (!try_read(key, value)) throw std::runtime_error("no record " + printable(key));
}

void TensorArchive::read(const std::string& key, std::string& text) const {
    const auto it = strings_.find(key);
    if (it == strings_.end()) throw std::runtime_error("no text record " + printable(key));
    text = it->second;
}

void TensorArchive::read(const std::string& key, TensorArchive& sub) const {
    const std::string prefix = key + "/";
    sub = TensorArchive();
    for (auto it = tensors_.lower_bound(prefix);
         it != tensors_.end() && it->first.compare(0, prefix.size(), prefix) == 0; ++it) {
        sub.tensors_[it->first.substr(prefix.size())] = it->second;
    }
    for (auto it = strings_.lower_bound(prefix);
         it != strings_.end() && it->first.compare(0, prefix.size(), prefix) == 0; ++it) {
        sub.strings_[it->first.substr(prefix.size())] = it->second;
    }
    if (sub.empty()) throw std::runtime_error("no records under " + printable(key));
}

bool TensorArchive::try_read(const std::string& key, torch::Tensor& value) const {
    const auto it = tensors_.find(key);
    if (it == tensors_.end()) return false;
    value = it->second;
    return true;
}

std::vector<std::string> TensorArchive::keys() const {
    std::vector<std::string> out;
    for (const auto& entry : tensors_) out.push_back(entry.first);
    return out;
}

void TensorArchive::save_to(const std::function<void(const void*, size_t)>& sink) const {
    Json header = Json::object();
    Json metadata = {{"format", kFormat}, {"format_version", kFormatVersion}};
    for (const auto& [key, text] : strings_) metadata[key] = text;
    header[kMetadataKey] = metadata;
    uint64_t at = 0;
    for (const auto& [key, t] : tensors_) {
        const uint64_t n = t.numel() * t.element_size();
        header[key] = {{"dtype", dtype_name(t.scalar_type())},
                       {"shape", t.sizes().vec()},
                       {"data_offsets", {at, at + n}}};
        at += n;
    }
    header[kChecksumKey] = {{"dtype", "U32"}, {"shape", {1}}, {"data_offsets", {at, at + 4}}};
    std::string text = header.dump(-1, ' ', false, Json::error_handler_t::strict);
    text.append((8 - text.size() % 8) % 8, ' ');  // tensors 8-byte aligned in the file
    uint32_t crc = 0;
    auto emit = [&](const void* data, size_t size) {
        crc = crc32_of(data, size, crc);
        sink(data, size);
    };
    const std::string length = le_bytes(text.size(), 8);
    emit(length.data(), length.size());
    emit(text.data(), text.size());
    for (const auto& entry : tensors_) {
        const torch::Tensor& t = entry.second;
        if (t.numel() > 0) emit(t.data_ptr(), t.numel() * t.element_size());
    }
    const std::string tail = le_bytes(crc, 4);
    sink(tail.data(), tail.size());
}

std::string TensorArchive::to_bytes() const {
    std::string out;
    save_to(
        [&](const void* data, size_t size) { out.append(static_cast<const char*>(data), size); });
    return out;
}

TensorArchive TensorArchive::from_bytes(const std::string& bytes, const std::string& name) {
    return Parser(bytes, name).parse();
}

}  // namespace acerac
