#include "shell/report_file.hpp"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <iostream>
#include <nlohmann/json.hpp>

namespace shell {

bool write_text_file(const std::string& path, const std::string& text, std::string& error) {
  if (path == "-") {
    std::cout << text << std::flush;
    if (std::cout) return true;
    error = "cannot write to standard output";
    return false;
  }
  std::FILE* f = std::fopen(path.c_str(), "w");
  if (f == nullptr) {
    error = "cannot write " + path + ": " + std::strerror(errno);
    return false;
  }
  const bool written = std::fwrite(text.data(), 1, text.size(), f) == text.size();
  const int write_errno = errno;
  const bool closed = std::fclose(f) == 0;
  if (written && closed) return true;
  error = "cannot write " + path + ": " + std::strerror(written ? errno : write_errno);
  return false;
}

ExitCode write_report(const char* program, const std::string& path, const nlohmann::json& report) {
  if (path.empty()) return ExitCode::Ok;
  std::string error;
  if (write_text_file(path, report.dump(2) + "\n", error)) return ExitCode::Ok;
  std::cerr << program << ": " << error << "\n";
  return ExitCode::IoError;
}

}  // namespace shell
