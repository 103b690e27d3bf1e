// Helpers shared by the subcommands (app/cli.hpp).
#include "app/cli.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <cstdlib>
#include <iostream>
#include <sstream>
#include <stdexcept>

int granrheo::app::ReportBadInput(const char* command, const std::string& message) {
  std::cerr << command << ": " << message << "\n(see '" << command << " --help')\n";
  return 2;
}

std::vector<double> granrheo::app::ParseList(const std::string& flag, const std::string& text) {
  std::vector<double> out;
  std::stringstream in(text);
  std::string item;
  while (std::getline(in, item, ',')) {
    char* end = nullptr;
    const double v = std::strtod(item.c_str(), &end);
    if (item.empty() || *end != '\0' || !std::isfinite(v))
      throw std::invalid_argument(flag + ": '" + item + "' is not a number (expected a comma list)");
    out.push_back(v);
  }
  if (out.empty()) throw std::invalid_argument(flag + ": empty list");
  return out;
}

std::string granrheo::app::CheckOutputPath(const std::string& flag, const std::string& path) {
  const std::filesystem::path p(path);
  if (p.filename().empty()) return flag + ": '" + path + "' is a directory, not a file name";
  std::error_code ec;
  if (std::filesystem::is_directory(p, ec)) return flag + ": '" + path + "' is a directory";
  const std::filesystem::path dir = p.parent_path().empty() ? std::filesystem::path(".") : p.parent_path();
  if (!std::filesystem::is_directory(dir, ec)) return flag + ": directory '" + dir.string() + "' does not exist";
  if (::access(dir.c_str(), W_OK) != 0) return flag + ": directory '" + dir.string() + "' is not writable";
  // access() says yes to root everywhere (e.g. /proc): really create a file.
  std::string name = ".";  // appended, not "." + ...: GCC 12 warns falsely (-Wrestrict) on that
  name += p.filename().string();
  name += ".probe-";
  name += std::to_string(::getpid());
  const std::filesystem::path probe = dir / name;
  const int fd = ::open(probe.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
  if (fd < 0) return flag + ": cannot create a file in '" + dir.string() + "': " + std::strerror(errno);
  const bool wrote = ::write(fd, "x", 1) == 1;
  const int saved = errno;
  ::close(fd);
  ::unlink(probe.c_str());
  if (!wrote) return flag + ": cannot write a file in '" + dir.string() + "': " + std::strerror(saved);
  return {};
}
