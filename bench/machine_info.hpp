#pragma once
// What every benchmark report records about the machine and the moment it ran, so that two
// reports can be compared honestly (DESIGN §9: numbers from a shared, noisy machine).
#include <string>

namespace trackgrasp::bench {

/// /proc/cpuinfo's processor name ("model name" on x86, other keys elsewhere), or "unknown".
std::string cpu_model();
/// The 1-minute load average (/proc/loadavg), or a negative value where there is none: on a
/// shared machine it says how much else was running while we measured.
double load_average_1min();
/// Now, UTC, as 2026-12-15T04:29:52Z.
std::string utc_now_iso8601();
/// The project version the report was built from (CMake's PROJECT_VERSION).
std::string trackgrasp_version();
/// printf-style formatting of one number.
std::string fmt(const char* format, double v);

}  // namespace trackgrasp::bench
