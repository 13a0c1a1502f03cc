// getrusage wrappers (see rusage.hpp).
#include "rt/rusage.hpp"

#include <sys/resource.h>

namespace rt {

RusageCounters read_rusage(RusageScope scope) noexcept {
  rusage u{};
  RusageCounters c;
  if (::getrusage(scope == RusageScope::Thread ? RUSAGE_THREAD : RUSAGE_SELF, &u) != 0) return c;
  c.minor_faults = u.ru_minflt;
  c.major_faults = u.ru_majflt;
  c.voluntary_switches = u.ru_nvcsw;
  c.involuntary_switches = u.ru_nivcsw;
  return c;
}

RusageCounters operator-(const RusageCounters& a, const RusageCounters& b) noexcept {
  return {a.minor_faults - b.minor_faults, a.major_faults - b.major_faults,
          a.voluntary_switches - b.voluntary_switches, a.involuntary_switches - b.involuntary_switches};
}

}  // namespace rt
