#include "shell/isa_choice.hpp"

#include <cstdio>
#include <cstring>

#include "shell/exit_code.hpp"

namespace shell {

namespace {

int first_missing(const IsaFeature* features, int count) noexcept {
  for (int i = 0; i < count; ++i)
    if (!features[i].present) return i;
  return -1;
}

}  // namespace

IsaChoice choose_isa_path(const char* wanted, const IsaFeature* features, const IsaPathSpec* paths,
                          int path_count) noexcept {
  IsaChoice c;
  if (path_count <= 0) {
    c.exit_code = code(ExitCode::Failed);
    std::snprintf(c.message, sizeof c.message, "this program carries no ISA path");
    return c;
  }
  if (wanted == nullptr || std::strcmp(wanted, "auto") == 0) {
    for (int i = 0; i < path_count; ++i)
      if (first_missing(features, paths[i].feature_count) < 0) return {i, 0, {}};
    const IsaPathSpec& last = paths[path_count - 1];
    c.exit_code = code(ExitCode::Failed);
    std::snprintf(c.message, sizeof c.message, "this CPU lacks %s: every path of this program needs at least %s (the %s path)",
                  features[first_missing(features, last.feature_count)].name, last.march, last.name);
    return c;
  }
  c.exit_code = code(ExitCode::BadUsage);
  for (int i = 0; i < path_count; ++i) {
    if (std::strcmp(wanted, paths[i].name) != 0) continue;
    const int m = first_missing(features, paths[i].feature_count);
    if (m < 0) return {i, 0, {}};
    std::snprintf(c.message, sizeof c.message, "--isa %s: this CPU lacks %s (the %s path is built -march=%s)", wanted,
                  features[m].name, paths[i].name, paths[i].march);
    return c;
  }
  std::snprintf(c.message, sizeof c.message, "--isa '%s' is not a path of this program (auto", wanted);
  for (int i = 0; i < path_count; ++i) {
    const std::size_t used = std::strlen(c.message);
    std::snprintf(c.message + used, sizeof c.message - used, ", %s", paths[i].name);
  }
  const std::size_t used = std::strlen(c.message);
  std::snprintf(c.message + used, sizeof c.message - used, ")");
  return c;
}

}  // namespace shell
