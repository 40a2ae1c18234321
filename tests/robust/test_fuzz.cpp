// Seeded mutation fuzzing of every reader: the config reader (with the CLI's option binding), the
// CSV reader, the MJCF robot loader and the checkpoint loader (checksum, header and layout
// checks, the env's and the agent's state loaders), each on fixed inputs so that a commit always
// passes or always fails. Each mutated input must be accepted or
// rejected with an exception the CLI turns into one line and exit code 2 (std::invalid_argument,
// std::runtime_error; c10::Error where the callers wrap it) — never a crash, a hang or another
// exception type. Inputs that once broke a reader are kept in corpus/ and replayed first.
//
// ACERAC_FUZZ_SCALE multiplies the iteration counts (default 1: ~1 min in all on the CI machine);
// ACERAC_FUZZ_SEED (default 0) selects another set of mutations of the same inputs.
#include <BulletCollision/CollisionShapes/btCollisionShape.h>
#include <torch/torch.h>

#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <random>
#include <set>
#include <typeinfo>

#include "acerac/core/base/config_file.h"
#include "acerac/core/base/csv_reader.h"
#include "acerac/core/run/run_config.h"
#include "envs/bullet/mjcf_loader.h"
#include "robust_test_util.h"

namespace fs = std::filesystem;

namespace {

int scaled(int n) {
    const char* s = std::getenv("ACERAC_FUZZ_SCALE");
    const double k = s ? std::atof(s) : 1.0;
    return std::max(1, static_cast<int>(n * (k > 0 ? k : 1.0)));
}

// ACERAC_FUZZ_SEED picks another set of mutations (default 0: the set CI tries).
uint64_t fuzz_seed(uint64_t base) {
    const char* s = std::getenv("ACERAC_FUZZ_SEED");
    return base + 1000003ULL * (s ? std::strtoull(s, nullptr, 10) : 0);
}

// Byte- and token-level mutations; tokens are the characters and words the formats care about.
class Mutator {
  public:
    Mutator(uint64_t seed, std::vector<std::string> tokens)
        : rng_(seed), tokens_(std::move(tokens)) {
        for (const char* t : {"nan",
                              "inf",
                              "-inf",
                              "-1",
                              "0",
                              "-0",
                              "1e308",
                              "1e-320",
                              "1e999",
                              "4294967296",
                              "9223372036854775807",
                              "99999999999999999999",
                              "0x10",
                              "",
                              " ",
                              "\n",
                              "\r\n",
                              "\t",
                              "\"",
                              "'",
                              ",",
                              "#",
                              "=",
                              "[",
                              "]",
                              "<",
                              ">",
                              "/>",
                              "&",
                              "\xff\xfe"}) {
            tokens_.emplace_back(t);
        }
        tokens_.emplace_back(std::string(1, '\0'));
    }

    std::string mutate(std::string s) {
        const int rounds = 1 + static_cast<int>(pick(4));
        for (int r = 0; r < rounds; ++r) s = once(std::move(s));
        return s;
    }

    uint64_t pick(uint64_t n) { return n ? rng_() % n : 0; }

  private:
    std::string once(std::string s) {
        const size_t at = s.empty() ? 0 : pick(s.size());
        switch (pick(9)) {
            case 0:  // flip a bit
                if (!s.empty()) s[at] = static_cast<char>(s[at] ^ (1 << pick(8)));
                break;
            case 1:  // a random byte
                if (!s.empty()) s[at] = static_cast<char>(pick(256));
                break;
            case 2:  // insert a token
                s.insert(at, tokens_[pick(tokens_.size())]);
                break;
            case 3:  // delete a range
                s.erase(at, 1 + pick(16));
                break;
            case 4:  // duplicate a range
                s.insert(at, s.substr(at, 1 + pick(64)));
                break;
            case 5:  // truncate
                s.resize(at);
                break;
            case 6: {  // replace a number with an interesting one
                const size_t b = s.find_first_of("0123456789", at);
                if (b == std::string::npos) break;
                const size_t e = s.find_first_not_of("0123456789.eE+-", b);
                s.replace(b, (e == std::string::npos ? s.size() : e) - b,
                          tokens_[pick(tokens_.size())]);
                break;
            }
            case 7: {  // swap two lines
                const size_t a = s.rfind('\n', at), b = s.find('\n', at + 1);
                if (a == std::string::npos || b == std::string::npos) break;
                const size_t c = s.find('\n', b + 1);
                if (c == std::string::npos) break;
                const std::string first = s.substr(a + 1, b - a), second = s.substr(b + 1, c - b);
                s.replace(a + 1, c - a, second + first);
                break;
            }
            default:  // a line given twice
            {
                const size_t a = s.rfind('\n', at), b = s.find('\n', at);
                if (a == std::string::npos || b == std::string::npos) break;
                s.insert(b + 1, s.substr(a + 1, b - a));
                break;
            }
        }
        return s;
    }

    std::mt19937_64 rng_;
    std::vector<std::string> tokens_;
};

std::vector<std::pair<std::string, std::string>> files_under(const std::string& dir,
                                                             const std::string& ext) {
    std::vector<std::pair<std::string, std::string>> out;
    if (!fs::is_directory(dir)) return out;
    for (const auto& e : fs::recursive_directory_iterator(dir)) {
        if (e.is_regular_file() && e.path().extension() == ext) {
            out.emplace_back(e.path().string(), robust_test::slurp(e.path().string()));
        }
    }
    std::sort(out.begin(), out.end());
    return out;
}

// Regression inputs kept for a reader: corpus/<kind>/*.
std::vector<std::string> corpus(const std::string& kind) {
    std::vector<std::string> out;
    const std::string dir = std::string(ACERAC_CORPUS_DIR) + "/" + kind;
    if (!fs::is_directory(dir)) return out;
    std::vector<std::string> paths;
    for (const auto& e : fs::directory_iterator(dir))
        if (e.is_regular_file()) paths.push_back(e.path().string());
    std::sort(paths.begin(), paths.end());
    for (const auto& p : paths) out.push_back(robust_test::slurp(p));
    return out;
}

// Runs f on the input; an exception of an allowed kind counts as a rejection, any other fails.
struct Tally {
    int accepted = 0, rejected = 0;
    std::set<std::string> reasons;  // first words of the messages, to see what was exercised
    template <typename F>
    void run(const std::string& input, F&& f) {
        // ACERAC_FUZZ_SAVE=FILE keeps the input being tried, to find the one that crashed.
        if (const char* save = std::getenv("ACERAC_FUZZ_SAVE")) robust_test::write(save, input);
        try {
            f(input);
            ++accepted;
        } catch (const std::invalid_argument& e) {
            note(e.what());
        } catch (const std::runtime_error& e) {
            note(e.what());
        } catch (const std::exception& e) {
            FAIL_CHECK("unexpected " << typeid(e).name() << ": " << e.what() << "\ninput ("
                                     << input.size() << " bytes) saved as fuzz_failure.bin");
            robust_test::write("fuzz_failure.bin", input);
        }
    }
    void note(const std::string& what) {
        ++rejected;
        if (what.find('\n') != std::string::npos)
            FAIL_CHECK("a message of several lines: " << what);
        reasons.insert(what.substr(0, 60));
    }
};

}  // namespace

TEST_CASE("fuzz: config reader and option binding", "[robust][fuzz]") {
    const std::string src = ACERAC_SOURCE_DIR;
    std::vector<std::pair<std::string, std::string>> seeds;
    for (const char* dir : {"/acerac/algorithm/configs", "/baselines"}) {
        for (auto& f : files_under(src + dir, ".ini")) seeds.push_back(f);
    }
    REQUIRE(seeds.size() >= 10);
    Mutator m(fuzz_seed(1),
              {"steps", "seed", "hidden", "buffer-size", "time-scale", "[train]", "true"});
    Tally tally;
    auto check = [](const std::string& text) {
        const acerac::ConfigFile file = acerac::parse_config(text, "fuzz.ini");
        // The keys an algorithm's configs hold, applied as `acerac train` applies them.
        acerac::TrainOptions options;
        auto factory = acerac::agent_registry().get("acerac").make_factory();
        acerac::apply_config_files({file}, options, *factory);
        options.validate();
        factory->validate();
    };
    for (const auto& input : corpus("config")) tally.run(input, check);
    const int n = scaled(50000);
    for (int i = 0; i < n; ++i) {
        const auto& seed = seeds[m.pick(seeds.size())].second;
        tally.run(m.mutate(seed), check);
    }
    WARN("config: " << n << " inputs, " << tally.accepted << " accepted, " << tally.rejected
                    << " rejected, " << tally.reasons.size() << " distinct messages");
    CHECK(tally.rejected > n / 4);  // the mutations do reach the checks
}

TEST_CASE("fuzz: CSV reader", "[robust][fuzz]") {
    std::vector<std::string> seeds;
    for (const auto& [path, text] : files_under(ACERAC_SOURCE_DIR "/tests/bullet/data", ".csv")) {
        // The first lines are enough: mutations act near the start otherwise.
        size_t cut = 0;
        for (int line = 0; line < 6 && cut != std::string::npos; ++line)
            cut = text.find('\n', cut + 1);
        seeds.push_back(cut == std::string::npos ? text : text.substr(0, cut + 1));
    }
    seeds.push_back("time_step,eval_return_mean,x\n0,-1.5,nan\n100,2,inf\n");
    REQUIRE(seeds.size() >= 10);
    Mutator m(fuzz_seed(2), {"a_0", "a_1", ",,", "1,2,3"});
    Tally tally;
    auto check = [](const std::string& text) {
        const acerac::CsvData d = acerac::parse_csv(text, "fuzz.csv");
        d.require_numbers(acerac::CsvNumber::kAny);
        for (size_t r = 0; r < d.rows.size(); ++r)
            for (size_t c = 0; c < d.header.size(); ++c) {
                const double v = d.number(r, c, acerac::CsvNumber::kFinite);
                if (!std::isfinite(v)) throw std::logic_error("kFinite gave a non-finite value");
            }
    };
    for (const auto& input : corpus("csv")) tally.run(input, check);
    const int n = scaled(100000);
    for (int i = 0; i < n; ++i) tally.run(m.mutate(seeds[m.pick(seeds.size())]), check);
    WARN("csv: " << n << " inputs, " << tally.accepted << " accepted, " << tally.rejected
                 << " rejected, " << tally.reasons.size() << " distinct messages");
    CHECK(tally.rejected > n / 4);
}

TEST_CASE("fuzz: MJCF robot loader", "[robust][fuzz]") {
    const auto seeds = files_under(acerac::envs::bullet::robot_dir(), ".xml");
    REQUIRE(seeds.size() == 4);
    Mutator m(fuzz_seed(3), {"<body>", "</body>", "<geom/>", "<joint/>", "fromto=\"0 0 0 0 0 0\"",
                             "size=\"0\"", "range=\"5 -5\"", "type=\"slide\"", "type=\"free\"",
                             "<default><geom size=\"-1\"/></default>", "limited=\"maybe\"",
                             "axis=\"0 0 0\"", "pos=\"nan 0 0\""});
    Tally tally;
    auto check = [](const std::string& text) {
        const auto model = acerac::envs::bullet::load_robot_text(text, "fuzz.xml");
        std::vector<std::unique_ptr<btCollisionShape>> owned;
        for (const auto& link : model.links) acerac::envs::bullet::make_link_shape(link, owned);
        acerac::envs::bullet::make_link_shape(model.base, owned);
    };
    for (const auto& input : corpus("mjcf")) tally.run(input, check);
    const int n = scaled(40000);
    for (int i = 0; i < n; ++i) tally.run(m.mutate(seeds[m.pick(seeds.size())].second), check);
    WARN("mjcf: " << n << " inputs, " << tally.accepted << " accepted, " << tally.rejected
                  << " rejected, " << tally.reasons.size() << " distinct messages");
    CHECK(tally.rejected > n / 4);
}

namespace {

// The checkpoint with its JSON header mutated, or with 1-4 bytes changed inside one record (its
// length kept, so the layout stays valid), the header length and the checksum made consistent
// again: the change reaches the parser and the state loaders instead of failing the checksum.
// Half the record changes go to records that are not floats (counters, generator and env states).
std::string mutate_inside(const std::string& file, Mutator& m, bool header) {
    const std::string head = robust_test::header_of(file);
    if (header) return robust_test::with_header(file, m.mutate(head));
    std::vector<std::pair<uint64_t, uint64_t>> all, structure;
    const nlohmann::json records = nlohmann::json::parse(head);
    for (const auto& [key, entry] : records.items()) {
        if (key == "__metadata__" || key == "crc32") continue;
        const auto span = std::make_pair(entry["data_offsets"][0].get<uint64_t>(),
                                         entry["data_offsets"][1].get<uint64_t>());
        if (span.second == span.first) continue;
        all.push_back(span);
        if (entry["dtype"] != "F32" && entry["dtype"] != "F64") structure.push_back(span);
    }
    const auto& from = !structure.empty() && m.pick(2) ? structure : all;
    const auto [begin, end] = from[m.pick(from.size())];
    std::string out = file;
    const size_t data = 8 + head.size();
    for (int k = 0, n = 1 + static_cast<int>(m.pick(4)); k < n; ++k) {
        const size_t at = data + begin + m.pick(end - begin);
        switch (m.pick(3)) {
            case 0:
                out[at] = static_cast<char>(out[at] ^ (1 << m.pick(8)));
                break;
            case 1:
                out[at] = static_cast<char>(m.pick(256));
                break;
            default:
                out[at] = "\x00\x01\x7f\x80\xff"[m.pick(5)];
        }
    }
    return robust_test::resealed(out);
}

}  // namespace

TEST_CASE("fuzz: checkpoint loader (format, checksum, env and agent state)", "[robust][fuzz]") {
    for (const auto& [algo, env_name] : std::vector<std::pair<std::string, std::string>>{
             {"sac", "Hopper"}, {"acerac", "Pendulum"}, {"ppo", "Pendulum"}}) {
        SECTION(algo + " on " + env_name) {
            const std::string seed = robust_test::SmallRun(algo, env_name, 80).checkpoint();
            // Repeatable: the same run writes the same bytes (no clock, no addresses), so one
            // commit and one ACERAC_FUZZ_SEED always try the same inputs.
            REQUIRE(robust_test::SmallRun(algo, env_name, 80).checkpoint() == seed);
            // A second agent and env to load into, as `--resume` does.
            robust_test::SmallRun target(algo, env_name, 0);
            robust_test::TempDir dir;
            const std::string path = dir.path + "/checkpoint.pt";
            Mutator m(fuzz_seed(4), {"\"dtype\"", "\"shape\"", "\"data_offsets\"", "\"F32\"",
                                     "\"F64\"", "\"I64\"", "\"U8\"", "\"BOOL\"", "[]", "{}",
                                     "[0,0]", ":", "\"__metadata__\"", "\"crc32\"", "\\u0000"});
            Tally tally;
            int parsed = 0, loaded = 0;
            auto check = [&](const std::string& bytes) {
                robust_test::write(path, bytes);
                try {
                    target.load(path);
                } catch (const std::runtime_error& e) {
                    std::string what = e.what();
                    if (what.rfind("corrupt or truncated", 0) != 0) ++parsed;
                    for (size_t at; (at = what.find(dir.path)) != std::string::npos;)
                        what.replace(at, dir.path.size(), "D");  // distinct messages, not paths
                    throw std::runtime_error(what);
                }
                ++parsed;
                ++loaded;
            };
            for (const auto& input : corpus("checkpoint")) tally.run(input, check);
            const int n = scaled(algo == "sac" ? 2000 : 1000);
            for (int i = 0; i < n; ++i) {
                std::string input;
                switch (m.pick(4)) {
                    case 0:  // anywhere: the checksum catches it
                        input = m.mutate(seed);
                        break;
                    case 1:  // anywhere, resealed
                        input = robust_test::resealed(m.mutate(seed));
                        break;
                    case 2:  // the JSON header
                        input = mutate_inside(seed, m, true);
                        break;
                    default:  // the tensors' bytes (env states, replay, parameters, counters)
                        input = mutate_inside(seed, m, false);
                }
                tally.run(input, check);
            }
            WARN(algo << " checkpoint: " << n << " inputs, " << parsed
                      << " past the format checks, " << loaded << " loaded entirely, "
                      << tally.rejected << " rejected, " << tally.reasons.size()
                      << " distinct messages");
            CHECK(parsed > n / 4);  // the mutations do reach the state loaders
        }
    }
}
