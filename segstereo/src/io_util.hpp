// Private file helpers shared by io.cpp and calib.cpp (not installed).
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "segstereo/errors.hpp"

namespace segstereo::detail {

// Throws FileNotFound (missing) or IoError (a directory) naming `path`; `what`
// prefixes the message (the calling function's name).
void RequireReadableFile(const std::string& path, const char* what);

// The whole file; FormatError when it is larger than max_bytes (a text file
// that large is not what the caller expects, and must not be read whole).
std::vector<char> ReadFileBytes(const std::string& path, const char* what, std::uint64_t max_bytes);

// Writes header then body as the new contents of `path`: into a temporary
// file beside it, renamed over it once complete, so a failure (IoError naming
// `path` and the reason) leaves an existing file unchanged and no temporary
// behind. A target that is a device or pipe is written directly.
void WriteFileBytes(const std::string& path, const char* what, const std::string& header, const char* body,
                    std::size_t body_size);
void WriteFileBytes(const std::string& path, const char* what, const std::string& header,
                    const std::vector<char>& body);

}  // namespace segstereo::detail
