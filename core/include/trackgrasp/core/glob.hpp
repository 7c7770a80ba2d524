#pragma once
// File-name patterns, as a shell expands them (POSIX glob(3): *, ?, [...]).
//
//     for (const auto& f : core::expand_glob("data/left*.jpg")) ...   // sorted by name
//
// The caller decides what an empty match means (usually an Error naming the pattern).
#include <filesystem>
#include <string>
#include <vector>

namespace trackgrasp::core {

/// The paths matching `pattern`, sorted lexicographically by their full text (so left02 comes
/// before left10 only when the numbers are zero-padded); empty when nothing matches or a folder
/// in the pattern cannot be read. A pattern without wildcards matches the file itself, if it
/// exists.
std::vector<std::filesystem::path> expand_glob(const std::string& pattern);

}  // namespace trackgrasp::core
