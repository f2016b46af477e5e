// Up-front checks on input and output paths, so a user reads "no such file" instead of a
// decoder's confusion.
#pragma once

#include <string>

namespace doppel::io {

// Throws InputError: no such file, is a directory, permission denied, empty file.
void check_readable_file(const std::string& path);
// Throws OutputError if a file at `path` could not be created: missing or unwritable folder.
void check_writable_path(const std::string& path);
// The path's extension with its dot, in lower case ("" if none): what formats are chosen by.
std::string lower_extension(const std::string& path);

}  // namespace doppel::io
