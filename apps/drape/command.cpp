// The commands' shared pieces: the callback that runs a command, the exit status of an error
// and the --set overrides.
#include "command.h"

#include <utility>

namespace drape::cli {

void run_on_parse(CLI::App& sub, std::function<int()> command) {
  sub.callback([command = std::move(command)] {
    if (const int status = command(); status != 0) throw CLI::RuntimeError(status);
  });
}

constexpr int kExitInput = 2, kExitIo = 3, kExitBlowUp = 4;

int exit_code(ErrorKind kind) {
  switch (kind) {
    case ErrorKind::kInput:
      return kExitInput;
    case ErrorKind::kIo:
      return kExitIo;
    case ErrorKind::kBlowUp:
      return kExitBlowUp;
  }
  return 1;
}

std::vector<Override> parse_overrides(const std::vector<std::string>& sets) {
  std::vector<Override> out;
  for (const std::string& s : sets) out.push_back(parse_override(s));
  return out;
}

}  // namespace drape::cli
