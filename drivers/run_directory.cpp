#include "drivers/run_directory.hpp"

#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <stdexcept>
#include <system_error>

namespace cc::drivers {

namespace fs = std::filesystem;

std::string run_directory_name(const std::string& scene, std::time_t t) {
  std::tm utc{};
  gmtime_r(&t, &utc);
  char stamp[32];
  std::strftime(stamp, sizeof stamp, "%Y%m%dT%H%M%SZ", &utc);
  return scene + "-" + stamp;
}

std::string new_run_directory(const std::string& root, const std::string& scene, std::time_t t) {
  const fs::path base = fs::path(root) / run_directory_name(scene, t);
  fs::path p = base;
  std::error_code ec;
  for (int k = 2; fs::exists(fs::symlink_status(p, ec)); ++k) p = base.string() + "-" + std::to_string(k);
  return p.string();
}

void claim_run_directory(const std::string& dir) {
  const fs::path p(dir);
  std::error_code ec;
  if (p.has_parent_path()) fs::create_directories(p.parent_path(), ec);
  if (::mkdir(dir.c_str(), 0777) != 0)
    throw std::runtime_error("output directory '" + dir + "': " +
                             (errno == EEXIST ? std::string("exists (another run started in the same second); "
                                                            "run the command again")
                                              : std::string("cannot create it: ") + std::strerror(errno)));
}

std::string point_latest(const std::string& dir) {
  const fs::path p(dir);
  const fs::path link = p.parent_path() / "latest";
  const fs::path tmp = p.parent_path() / (".latest." + std::to_string(::getpid()));
  std::error_code ec;
  fs::remove(tmp, ec);
  fs::create_directory_symlink(p.filename(), tmp, ec);
  if (!ec) fs::rename(tmp, link, ec);
  if (!ec) return "";
  fs::remove(tmp);
  return "could not point '" + link.string() + "' at '" + dir + "' (" + ec.message() +
         "); the results are in '" + dir + "'";
}

}  // namespace cc::drivers
