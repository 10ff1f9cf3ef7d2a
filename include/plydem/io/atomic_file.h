#pragma once
/**
 * @file
 * Output files that are never half-written: each is written under a temporary name in
 * its directory and renamed into place when complete (rename is atomic on POSIX file
 * systems), so a reader or a kill sees the old file or the new one, never a part.
 */
#include <deal.II/base/exceptions.h>

#include <fstream>
#include <stdexcept>
#include <string>

namespace plydem
{
/// A file could not be written (unwritable directory, disk full, a directory in the
/// way); the message names the path.
struct OutputError : std::runtime_error
{
  using std::runtime_error::runtime_error;
};

class AtomicFile
{
public:
  /// Opens a temporary file beside @p path; throws OutputError when it cannot.
  explicit AtomicFile(const std::string &path);
  /// Removes the temporary file unless commit() has run.
  ~AtomicFile();
  AtomicFile(const AtomicFile &) = delete;
  AtomicFile &
  operator=(const AtomicFile &) = delete;

  std::ostream &
  stream()
  {
    return out;
  }
  /// Runs @p write on the stream; deal.II's error of a failed write (disk full, the
  /// file size limit) becomes an OutputError naming the file, and the temporary file
  /// goes with the unwinding.
  template <typename F>
  void
  write(const F &write)
  {
    try
    {
      write(out);
    }
    catch (const dealii::ExceptionBase &)
    {
      throw OutputError("writing '" + path +
                        "' failed (disk full, file size limit or file system error)");
    }
  }
  /// Closes the file and renames it to its path; throws OutputError on any failure.
  void
  commit();

private:
  std::string path, temporary;
  std::ofstream out;
  bool committed = false;
};

/// Creates @p directory (and its parents) and checks that a file can be written in
/// it; throws OutputError naming it otherwise.
void
ensure_writable_directory(const std::string &directory);
} // namespace plydem
