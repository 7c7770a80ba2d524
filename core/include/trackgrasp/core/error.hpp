#pragma once
// The project's one exception type for bad input.
//
// Functions that can fail on their input throw `Error`. It carries *where* (a file, a flag or
// a parameter: `source`), *which* field (`field`, may be empty) and what was expected, so a
// command-line tool can print one line that names the culprit:
//     vtest.avi: cannot decode any frame (expected a video OpenCV's VideoCapture reads)
#include <stdexcept>
#include <string>

namespace trackgrasp::core {

class Error : public std::runtime_error {
 public:
  Error(std::string source, std::string field, std::string what_expected);

  const std::string& source() const { return source_; }
  const std::string& field() const { return field_; }
  const std::string& expected() const { return expected_; }

 private:
  std::string source_;
  std::string field_;
  std::string expected_;
};

}  // namespace trackgrasp::core
