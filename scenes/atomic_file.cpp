#include "scenes/atomic_file.h"

#include <cstdio>
#include <fstream>
#include <random>

#include <fcntl.h>
#include <unistd.h>

#include "models/error.h"

namespace fibertwin {

void write_file_atomically(const std::string& path, const std::function<void(std::ostream&)>& write) {
  const std::string tmp = path + ".tmp" + std::to_string(::getpid());
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw InputError(path, 0, "cannot write (is the directory there and writable?)");
    try {
      write(out);
    } catch (...) {
      out.close();
      std::remove(tmp.c_str());
      throw;
    }
    out.flush();
    if (!out) {
      std::remove(tmp.c_str());
      throw InputError(path, 0, "writing failed (disk full?)");
    }
  }
  // fsync so that the rename never exposes a file whose data is not on disk yet.
  const int fd = ::open(tmp.c_str(), O_RDONLY);
  if (fd >= 0) {
    ::fsync(fd);
    ::close(fd);
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    std::remove(tmp.c_str());
    throw InputError(path, 0, "cannot rename the temporary file into place");
  }
}

}  // namespace fibertwin
