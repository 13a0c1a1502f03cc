#include "rt/cpu_set.hpp"

#include <sched.h>

#include <algorithm>
#include <cerrno>
#include <cstring>

namespace rt {

namespace {

std::string list(const std::vector<int>& cpus) {
  std::string s;
  for (int c : cpus) {
    if (!s.empty()) s += ',';
    s += std::to_string(c);
  }
  return s.empty() ? "none" : s;
}

}  // namespace

std::vector<int> allowed_cpus(std::string& error) {
  cpu_set_t set;
  CPU_ZERO(&set);
  if (::sched_getaffinity(0, sizeof(set), &set) != 0) {
    error = std::string("sched_getaffinity: ") + std::strerror(errno);
    return {};
  }
  std::vector<int> cpus;
  for (int c = 0; c < CPU_SETSIZE; ++c)
    if (CPU_ISSET(c, &set)) cpus.push_back(c);
  return cpus;
}

int second_cpu(const std::vector<int>& allowed, int controller_cpu, int requested, std::string& why) {
  const bool allowed_requested = std::find(allowed.begin(), allowed.end(), requested) != allowed.end();
  if (requested >= 0) {
    if (requested == controller_cpu) {
      why = "cpu " + std::to_string(requested) + " is the controller's (--cpu)";
      return -1;
    }
    if (!allowed_requested) {
      why = "cpu " + std::to_string(requested) + " is not allowed (allowed: " + list(allowed) + ")";
      return -1;
    }
    return requested;
  }
  if (controller_cpu >= 0 || allowed.size() >= 2)
    for (auto it = allowed.rbegin(); it != allowed.rend(); ++it)
      if (*it != controller_cpu) return *it;
  why = "no allowed CPU other than the controller's (allowed: " + list(allowed) +
        (controller_cpu >= 0 ? "; controller on cpu " + std::to_string(controller_cpu) : "; controller not pinned") + ")";
  return -1;
}

}  // namespace rt
