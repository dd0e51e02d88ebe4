// The commands' shared pieces: the callback that runs a command, the exit status of an error
// and the --set overrides.
#include "command.h"

#include <fmt/format.h>
#include <cmath>
#include <stdexcept>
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

CLI::Validator at_least(long long least) {
  return CLI::Validator(
      [least](std::string& text) -> std::string {
        long long value = 0;
        std::size_t used = 0;
        try {
          value = std::stoll(text, &used);
        } catch (const std::exception&) {
          used = 0;
        }
        if (used == 0 || used != text.size())
          return fmt::format("'{}' is not a whole number", text);
        if (value < least) return fmt::format("must be at least {}, not {}", least, text);
        return "";
      },
      "");
}

CLI::Validator finite_range(double least, double most) {
  return CLI::Validator(
      [least, most](std::string& text) -> std::string {
        double value = 0.0;
        std::size_t used = 0;
        try {
          value = std::stod(text, &used);
        } catch (const std::exception&) {
          used = 0;
        }
        if (used == 0 || used != text.size()) return fmt::format("'{}' is not a number", text);
        if (!(std::isfinite(value) && value >= least && value <= most))
          return fmt::format("must be a number from {} to {}, not {}", least, most, text);
        return "";
      },
      "");
}

CLI::Validator folder_name() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        return text.empty() ? "the folder's name is empty" : "";
      },
      "");
}

std::vector<Override> parse_overrides(const std::vector<std::string>& sets) {
  std::vector<Override> out;
  for (const std::string& s : sets) out.push_back(parse_override(s));
  return out;
}

}  // namespace drape::cli
