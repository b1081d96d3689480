// Reading whole input files with the limits every reader shares: a size cap (a huge file is a
// mistake, not a field: it would exhaust memory long before it plans), a per-line length cap
// for line-based formats, and binary (NUL) detection, each as `file:line: message`.
#pragma once

#include <cstddef>
#include <string>

namespace fibertwin {

/// The largest input file any reader accepts (512 MiB; the largest real file is ~100 KiB).
inline constexpr std::size_t kMaxInputBytes = std::size_t{512} << 20;
/// The longest line a line-based reader accepts (CSV, PAF, target lists): 64 KiB.
inline constexpr std::size_t kMaxLineBytes = std::size_t{64} << 10;

/// Reads `path` whole: the one gate of every reader of a text format. Throws InputError: cannot
/// open, not a regular file (a FIFO, a directory, a device: refused without opening it, which
/// could block), larger than `max_bytes` (ExitCode::kTooLarge, before reading it), or
/// containing a NUL byte (binary). A leading UTF-8 byte-order mark is dropped.
std::string read_input_file(const std::string& path, std::size_t max_bytes = kMaxInputBytes);

/// The checks of the gate that come before reading (it exists, is a regular file, is at most
/// `max_bytes`), for a reader that must stream its file (the twin's journal); the same errors.
void check_input_file(const std::string& path, std::size_t max_bytes = kMaxInputBytes);

/// As `read_input_file`, for binary formats (PNG, MP4): every check but the NUL byte.
std::string read_input_bytes(const std::string& path, std::size_t max_bytes = kMaxInputBytes);

/// Throws InputError (ExitCode::kTooLarge) naming the first line of `text` longer than
/// `max_line`; for the line-based formats.
void check_line_lengths(const std::string& text, const std::string& origin,
                        std::size_t max_line = kMaxLineBytes);

}  // namespace fibertwin
