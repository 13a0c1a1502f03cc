// LogWriter<T>: the non-real-time half of the logging path. A background thread drains an
// SpscRing<T> filled by the loop and writes one CSV line per record to a file: the header line
// first, then format(record, line) for each record (append the fields, no newline). It sleeps
// briefly (idle_sleep) when the ring is empty, and stop() drains what is left, flushes and closes.
//
//   rt::SpscRing<Rec> ring(1 << 14);
//   rt::LogWriter<Rec> log(ring, "run.csv", "cycle,latency_ns", [](const Rec& r, std::string& l) {...});
//   if (!log.start(err)) ...;          // before the loop (allocates, creates the thread)
//   ... loop: ring.push(rec);           // RT side: never prints, locks or allocates
//   log.stop();                         // after the loop
//
// The writer thread drops to SCHED_OTHER and pins itself to options.cpu, or allows every CPU when
// cpu = -1: it may have inherited SCHED_FIFO and the loop's CPU from the thread that created it. Records dropped on
// a full ring are counted by the ring (ring.drops()), never blocked on.
#pragma once

#include <pthread.h>
#include <sched.h>

#include <atomic>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <functional>
#include <string>
#include <thread>
#include <utility>

#include "rt/spsc_ring.hpp"

namespace rt {

struct LogWriterOptions {
  std::chrono::microseconds idle_sleep{1000};  // sleep when the ring is empty
  int cpu = -1;                                // pin the writer thread here (-1: any CPU)
};

template <class T>
class LogWriter {
 public:
  using Formatter = std::function<void(const T&, std::string&)>;

  LogWriter(SpscRing<T>& ring, std::string path, std::string header, Formatter format, LogWriterOptions options = {})
      : ring_(ring), path_(std::move(path)), header_(std::move(header)), format_(std::move(format)), options_(options) {}
  LogWriter(const LogWriter&) = delete;
  LogWriter& operator=(const LogWriter&) = delete;
  ~LogWriter() { stop(); }

  // Opens the file, writes the header and starts the thread. False with a message on failure.
  bool start(std::string& error) {
    if (thread_.joinable()) {
      error = "log writer already started";
      return false;
    }
    file_ = std::fopen(path_.c_str(), "w");
    if (file_ == nullptr) {
      error = "cannot open " + path_ + " for writing";
      return false;
    }
    if (!header_.empty()) {
      std::fputs(header_.c_str(), file_);
      std::fputc('\n', file_);
    }
    running_.store(true, std::memory_order_release);
    thread_ = std::thread([this] { run(); });
    return true;
  }

  // Drains the ring, flushes and closes the file, joins the thread. Idempotent.
  void stop() {
    if (!thread_.joinable()) return;
    running_.store(false, std::memory_order_release);
    thread_.join();
    std::fclose(file_);
    file_ = nullptr;
  }

  std::uint64_t written() const noexcept { return written_.load(std::memory_order_relaxed); }
  bool write_failed() const noexcept { return write_failed_.load(std::memory_order_relaxed); }

 private:
  void run() {
    sched_param sp{};
    ::pthread_setschedparam(::pthread_self(), SCHED_OTHER, &sp);
    cpu_set_t set;
    CPU_ZERO(&set);
    if (options_.cpu >= 0) {
      CPU_SET(options_.cpu, &set);
    } else {
      for (unsigned c = 0; c < std::thread::hardware_concurrency() && c < CPU_SETSIZE; ++c) CPU_SET(c, &set);
    }
    ::pthread_setaffinity_np(::pthread_self(), sizeof set, &set);
    std::string line;
    T rec;
    for (;;) {
      const bool stopping = !running_.load(std::memory_order_acquire);
      bool any = false;
      while (ring_.pop(rec)) {
        any = true;
        line.clear();
        format_(rec, line);
        line.push_back('\n');
        if (std::fwrite(line.data(), 1, line.size(), file_) != line.size()) write_failed_.store(true);
        written_.fetch_add(1, std::memory_order_relaxed);
      }
      if (stopping) break;  // the ring was drained after the stop request was seen
      if (!any) std::this_thread::sleep_for(options_.idle_sleep);
    }
    if (std::fflush(file_) != 0) write_failed_.store(true);
  }

  SpscRing<T>& ring_;
  std::string path_;
  std::string header_;
  Formatter format_;
  LogWriterOptions options_;
  std::FILE* file_ = nullptr;
  std::thread thread_;
  std::atomic<bool> running_{false};
  std::atomic<std::uint64_t> written_{0};
  std::atomic<bool> write_failed_{false};
};

}  // namespace rt
