// The generator's single error type: a message naming file, element and problem.
#pragma once

#include <stdexcept>
#include <string>

namespace codegen {

class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace codegen
