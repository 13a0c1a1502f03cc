// nlohmann-json conversion of the set-up report, kept out of setup.hpp so the real-time headers
// do not pull in nlohmann/json.hpp. Include this only where the report is written out.
#pragma once

#include <nlohmann/json.hpp>

#include "rt/code_pages.hpp"
#include "rt/isa.hpp"
#include "rt/setup.hpp"

namespace rt {

// {"path": "avx512" | "avx2" | ..., "selection": "auto" | "forced" | "single"}: which ISA path ran.
inline void to_json(nlohmann::json& j, const IsaInfo& i) {
  j = nlohmann::json{{"path", i.path}, {"selection", i.selection}};
}

// {"state": "anonymous" | "file (...)", "bytes", "mappings", "detail"}: where the executable's pages run from.
inline void to_json(nlohmann::json& j, const CodePagesAtStart& c) {
  j = nlohmann::json{{"state", c.state()}, {"bytes", c.bytes}, {"mappings", c.mappings}, {"detail", c.detail}};
}

inline void to_json(nlohmann::json& j, const RtStep& s) {
  j = nlohmann::json{{"name", s.name},
                     {"requested", s.requested},
                     {"achieved", s.achieved},
                     {"skipped", s.skipped},
                     {"detail", s.detail}};
}

inline void to_json(nlohmann::json& j, const RtSetupReport& r) {
  j = nlohmann::json{{"mode", mode_name(r.mode)}, {"ok", r.ok}, {"error", r.error}, {"steps", r.steps}};
}

}  // namespace rt
