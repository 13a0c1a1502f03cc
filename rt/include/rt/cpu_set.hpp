// The CPUs this process may run on (sched_getaffinity) and the choice of a second one for a helper
// thread that must not share the controller's CPU (the node worker of --threads 2).
#pragma once

#include <string>
#include <vector>

namespace rt {

// The CPUs the calling thread is allowed on, ascending (sched_getaffinity); empty if the call failed
// (error set).
std::vector<int> allowed_cpus(std::string& error);

// A CPU for a second thread, never the controller's: `requested` (>= 0) if it is allowed and is not
// `controller_cpu`, else -1 with the reason in `why`; `requested` = -1: the highest allowed CPU other
// than controller_cpu (controller_cpu = -1: the controller is not pinned, so two allowed CPUs are needed),
// or -1 with the reason when there is none.
int second_cpu(const std::vector<int>& allowed, int controller_cpu, int requested, std::string& why);

}  // namespace rt
