#pragma once
// The project's one exception family. Every error names what is at fault: the file,
// the line (1-based, or -1), and the field, so that a message can be shown on one line.
#include <stdexcept>
#include <string>

namespace persona {

class Error : public std::runtime_error {
 public:
  explicit Error(const std::string& message, std::string file = {}, long line = -1,
                 std::string field = {});

  const std::string& message() const { return message_; }
  const std::string& file() const { return file_; }
  long line() const { return line_; }
  const std::string& field() const { return field_; }

 private:
  std::string message_;
  std::string file_;
  long line_;
  std::string field_;
};

// A file could not be opened, read or written.
class IoError : public Error {
  using Error::Error;
};
// A file was read but its content is not what its format says.
class FormatError : public Error {
  using Error::Error;
};
// A file was written by a newer version of this software.
class VersionError : public FormatError {
  using FormatError::FormatError;
};
// The files were read as their formats say, but the data cannot serve the operation: a
// database with one subject, a frame whose 68 points coincide, a work folder with no scans.
// The `persona` tool exits 3 for it, as for IoError and FormatError.
class DataError : public Error {
  using Error::Error;
};
// A caller passed a value outside what the operation accepts (an option out of range, an
// unknown name). The `persona` tool exits 2 for it: only command-line values reach it there.
// Messages name the option by its member name (PERSONA_CHECK_OPTION), never by a CLI flag,
// since the studio shows them too.
class InvalidArgument : public Error {
  using Error::Error;
};
// The user cancelled a long operation.
class Cancelled : public Error {
 public:
  Cancelled() : Error("cancelled by the user") {}
};

// The one way an options struct's check() tests a member (the colmap CHECK_OPTION idea):
//   PERSONA_CHECK_OPTION(restarts, restarts >= 1, "must be at least 1");
// throws InvalidArgument("must be at least 1") with field "restarts" when the condition fails.
#define PERSONA_CHECK_OPTION(member, condition, requirement)                            \
  do {                                                                                  \
    if (!(condition)) throw ::persona::InvalidArgument((requirement), {}, -1, #member); \
  } while (false)

// "file:line: field: message" with absent parts left out.
std::string formatError(const std::string& message, const std::string& file, long line,
                        const std::string& field);

}  // namespace persona
