#pragma once
// SHA-256 (FIPS 180-4) through OpenSSL's EVP interface: the digest of a text as 64 lowercase
// hex digits. Used to record exactly which scenario a run or a sweep ran (provenance).
#include <string>
#include <string_view>

namespace trackgrasp::core {

/// sha256_hex("abc") == "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad".
/// Throws core::Error if OpenSSL fails (it does not for in-memory input).
std::string sha256_hex(std::string_view bytes);

}  // namespace trackgrasp::core
