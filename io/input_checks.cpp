#include "io/input_checks.h"

#include <unistd.h>

#include <filesystem>

#include "core/error.h"

namespace doppel::io {

namespace fs = std::filesystem;

void check_readable_file(const std::string& path) {
  std::error_code ec;
  auto status = fs::status(path, ec);
  if (!fs::exists(status)) throw InputError(path + ": no such file");
  if (fs::is_directory(status)) throw InputError(path + ": is a directory, not a file");
  if (::access(path.c_str(), R_OK) != 0) throw InputError(path + ": permission denied");
  if (fs::is_regular_file(status) && fs::file_size(path, ec) == 0) {
    throw InputError(path + ": empty file");
  }
}

void check_writable_path(const std::string& path) {
  fs::path p(path);
  fs::path dir = p.has_parent_path() ? p.parent_path() : fs::path(".");
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) {
    throw OutputError(path + ": cannot write: folder " + dir.string() + " does not exist");
  }
  if (::access(dir.c_str(), W_OK) != 0) {
    throw OutputError(path + ": cannot write: folder " + dir.string() + " is not writable");
  }
  if (fs::is_directory(p, ec)) throw OutputError(path + ": is a directory");
  if (fs::exists(p, ec) && ::access(path.c_str(), W_OK) != 0) {
    throw OutputError(path + ": cannot write: permission denied");
  }
}

std::string lower_extension(const std::string& path) {
  std::string ext = fs::path(path).extension().string();
  for (auto& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return ext;
}

}  // namespace doppel::io
