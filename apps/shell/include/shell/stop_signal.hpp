// SIGINT and SIGTERM as a stop request: install_stop_signals() installs the handler (sigaction, with
// SA_RESTART so that no other system call of the program sees EINTR) and returns the flag it sets;
// a program's loop polls it once per cycle and ends the run as "interrupted". Idempotent.
#pragma once

#include <atomic>

namespace shell {

const std::atomic<bool>& install_stop_signals();
bool stop_requested() noexcept;

}  // namespace shell
