// Writes a whole file or nothing: into a temporary file beside the destination, then rename, so
// that a killed run leaves either the old file or the complete new one.
#pragma once

#include <functional>
#include <ostream>
#include <string>

namespace fibertwin {

/// Calls `write` on a stream to a temporary file `path.tmp<pid>` in the directory of `path`,
/// flushes it to disk and renames it over `path`. Throws InputError (naming `path`) when it
/// cannot. First removes the `path.tmp<pid>` left by writers that were killed (no such process).
void write_file_atomically(const std::string& path,
                           const std::function<void(std::ostream&)>& write);

/// Throws the InputError write_file_atomically would (naming `path`) when the directory of `path`
/// is missing or not writable. A command that writes several files calls it for each before it
/// writes any (or plans anything), so that a bad last path leaves no first file behind.
void check_writable(const std::string& path);

/// Removes the `path.tmp<pid>` files whose process no longer exists.
void remove_stale_temporaries(const std::string& path);

}  // namespace fibertwin
