#pragma once
/// File helpers: bounded reads with clear errors, atomic writes (temp file, fsync, rename) so that a
/// failed or interrupted run never leaves a half-written output, checks that an output can be written
/// before the work starts, and an exclusive lock so that two runs never write the same output.
/// Every error is an InputError "<path>: <reason>".

#include <cstddef>
#include <string>
#include <utility>
#include <vector>

namespace graspmap {

/// Reads the whole file. Throws InputError "<path>: <reason>" when it is missing, not a regular
/// file, unreadable, or larger than max_bytes.
[[nodiscard]] std::string readFile(const std::string& path, std::size_t max_bytes = std::size_t{1} << 30);

/// Writes bytes to path atomically: path.tmp-<pid>, fsync, rename, fsync of the directory. The
/// temporary file is created new (O_EXCL, O_NOFOLLOW): a link planted at its name is removed, never
/// written through.
/// Removes stale temporary files of path first (removeStaleTemps).
/// Throws InputError on failure and removes the temporary file.
void writeFileAtomic(const std::string& path, const std::string& bytes);

/// Several files replaced together, all or nothing: add() writes each one to `path.tmp-<pid>` and
/// fsyncs it; commit() renames them all into place, then fsyncs their directories. Destroyed without
/// commit() (an error on the way), it removes its temporary files and no target has changed.
/// The remaining window: rename() itself failing between the first and the last rename (the file
/// system turned read-only, the directory's permissions changed under the run) or a SIGKILL there
/// leaves the first files new and the others old, each of them complete; commit()'s error then
/// names the files already replaced.
class AtomicFileSet {
 public:
  AtomicFileSet() = default;
  AtomicFileSet(const AtomicFileSet&) = delete;
  AtomicFileSet& operator=(const AtomicFileSet&) = delete;
  ~AtomicFileSet();
  /// Writes and fsyncs the temporary file of `path`; refuses a path given twice.
  void add(const std::string& path, const std::string& bytes);
  /// Renames every temporary file into place. At most once.
  void commit();

 private:
  struct Entry {
    std::string path, temp;
  };
  std::vector<Entry> files_;
};

/// Checks, before any work, that `path` can later be written by writeFileAtomic: not empty, not a
/// directory or another non-regular file, and its directory exists and lets the temporary file be
/// created (the probe `path.tmp-<pid>` is created with O_CREAT | O_EXCL and removed at once), and
/// it is not one of the command's inputs (refuseInputAsOutput).
/// Read-only directories and file systems, missing directories, `-o ''` and `-o DIR` are refused
/// with the path and the errno reason. A full disk is only seen when the data is written.
void checkOutputFile(const std::string& path);

/// True when a and b name the same file: both made absolute and normalised, with the symbolic links
/// of their existing parts resolved (hard links are not detected).
[[nodiscard]] bool sameOutputPath(const std::string& a, const std::string& b);

/// Checks, before any work and without creating anything, that files `names` can later be written
/// into directory `dir` (made by prepareOutputDirectory once the work is done): an existing `dir`
/// must be a directory in which each name passes checkOutputFile; a missing one must have a nearest
/// existing ancestor that is a directory where it can be created. So a refused run leaves no
/// directory behind. Throws InputError "<path>: <reason>".
void checkOutputDirectory(const std::string& dir, const std::vector<std::string>& names = {});

/// Creates `dir` and its parents when missing, then checks that files can be created in it (a probe
/// file is created and removed). Throws InputError "<dir>: <reason>".
void prepareOutputDirectory(const std::string& dir);

/// Removes the `path.tmp-<pid>` files that killed processes left beside `path`: only names of exactly
/// that form (pid in decimal, no leading zero) whose process does not exist on this machine
/// (kill(pid, 0) fails with ESRCH). Best effort (errors are ignored); returns how many were removed.
std::size_t removeStaleTemps(const std::string& path);

/// An exclusive advisory lock (flock, non-blocking) on `output + ".lock"` for the object's lifetime:
/// a second run writing the same output fails at once instead of racing the first. The lock file holds
/// the owner's PID; the owner removes it on destruction (a lock file left by a killed run is not
/// locked and is simply taken over). flock works across NFS clients on Linux. A lock path that is a
/// symbolic link or not a regular file is refused (opened with O_NOFOLLOW): the PID is never written
/// through a link into another file.
class OutputLock {
 public:
  /// Throws InputError "<output>: in use by another run (pid N, lock <output>.lock)".
  explicit OutputLock(const std::string& output);
  OutputLock(const OutputLock&) = delete;
  OutputLock& operator=(const OutputLock&) = delete;
  ~OutputLock();
  [[nodiscard]] const std::string& path() const { return path_; }

 private:
  std::string path_;
  int fd_ = -1;
};

/// Inputs that must not become outputs. While an InputTracking lives (the tools hold one for each
/// command: runCommandLine), every file read through readFile or map::loadMap is noted by its
/// identity (device and inode, symbolic links followed, so hard links and links count too), and
/// checkOutputFile, writeFileAtomic and AtomicFileSet::add refuse an output that is one of those
/// files: "<output>: the same file as the input <input>: refusing to overwrite an input". Without
/// one (the library used from C++ or Python), nothing is noted and nothing refused. Not nested.
class InputTracking {
 public:
  InputTracking();
  InputTracking(const InputTracking&) = delete;
  InputTracking& operator=(const InputTracking&) = delete;
  ~InputTracking();
};

/// Notes `path` as an input of the running command (nothing without an InputTracking).
void noteInput(const std::string& path);

/// Throws InputError when `output` is the same file as a noted input (see InputTracking).
void refuseInputAsOutput(const std::string& output);

/// While it lives, this thread's reads are not inputs: a command reading its own earlier output
/// (generate resuming from its map or checkpoint) before writing it again.
class OwnOutputRead {
 public:
  OwnOutputRead();
  OwnOutputRead(const OwnOutputRead&) = delete;
  OwnOutputRead& operator=(const OwnOutputRead&) = delete;
  ~OwnOutputRead();
};

/// Why `name` cannot be one plain file name inside an output directory, "" when it can: it must not
/// be empty, hold '/' or "..", hold a control character (hasControlCharacter; NUL included) or be
/// longer than 200 bytes (room for suffixes within NAME_MAX). A rule such as "must not hold '/'",
/// for messages "FIELD = 'NAME': RULE".
[[nodiscard]] std::string fileNameProblem(const std::string& name);

/// Lower-case extension without the dot ("" when none).
[[nodiscard]] std::string extension(const std::string& path);

}  // namespace graspmap
