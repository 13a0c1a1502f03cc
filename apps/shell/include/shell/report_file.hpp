// The one writer of the programs' outputs (JSON reports, summaries): the whole text or a failure that
// names the file and the reason ("cannot write r.json: No such file or directory"), checked after the
// file is closed (a full disk fails there). "-" is standard output.
#pragma once

#include <nlohmann/json_fwd.hpp>
#include <string>

#include "shell/exit_code.hpp"

namespace shell {

bool write_text_file(const std::string& path, const std::string& text, std::string& error);
// The report, pretty-printed; an empty path writes nothing. IoError after "<program>: <error>" on stderr.
ExitCode write_report(const char* program, const std::string& path, const nlohmann::json& report);

}  // namespace shell
