#include "trackgrasp/core/error.hpp"

namespace trackgrasp::core {
namespace {
std::string compose(const std::string& source, const std::string& field,
                    const std::string& expected) {
  std::string msg = source;
  if (!field.empty()) msg += (msg.empty() ? "" : ": ") + field;
  if (!expected.empty()) msg += (msg.empty() ? "" : ": ") + expected;
  return msg;
}
}  // namespace

Error::Error(std::string source, std::string field, std::string what_expected)
    : std::runtime_error(compose(source, field, what_expected)),
      source_(std::move(source)),
      field_(std::move(field)),
      expected_(std::move(what_expected)) {}

}  // namespace trackgrasp::core
