#include "graspmap/core/files.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <climits>
#include <csignal>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <mutex>

#include "graspmap/core/error.hpp"
#include "graspmap/core/format.hpp"

namespace graspmap {

namespace {

namespace fs = std::filesystem;

std::string tempName(const std::string& path) {
  return path + ".tmp-" + std::to_string(::getpid());
}

/// The directory a file is created in ("." for a bare name).
std::string directoryOf(const std::string& path) {
  const fs::path p(path);
  return p.has_parent_path() ? p.parent_path().string() : std::string(".");
}

/// Throws "<path>: Is a directory" when path is one now.
void refuseDirectory(const std::string& path) {
  struct stat st {};
  if (::stat(path.c_str(), &st) == 0 && S_ISDIR(st.st_mode)) throw InputError(path + ": " + std::strerror(EISDIR));
}

/// Creates `path` new for writing: O_EXCL (a planted link or a file of that name is not written
/// through: one of ours left by an earlier process of the same PID is removed and tried once more).
int createNew(const std::string& path) {
  int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0644);
  if (fd < 0 && errno == EEXIST && ::unlink(path.c_str()) == 0)
    fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0644);
  return fd;
}

/// Creates `probe` with O_EXCL and removes it; returns 0 or the errno of the failure. A probe of this
/// process's own PID left over (EEXIST) is removed and tried once more.
int probeCreate(const std::string& probe) {
  const int fd = createNew(probe);
  if (fd < 0) return errno;
  ::close(fd);
  ::unlink(probe.c_str());
  return 0;
}

void fsyncDirectory(const std::string& dir) {
  const int dfd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dfd >= 0) {
    ::fsync(dfd);
    ::close(dfd);
  }
}

/// The inputs noted while an InputTracking lives.
struct NotedInput {
  dev_t dev;
  ino_t ino;
  std::string path;
};
std::mutex g_inputs_mutex;
bool g_tracking = false;
std::vector<NotedInput> g_inputs;
thread_local int t_own_output_reads = 0;

}  // namespace

InputTracking::InputTracking() {
  const std::lock_guard<std::mutex> lock(g_inputs_mutex);
  g_tracking = true;
  g_inputs.clear();
}

InputTracking::~InputTracking() {
  const std::lock_guard<std::mutex> lock(g_inputs_mutex);
  g_tracking = false;
  g_inputs.clear();
}

OwnOutputRead::OwnOutputRead() {
  ++t_own_output_reads;
}
OwnOutputRead::~OwnOutputRead() {
  --t_own_output_reads;
}

void noteInput(const std::string& path) {
  if (t_own_output_reads > 0) return;
  const std::lock_guard<std::mutex> lock(g_inputs_mutex);
  struct stat st {};
  if (!g_tracking || ::stat(path.c_str(), &st) != 0) return;
  for (const auto& in : g_inputs)
    if (in.dev == st.st_dev && in.ino == st.st_ino) return;
  g_inputs.push_back({st.st_dev, st.st_ino, path});
}

void refuseInputAsOutput(const std::string& output) {
  const std::lock_guard<std::mutex> lock(g_inputs_mutex);
  struct stat st {};
  if (!g_tracking || ::stat(output.c_str(), &st) != 0) return;
  for (const auto& in : g_inputs)
    if (in.dev == st.st_dev && in.ino == st.st_ino)
      throw InputError(output + ": the same file as the input " + in.path + ": refusing to overwrite an input");
}

std::string fileNameProblem(const std::string& name) {
  if (name.empty()) return "must not be empty";
  if (name.find('/') != std::string::npos) return "must not hold '/'";
  if (name.find("..") != std::string::npos) return "must not hold '..'";
  if (hasControlCharacter(name)) return "must not hold control characters";
  if (name.size() > 200) return "must be at most 200 bytes long";
  return {};
}

std::string extension(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  if (!ext.empty() && ext[0] == '.') ext.erase(0, 1);
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext;
}

std::string readFile(const std::string& path, std::size_t max_bytes) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) throw InputError(path + ": " + std::strerror(errno));
  if (!S_ISREG(st.st_mode)) throw InputError(path + ": not a regular file");
  if (static_cast<std::size_t>(st.st_size) > max_bytes) {
    throw InputError(path + ": file is " + std::to_string(st.st_size) + " bytes, above the limit of " +
                     std::to_string(max_bytes));
  }
  noteInput(path);
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path + ": cannot open for reading: " + std::strerror(errno));
  std::string bytes(static_cast<std::size_t>(st.st_size), '\0');
  in.read(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  if (in.gcount() != static_cast<std::streamsize>(bytes.size())) throw InputError(path + ": read error");
  return bytes;
}

AtomicFileSet::~AtomicFileSet() {
  for (const auto& f : files_) ::unlink(f.temp.c_str());
}

void AtomicFileSet::add(const std::string& path, const std::string& bytes) {
  if (path.empty()) throw InputError("'': empty output path");
  for (const auto& f : files_)
    if (sameOutputPath(f.path, path))
      throw InputError(path + ": given twice as an output (same file as " + f.path + ")");
  refuseDirectory(path);
  refuseInputAsOutput(path);
  removeStaleTemps(path);
  const std::string tmp = tempName(path);
  const int fd = createNew(tmp);
  if (fd < 0) throw InputError(path + ": cannot create: " + std::strerror(errno));
  std::size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
    if (n < 0) {
      if (errno == EINTR) continue;
      const std::string why = std::strerror(errno);
      ::close(fd);
      ::unlink(tmp.c_str());
      throw InputError(path + ": write failed: " + why);
    }
    done += static_cast<std::size_t>(n);
  }
  if (::fsync(fd) != 0) {
    const std::string why = std::strerror(errno);
    ::close(fd);
    ::unlink(tmp.c_str());
    throw InputError(path + ": cannot flush: " + why);
  }
  if (::close(fd) != 0) {
    const std::string why = std::strerror(errno);
    ::unlink(tmp.c_str());
    throw InputError(path + ": cannot flush: " + why);
  }
  files_.push_back({path, tmp});
}

void AtomicFileSet::commit() {
  // A target that became a directory since add(): refused before anything is replaced.
  for (const auto& f : files_) refuseDirectory(f.path);
  std::string replaced;
  for (std::size_t i = 0; i < files_.size(); ++i) {
    if (::rename(files_[i].temp.c_str(), files_[i].path.c_str()) != 0) {
      const std::string why = std::strerror(errno);
      const std::string path = files_[i].path;
      files_.erase(files_.begin(),
                   files_.begin() + static_cast<std::ptrdiff_t>(i));  // the rest: removed by the destructor
      throw InputError(path + ": cannot rename into place: " + why +
                       (replaced.empty() ? "" : " (already replaced: " + replaced + ")"));
    }
    replaced += (replaced.empty() ? "" : ", ") + files_[i].path;
  }
  std::vector<std::string> dirs;
  for (const auto& f : files_) {
    const std::string d = directoryOf(f.path);
    if (std::find(dirs.begin(), dirs.end(), d) == dirs.end()) dirs.push_back(d);
  }
  files_.clear();
  for (const auto& d : dirs) fsyncDirectory(d);
}

bool sameOutputPath(const std::string& a, const std::string& b) {
  std::error_code ea, eb;
  const fs::path pa = fs::weakly_canonical(fs::absolute(a, ea), ea), pb = fs::weakly_canonical(fs::absolute(b, eb), eb);
  return ea || eb ? fs::path(a).lexically_normal() == fs::path(b).lexically_normal() : pa == pb;
}

void writeFileAtomic(const std::string& path, const std::string& bytes) {
  AtomicFileSet set;
  set.add(path, bytes);
  set.commit();
}

void checkOutputFile(const std::string& path) {
  if (path.empty()) throw InputError("'': empty output path");
  struct stat st {};
  if (::stat(path.c_str(), &st) == 0) {
    if (S_ISDIR(st.st_mode)) throw InputError(path + ": " + std::strerror(EISDIR));
    if (!S_ISREG(st.st_mode)) throw InputError(path + ": not a regular file");
  } else if (errno != ENOENT) {
    throw InputError(path + ": " + std::strerror(errno));
  }
  refuseInputAsOutput(path);
  if (const int err = probeCreate(tempName(path))) {
    throw InputError(path + ": cannot create files in " + directoryOf(path) + ": " + std::strerror(err));
  }
}

void checkOutputDirectory(const std::string& dir, const std::vector<std::string>& names) {
  if (dir.empty()) throw InputError("'': empty output directory");
  const std::string refused = dir + ": cannot create the directory: ";
  struct stat st {};
  if (::stat(dir.c_str(), &st) == 0) {
    if (!S_ISDIR(st.st_mode)) throw InputError(refused + std::strerror(ENOTDIR));
    if (const int err = probeCreate((fs::path(dir) / (".graspmap-probe-" + std::to_string(::getpid()))).string()))
      throw InputError(dir + ": cannot create files in it: " + std::strerror(err));
    for (const auto& name : names) checkOutputFile((fs::path(dir) / name).string());
    return;
  }
  if (errno != ENOENT) throw InputError(refused + std::strerror(errno));
  // Missing: the nearest existing ancestor must be a directory that lets it be created.
  fs::path up = fs::absolute(fs::path(dir)).lexically_normal();
  while (up.has_parent_path() && up.parent_path() != up) {
    up = up.parent_path();
    if (::stat(up.c_str(), &st) != 0) {
      if (errno == ENOENT) continue;
      throw InputError(refused + up.string() + ": " + std::strerror(errno));
    }
    if (!S_ISDIR(st.st_mode)) throw InputError(refused + up.string() + ": " + std::strerror(ENOTDIR));
    if (::access(up.c_str(), W_OK | X_OK) != 0) throw InputError(refused + up.string() + ": " + std::strerror(errno));
    return;
  }
}

void prepareOutputDirectory(const std::string& dir) {
  if (dir.empty()) throw InputError("'': empty output directory");
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw InputError(dir + ": cannot create the directory: " + ec.message());
  if (!fs::is_directory(dir)) throw InputError(dir + ": " + std::strerror(ENOTDIR));
  if (const int err = probeCreate((fs::path(dir) / (".graspmap-probe-" + std::to_string(::getpid()))).string())) {
    throw InputError(dir + ": cannot create files in it: " + std::strerror(err));
  }
}

std::size_t removeStaleTemps(const std::string& path) {
  const fs::path target(path);
  const std::string prefix = target.filename().string() + ".tmp-";
  if (prefix.size() == 5) return 0;  // no file name
  std::error_code ec;
  fs::directory_iterator it(directoryOf(path), ec);
  if (ec) return 0;
  std::size_t removed = 0;
  for (; it != fs::directory_iterator(); it.increment(ec)) {
    if (ec) break;
    const std::string name = it->path().filename().string();
    if (name.size() <= prefix.size() || name.compare(0, prefix.size(), prefix) != 0) continue;
    const std::string digits = name.substr(prefix.size());
    if (digits.size() > 10 || digits[0] == '0' || digits.find_first_not_of("0123456789") != std::string::npos) continue;
    const long long pid = std::stoll(digits);
    if (pid > INT_MAX || pid == ::getpid()) continue;
    if (::kill(static_cast<pid_t>(pid), 0) == 0 || errno != ESRCH) continue;  // alive, or not ours to judge
    std::error_code fe;
    if (!it->is_regular_file(fe) || it->is_symlink(fe)) continue;
    if (::unlink(it->path().c_str()) == 0) ++removed;
  }
  return removed;
}

OutputLock::OutputLock(const std::string& output) : path_(output + ".lock") {
  for (int attempt = 0; attempt < 100; ++attempt) {
    // O_NOFOLLOW: a lock path that is a symbolic link is refused (ELOOP), so that the PID is never
    // written into the link's target; a FIFO or device there is refused by its type.
    const int fd = ::open(path_.c_str(), O_RDWR | O_CREAT | O_NOFOLLOW | O_NONBLOCK | O_CLOEXEC, 0644);
    if (fd < 0 && errno == ELOOP)
      throw InputError(path_ + ": the lock file is a symbolic link: refusing to write through it (remove it)");
    if (fd < 0) throw InputError(path_ + ": cannot create the lock file: " + std::strerror(errno));
    struct stat kind {};
    if (::fstat(fd, &kind) != 0 || !S_ISREG(kind.st_mode)) {
      ::close(fd);
      throw InputError(path_ + ": the lock file is not a regular file: refusing to use it (remove it)");
    }
    if (::flock(fd, LOCK_EX | LOCK_NB) != 0) {
      const int err = errno;
      char buf[32] = {};
      const ssize_t n = ::pread(fd, buf, sizeof buf - 1, 0);
      ::close(fd);
      std::string owner = n > 0 ? std::string(buf, static_cast<std::size_t>(n)) : std::string();
      owner.erase(std::find_if(owner.begin(), owner.end(), [](char c) { return c < '0' || c > '9'; }), owner.end());
      if (err == EWOULDBLOCK) {
        throw InputError(output + ": in use by another run (" + (owner.empty() ? "" : "pid " + owner + ", ") + "lock " +
                         path_ + ")");
      }
      throw InputError(path_ + ": cannot lock: " + std::strerror(err));
    }
    // The previous owner may have removed the file between our open() and flock(): then the lock is
    // on an unlinked file that nobody else will see; take the one at the path instead.
    struct stat held {
    }, now{};
    if (::fstat(fd, &held) == 0 && ::stat(path_.c_str(), &now) == 0 && held.st_dev == now.st_dev &&
        held.st_ino == now.st_ino) {
      const std::string pid = std::to_string(::getpid()) + "\n";
      if (::ftruncate(fd, 0) != 0 || ::pwrite(fd, pid.data(), pid.size(), 0) != static_cast<ssize_t>(pid.size())) {
        // The lock holds without the PID; only the message of a competing run is poorer.
      }
      fd_ = fd;
      return;
    }
    ::close(fd);
  }
  throw InputError(path_ + ": cannot take the lock: the file keeps being replaced");
}

OutputLock::~OutputLock() {
  if (fd_ < 0) return;
  ::unlink(path_.c_str());  // still holding the lock: nobody else owns this file
  ::close(fd_);
}

}  // namespace graspmap
