#include "mapless/common/args.hpp"

#include <cerrno>
#include <cstdlib>

namespace mapless {

Result<std::map<int, std::string>> take_robot_paths(const std::vector<std::string>& argv, const std::string& flag,
                                                    std::vector<std::string>& rest) {
  std::map<int, std::string> out;
  rest.clear();
  for (size_t i = 0; i < argv.size(); ++i) {
    if (argv[i] != flag) {
      rest.push_back(argv[i]);
      continue;
    }
    if (i + 1 >= argv.size()) return Status::invalid_argument("option '" + flag + "' needs a value ROBOT=CHECKPOINT");
    const std::string v = argv[++i];
    const auto eq = v.find('=');
    // The index text must outlive `end`, which points into it.
    const std::string index = eq == std::string::npos ? std::string() : v.substr(0, eq);
    char* end = nullptr;
    const long robot = eq == std::string::npos ? -1 : std::strtol(index.c_str(), &end, 10);
    if (eq == std::string::npos || eq == 0 || *end != '\0' || robot < 0 || robot > 1023 || eq + 1 == v.size()) {
      return Status::invalid_argument(flag + " '" + v + "': expected ROBOT=CHECKPOINT with ROBOT a robot index");
    }
    out[static_cast<int>(robot)] = v.substr(eq + 1);
  }
  return out;
}

Result<Args> Args::parse(const std::vector<std::string>& argv, const std::map<std::string, bool>& options) {
  Args args;
  for (size_t i = 0; i < argv.size(); ++i) {
    const std::string& a = argv[i];
    if (a.rfind("--", 0) != 0) return Status::invalid_argument("unexpected argument '" + a + "'");
    const auto it = options.find(a.substr(2));
    if (it == options.end()) return Status::invalid_argument("unknown option '" + a + "'");
    if (it->second) {
      if (i + 1 >= argv.size()) return Status::invalid_argument("option '" + a + "' needs a value");
      args.values_[it->first] = argv[++i];
    } else {
      args.values_[it->first] = "";
    }
  }
  return args;
}

std::optional<std::string> Args::get(const std::string& name) const {
  const auto it = values_.find(name);
  if (it == values_.end()) return std::nullopt;
  return it->second;
}

Result<std::int64_t> Args::get_int(const std::string& name, std::int64_t fallback, std::int64_t lo, std::int64_t hi) const {
  const auto v = get(name);
  if (!v) return fallback;
  char* end = nullptr;
  errno = 0;
  const long long n = std::strtoll(v->c_str(), &end, 10);
  if (v->empty() || *end != '\0' || errno == ERANGE || n < lo || n > hi) {
    return Status::invalid_argument("option '--" + name + "' = '" + *v + "': expected an integer in [" +
                                    std::to_string(lo) + ", " + std::to_string(hi) + "]");
  }
  return static_cast<std::int64_t>(n);
}

Result<std::uint64_t> Args::get_u64(const std::string& name, std::uint64_t fallback) const {
  const auto v = get(name);
  if (!v) return fallback;
  char* end = nullptr;
  errno = 0;
  const unsigned long long n = std::strtoull(v->c_str(), &end, 10);
  if (v->empty() || (*v)[0] == '-' || *end != '\0' || errno == ERANGE) {
    return Status::invalid_argument("option '--" + name + "' = '" + *v + "': expected an unsigned integer");
  }
  return static_cast<std::uint64_t>(n);
}

}  // namespace mapless
