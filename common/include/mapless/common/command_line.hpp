#pragma once
// Command lines of every mapless program, on CLI11: one way to parse, one error wording, ranges
// checked where options are parsed, and --help on every command.

#include <CLI/CLI.hpp>

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace mapless {

/// Parses `args` (the words after the program or subcommand name) into `app`. Returns nullopt
/// when the program should go on; otherwise the exit code to return: 0 after --help (printed on
/// stdout), 2 after a usage error (printed on stderr as "NAME: what is wrong", then where the
/// options are listed).
std::optional<int> parse_command_line(CLI::App& app, const std::vector<std::string>& args);

/// The same for a main's `argc`/`argv` (argv[0] is the program).
std::optional<int> parse_command_line(CLI::App& app, int argc, const char* const* argv);

/// The highest DDS domain id a `--domain` takes: RTPS maps domain d to UDP ports from
/// 7400 + 250 d, and 232 is the last whose ports stay below 65536.
inline constexpr int kLastDdsDomain = 232;

/// A validator for an integer option in [lo, hi]; its error names the range and the value given.
CLI::Validator integer_in(std::int64_t lo, std::int64_t hi);

/// A validator for an unsigned 64-bit integer (a seed): digits only.
CLI::Validator unsigned_integer();

/// Adds a repeatable option `flag ROBOT=PATH` (ROBOT a robot index in [0, 1023]) whose values
/// are collected in `out`; a malformed value is a usage error that names the flag and the value.
CLI::Option* add_robot_paths(CLI::App& app, const std::string& flag, std::map<int, std::string>& out,
                             const std::string& description);

/// Parses "ROBOT=PATH"; nullopt when malformed.
std::optional<std::pair<int, std::string>> parse_robot_path(const std::string& value);

}  // namespace mapless
