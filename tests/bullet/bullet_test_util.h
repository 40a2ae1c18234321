// Helpers shared by the Bullet env tests: the PyBullet recordings in tests/bullet/data.
#pragma once

#include <fstream>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "envs/bullet/locomotion_env.h"

namespace bullet_test {

// A CSV file with a header row; empty cells read as NaN.
struct Csv {
    std::vector<std::string> header;
    std::vector<std::vector<std::string>> rows;

    int column(const std::string& name) const {
        for (size_t i = 0; i < header.size(); ++i) {
            if (header[i] == name) return static_cast<int>(i);
        }
        throw std::runtime_error("no column " + name);
    }
    double value(size_t row, const std::string& name) const { return value(row, column(name)); }
    double value(size_t row, int col) const {
        const std::string& s = rows.at(row).at(col);
        return s.empty() ? std::numeric_limits<double>::quiet_NaN() : std::stod(s);
    }
    // Values of the columns prefix0, prefix1, ... (or the columns starting with `prefix`).
    std::vector<double> prefixed(size_t row, const std::string& prefix) const {
        std::vector<double> out;
        for (size_t i = 0; i < header.size(); ++i) {
            if (header[i].rfind(prefix, 0) == 0) out.push_back(value(row, static_cast<int>(i)));
        }
        return out;
    }
};

inline std::vector<std::string> split(const std::string& line) {
    std::vector<std::string> out;
    std::stringstream s(line);
    std::string cell;
    while (std::getline(s, cell, ',')) out.push_back(cell);
    if (!line.empty() && line.back() == ',') out.push_back("");
    return out;
}

inline Csv read_csv(const std::string& env, const std::string& file) {
    const std::string path = std::string(ACERAC_TEST_DATA_DIR) + "/" + env + "/" + file;
    std::ifstream in(path);
    if (!in) throw std::runtime_error("cannot open " + path);
    Csv csv;
    std::string line;
    std::getline(in, line);
    if (!line.empty() && line.back() == '\r') line.pop_back();
    csv.header = split(line);
    while (std::getline(in, line)) {
        if (!line.empty() && line.back() == '\r') line.pop_back();
        if (!line.empty()) csv.rows.push_back(split(line));
    }
    return csv;
}

inline std::unique_ptr<acerac::envs::bullet::LocomotionEnv> make_env(const std::string& name,
                                                                     int time_scale = 1) {
    acerac::EnvOptions options;
    options.time_scale = time_scale;
    return std::make_unique<acerac::envs::bullet::LocomotionEnv>(
        acerac::envs::bullet::locomotion_config(name), options);
}

// Recorded initial joint positions (ordered joints) for a seed.
inline std::vector<double> recorded_qpos(const std::string& env, int seed) {
    Csv csv = read_csv(env, "initial_joint_positions_seeds0-19.csv");
    for (size_t r = 0; r < csv.rows.size(); ++r) {
        if (static_cast<int>(csv.value(r, "seed")) == seed) return csv.prefixed(r, "q_");
    }
    throw std::runtime_error("no recorded seed");
}

}  // namespace bullet_test
