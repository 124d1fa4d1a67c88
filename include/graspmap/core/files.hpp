#pragma once
/// File helpers: bounded reads with clear errors, and atomic writes (temp file, fsync, rename)
/// so that a failed or interrupted run never leaves a half-written output.

#include <cstddef>
#include <string>

namespace graspmap {

/// Reads the whole file. Throws InputError "<path>: <reason>" when it is missing, not a regular
/// file, unreadable, or larger than max_bytes.
[[nodiscard]] std::string readFile(const std::string& path, std::size_t max_bytes = std::size_t{1} << 30);

/// Writes bytes to path atomically: path.tmp-<pid>, fsync, rename, fsync of the directory.
/// Throws InputError on failure and removes the temporary file.
void writeFileAtomic(const std::string& path, const std::string& bytes);

/// Lower-case extension without the dot ("" when none).
[[nodiscard]] std::string extension(const std::string& path);

}  // namespace graspmap
