#include <plydem/io/atomic_file.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <unistd.h>

namespace plydem
{
AtomicFile::AtomicFile(const std::string &p)
    : path(p), temporary(p + ".tmp" + std::to_string(::getpid()))
{
  out.open(temporary, std::ios::binary | std::ios::trunc);
  if (!out)
    throw OutputError("cannot write '" + path + "' (" + std::strerror(errno) + ")");
}

AtomicFile::~AtomicFile()
{
  if (!committed)
  {
    out.close();
    std::remove(temporary.c_str());
  }
}

void
AtomicFile::commit()
{
  out.flush();
  const bool ok = out.good();
  out.close();
  if (!ok || out.fail())
    throw OutputError("writing '" + path + "' failed (disk full or file system error)");
  if (std::filesystem::is_directory(path))
    throw OutputError("cannot write '" + path + "': a directory of that name is in the way");
  if (std::rename(temporary.c_str(), path.c_str()) != 0)
    throw OutputError("cannot write '" + path + "' (" + std::strerror(errno) + ")");
  committed = true;
}

void
ensure_writable_directory(const std::string &directory)
{
  std::error_code ec;
  std::filesystem::create_directories(directory, ec);
  if (ec || !std::filesystem::is_directory(directory))
    throw OutputError("cannot create the output directory '" + directory + "'" +
                      (ec ? " (" + ec.message() + ")" : std::string(" (a file is in the way)")));
  if (::access(directory.c_str(), W_OK | X_OK) != 0)
    throw OutputError("the output directory '" + directory + "' is not writable");
}
} // namespace plydem
