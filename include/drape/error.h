// Errors that reach the user. Every message says where (file:line:column or the --set override)
// and what; the CLI maps the kind to its exit status.
#pragma once

#include <stdexcept>
#include <string>

namespace drape {

enum class ErrorKind {
  kInput,   // a scene, an override or a mesh is wrong: exit 2
  kIo,      // a file could not be read or written: exit 3
  kBlowUp,  // the simulation diverged (NaN or runaway energy): exit 4
};

class Error : public std::runtime_error {
 public:
  Error(ErrorKind kind, const std::string& message) : std::runtime_error(message), kind_(kind) {}
  ErrorKind kind() const { return kind_; }

 private:
  ErrorKind kind_;
};

}  // namespace drape
