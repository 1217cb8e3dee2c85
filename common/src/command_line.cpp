#include "mapless/common/command_line.hpp"

#include <cerrno>
#include <cstdlib>
#include <iostream>

namespace mapless {
namespace {

std::optional<int> report(CLI::App& app, const CLI::ParseError& e) {
  // CallForHelp and CallForAllHelp carry exit code 0: the help is the output asked for.
  if (e.get_exit_code() == 0) {
    std::cout << app.help();
    return 0;
  }
  std::cerr << app.get_name() << ": " << e.what() << "\n"
            << "run '" << app.get_name() << " --help' for its options\n";
  return 2;
}

}  // namespace

std::optional<int> parse_command_line(CLI::App& app, const std::vector<std::string>& args) {
  // CLI11 takes the words last first.
  std::vector<std::string> reversed(args.rbegin(), args.rend());
  try {
    app.parse(reversed);
  } catch (const CLI::ParseError& e) {
    return report(app, e);
  }
  return std::nullopt;
}

std::optional<int> parse_command_line(CLI::App& app, int argc, const char* const* argv) {
  return parse_command_line(app, std::vector<std::string>(argv + (argc > 0 ? 1 : 0), argv + argc));
}

CLI::Validator integer_in(std::int64_t lo, std::int64_t hi) {
  const std::string range = "[" + std::to_string(lo) + ", " + std::to_string(hi) + "]";
  return CLI::Validator(
      [lo, hi, range](std::string& v) -> std::string {
        char* end = nullptr;
        errno = 0;
        const long long n = std::strtoll(v.c_str(), &end, 10);
        if (v.empty() || *end != '\0' || errno == ERANGE || n < lo || n > hi) {
          return "'" + v + "': expected an integer in " + range;
        }
        return {};
      },
      "in " + range);
}

CLI::Validator unsigned_integer() {
  return CLI::Validator(
      [](std::string& v) -> std::string {
        char* end = nullptr;
        errno = 0;
        static_cast<void>(std::strtoull(v.c_str(), &end, 10));  // only errno and end are wanted
        if (v.empty() || v[0] == '-' || v[0] == '+' || *end != '\0' || errno == ERANGE) {
          return "'" + v + "': expected an unsigned 64-bit integer";
        }
        return {};
      },
      "");
}

std::optional<std::pair<int, std::string>> parse_robot_path(const std::string& v) {
  const auto eq = v.find('=');
  if (eq == std::string::npos || eq == 0 || eq + 1 == v.size()) return std::nullopt;
  // The index text must outlive `end`, which points into it.
  const std::string index = v.substr(0, eq);
  if (index.find_first_not_of("0123456789") != std::string::npos) return std::nullopt;
  char* end = nullptr;
  const long robot = std::strtol(index.c_str(), &end, 10);
  if (*end != '\0' || robot < 0 || robot > 1023) return std::nullopt;
  return std::make_pair(static_cast<int>(robot), v.substr(eq + 1));
}

CLI::Option* add_robot_paths(CLI::App& app, const std::string& flag, std::map<int, std::string>& out,
                             const std::string& description) {
  CLI::Validator robot_path(
      [](std::string& v) -> std::string {
        return parse_robot_path(v) ? std::string() : "'" + v + "': expected ROBOT=CHECKPOINT with ROBOT a robot index";
      },
      "");
  return app.add_option(flag, description)
      ->type_name("ROBOT=CHECKPOINT")
      ->take_all()
      ->check(robot_path)
      ->each([&out](const std::string& v) {
        if (auto p = parse_robot_path(v)) out[p->first] = p->second;
      });
}

}  // namespace mapless
