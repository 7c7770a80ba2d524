#pragma once
// The small pieces every CSV reader and writer of the project shares: splitting a line,
// parsing a number with an error that names file, line and field, and writing a double in the
// shortest text that reads back to the same bits (outputs compare bit for bit across runs).
#include <ostream>
#include <string>
#include <vector>

namespace trackgrasp::core {

/// The comma-separated cells of `line`, each with surrounding blanks and tabs removed; a
/// trailing comma gives a trailing empty cell, an empty line one empty cell.
std::vector<std::string> split_csv_line(const std::string& line);

/// `text` as a finite double. Throws core::Error(file, where, ...) for an empty cell, trailing
/// characters, a value out of range, NaN or infinity. `where` is e.g. "line 7, x_m".
double parse_csv_number(const std::string& text, const std::string& file, const std::string& where);

/// The shortest decimal text that reads back to exactly v (std::to_chars).
std::string shortest_text(double v);
void write_shortest(std::ostream& out, double v);

}  // namespace trackgrasp::core
