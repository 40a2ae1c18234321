// Small string helpers shared by the CLI, config files and CSV writers.
#pragma once

#include <string>
#include <vector>

namespace acerac {

std::string join(const std::vector<std::string>& parts, const std::string& sep);
std::vector<std::string> split(const std::string& text, char sep);
std::string trim(const std::string& text);
// "actor_lr" → "actor-lr"
std::string kebab(const std::string& snake);
// Strict parse of a whole string; throws std::invalid_argument naming `what` and the text.
double parse_double(const std::string& text, const std::string& what);
long long parse_int(const std::string& text, const std::string& what);
// Shortest text that reads back as the same double.
std::string format_double(double value);

// The one choice equal to `given` but for letter case, or "" when none or several are.
std::string case_insensitive_match(const std::string& given,
                                   const std::vector<std::string>& choices);
// The choice closest to `given` (edit distance, ignoring case) when it is close enough to be a
// typo — at most 2 edits and under half the name — else "".
std::string closest_choice(const std::string& given, const std::vector<std::string>& choices);
// " (did you mean X?)" for closest_choice, or "".
std::string did_you_mean(const std::string& given, const std::vector<std::string>& choices);

}  // namespace acerac
