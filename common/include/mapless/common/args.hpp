#pragma once
// A small command-line parser for the mapless tools: --name value options, errors that name the option.

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "mapless/common/status.hpp"

namespace mapless {

/// Takes every `flag ROBOT=PATH` pair out of `argv` (the flag may repeat), leaving the rest in
/// `rest`. Errors name the flag and the malformed value.
Result<std::map<int, std::string>> take_robot_paths(const std::vector<std::string>& argv, const std::string& flag,
                                                    std::vector<std::string>& rest);

/// Options given as --name value (or --flag); positional words are refused.
class Args {
 public:
  /// `options` maps each allowed option to whether it takes a value.
  static Result<Args> parse(const std::vector<std::string>& argv, const std::map<std::string, bool>& options);

  bool has(const std::string& name) const { return values_.count(name) > 0; }
  std::optional<std::string> get(const std::string& name) const;
  /// The option as an integer in [lo, hi], `fallback` if absent.
  Result<std::int64_t> get_int(const std::string& name, std::int64_t fallback, std::int64_t lo, std::int64_t hi) const;
  Result<std::uint64_t> get_u64(const std::string& name, std::uint64_t fallback) const;

 private:
  std::map<std::string, std::string> values_;
};

}  // namespace mapless
