#include "persona/core/error.h"

namespace persona {

std::string formatError(const std::string& message, const std::string& file, long line,
                        const std::string& field) {
  std::string out;
  if (!file.empty()) {
    out += file;
    if (line > 0) out += ":" + std::to_string(line);
    out += ": ";
  }
  if (!field.empty()) out += field + ": ";
  out += message;
  return out;
}

Error::Error(const std::string& message, std::string file, long line, std::string field)
    : std::runtime_error(formatError(message, file, line, field)),
      message_(message),
      file_(std::move(file)),
      line_(line),
      field_(std::move(field)) {}

}  // namespace persona
