#include "graspmap/core/files.hpp"

#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <string>
#include <vector>

#include "graspmap/core/error.hpp"
#include "test_helpers.hpp"

using graspmap::AtomicFileSet;
using graspmap::InputError;
using graspmap::OutputLock;
using graspmap::readFile;
using graspmap::test::TempDir;

namespace {

/// The names in `dir` that contain ".tmp-" (temporary files of atomic writes).
std::vector<std::string> temps(const TempDir& dir) {
  std::vector<std::string> out;
  for (const auto& e : std::filesystem::directory_iterator(dir.path()))
    if (e.path().filename().string().find(".tmp-") != std::string::npos) out.push_back(e.path().filename().string());
  return out;
}

}  // namespace

TEST(AtomicFileSet, CommitReplacesEveryFile) {
  TempDir dir;
  const std::string a = dir.write("a.csv", "old a"), b = dir.file("b.csv");
  AtomicFileSet set;
  set.add(a, "new a");
  set.add(b, "new b");
  EXPECT_EQ(readFile(a), "old a");  // nothing replaced before commit()
  EXPECT_FALSE(std::filesystem::exists(b));
  EXPECT_EQ(temps(dir).size(), 2u);
  set.commit();
  EXPECT_EQ(readFile(a), "new a");
  EXPECT_EQ(readFile(b), "new b");
  EXPECT_TRUE(temps(dir).empty());
}

TEST(AtomicFileSet, ALaterFailureReplacesNothing) {
  TempDir dir;
  const std::string a = dir.write("a.csv", "old a"), fresh = dir.file("fresh.csv"), sub = dir.file("sub");
  std::filesystem::create_directory(sub);
  {
    AtomicFileSet set;
    set.add(a, "new a");
    set.add(fresh, "new");
    EXPECT_THROW_MSG(set.add(sub, "x"), InputError, "sub: Is a directory");
  }  // destroyed without commit
  EXPECT_EQ(readFile(a), "old a");
  EXPECT_FALSE(std::filesystem::exists(fresh));
  EXPECT_TRUE(temps(dir).empty());
  // A target that becomes a directory between add() and commit(): refused before any rename.
  const std::string late = dir.file("late.csv");
  {
    AtomicFileSet set;
    set.add(a, "new a");
    set.add(late, "late");
    std::filesystem::create_directory(late);
    EXPECT_THROW_MSG(set.commit(), InputError, "late.csv: Is a directory");
  }
  EXPECT_EQ(readFile(a), "old a");
  EXPECT_TRUE(temps(dir).empty());
}

TEST(AtomicFileSet, RefusesOnePathTwice) {
  TempDir dir;
  AtomicFileSet set;
  set.add(dir.file("x.csv"), "1");
  EXPECT_THROW_MSG(set.add(dir.path().string() + "/./x.csv", "2"), InputError, "given twice as an output");
}

TEST(Files, CheckOutputFileRefusesWhatCannotBeWritten) {
  TempDir dir;
  std::filesystem::create_directory(dir.file("sub"));
  EXPECT_THROW_MSG(graspmap::checkOutputFile(""), InputError, "'': empty output path");
  EXPECT_THROW_MSG(graspmap::checkOutputFile(dir.file("sub")), InputError, "sub: Is a directory");
  EXPECT_THROW_MSG(graspmap::checkOutputFile(dir.file("none/x.gmap")), InputError,
                   "none/x.gmap: cannot create files in " + dir.file("none") + ": No such file or directory");
  EXPECT_THROW_MSG(graspmap::checkOutputFile("/dev/null"), InputError, "/dev/null: not a regular file");
  const std::string existing = dir.write("x.gmap", "previous");
  graspmap::checkOutputFile(existing);
  graspmap::checkOutputFile(dir.file("new.gmap"));
  EXPECT_EQ(readFile(existing), "previous");  // the probe touches nothing
  EXPECT_FALSE(std::filesystem::exists(dir.file("new.gmap")));
  EXPECT_TRUE(temps(dir).empty());
}

TEST(Files, CheckOutputFileRefusesAReadOnlyDirectory) {
  if (::geteuid() == 0) GTEST_SKIP() << "root ignores directory permissions";
  TempDir dir;
  const std::string ro = dir.file("ro");
  std::filesystem::create_directory(ro);
  ::chmod(ro.c_str(), 0555);
  EXPECT_THROW_MSG(graspmap::checkOutputFile(ro + "/x.gmap"), InputError,
                   "ro/x.gmap: cannot create files in " + ro + ": Permission denied");
  EXPECT_THROW_MSG(graspmap::prepareOutputDirectory(ro), InputError,
                   "ro: cannot create files in it: Permission denied");
  ::chmod(ro.c_str(), 0755);
}

TEST(Files, PrepareOutputDirectoryCreatesParentsAndRefusesAFile) {
  TempDir dir;
  graspmap::prepareOutputDirectory(dir.file("a/b"));
  EXPECT_TRUE(std::filesystem::is_directory(dir.file("a/b")));
  EXPECT_TRUE(std::filesystem::is_empty(dir.file("a/b")));  // the probe is gone
  EXPECT_THROW_MSG(graspmap::prepareOutputDirectory(dir.write("f", "x")), InputError, "f: cannot create the directory");
  EXPECT_THROW_MSG(graspmap::prepareOutputDirectory(""), InputError, "'': empty output directory");
}

TEST(Files, StaleTempFilesOfDeadProcessesAreRemoved) {
  TempDir dir;
  const std::string out = dir.file("m.gmap");
  const std::string dead = std::to_string(graspmap::test::deadPid());
  const std::string alive = std::to_string(::getppid());  // the test runner's parent: alive
  for (const std::string& name : {"m.gmap.tmp-" + dead, "m.gmap.tmp-" + alive, "m.gmap.tmp-0" + dead,
                                  "m.gmap.tmp-" + dead + "x", "other.gmap.tmp-" + dead, "m.gmap.ckpt.tmp-" + dead}) {
    (void)dir.write(name, "partial");
  }
  graspmap::writeFileAtomic(out, "map");
  EXPECT_EQ(readFile(out), "map");
  EXPECT_FALSE(std::filesystem::exists(dir.file("m.gmap.tmp-" + dead)));
  for (const std::string& kept : {"m.gmap.tmp-" + alive, "m.gmap.tmp-0" + dead, "m.gmap.tmp-" + dead + "x",
                                  "other.gmap.tmp-" + dead, "m.gmap.ckpt.tmp-" + dead}) {
    EXPECT_TRUE(std::filesystem::exists(dir.file(kept))) << kept;  // not this file's, or not of a dead process
  }
  EXPECT_EQ(graspmap::removeStaleTemps(dir.file("m.gmap.ckpt")), 1u);
  // A PID above any possible one (pid_max is at most 2^22) counts as dead too.
  (void)dir.write("m.gmap.tmp-2147483000", "partial");
  EXPECT_EQ(graspmap::removeStaleTemps(out), 1u);
}

TEST(Files, OutputLockIsExclusiveAndRemovedByItsOwner) {
  TempDir dir;
  const std::string out = dir.file("m.gmap");
  {
    const OutputLock lock(out);
    EXPECT_EQ(readFile(out + ".lock"), std::to_string(::getpid()) + "\n");
    // flock locks belong to open files: a second lock, even from this process, is refused.
    EXPECT_THROW_MSG(OutputLock again(out), InputError,
                     out + ": in use by another run (pid " + std::to_string(::getpid()) + ", lock " + out + ".lock)");
  }
  EXPECT_FALSE(std::filesystem::exists(out + ".lock"));
  // A lock file left by a killed run is not locked: taken over, then removed.
  (void)dir.write("m.gmap.lock", "12345\n");
  { const OutputLock lock(out); }
  EXPECT_FALSE(std::filesystem::exists(out + ".lock"));
  // A lock held by someone else is left alone.
  const int fd = ::open((out + ".lock").c_str(), O_RDWR | O_CREAT, 0644);
  ASSERT_GE(fd, 0);
  ASSERT_EQ(::flock(fd, LOCK_EX | LOCK_NB), 0);
  EXPECT_THROW_MSG(OutputLock other(out), InputError, "in use by another run (lock ");
  EXPECT_TRUE(std::filesystem::exists(out + ".lock"));
  ::close(fd);
}

// A lock path that is a symbolic link is refused: the PID is never written into the link's target.
TEST(Files, OutputLockRefusesASymlinkAndLeavesItsTargetAlone) {
  TempDir dir;
  const std::string victim = dir.write("victim.txt", "precious\n");
  const std::string out = dir.file("v.gmap");
  std::filesystem::create_symlink(victim, out + ".lock");
  EXPECT_THROW_MSG(OutputLock{out}, InputError, out + ".lock: the lock file is a symbolic link");
  EXPECT_EQ(readFile(victim), "precious\n");
  // A dangling link is refused too (O_CREAT would create its target).
  const std::string other = dir.file("w.gmap");
  std::filesystem::create_symlink(dir.file("created-through-the-link"), other + ".lock");
  EXPECT_THROW_MSG(OutputLock{other}, InputError, "the lock file is a symbolic link");
  EXPECT_FALSE(std::filesystem::exists(dir.file("created-through-the-link")));
}

// A link planted at the temporary file's name is removed, not written through: the target keeps its
// bytes and the output gets the new ones.
TEST(AtomicFileSet, APlantedTemporaryLinkIsNotWrittenThrough) {
  TempDir dir;
  const std::string victim = dir.write("victim.txt", "precious\n");
  const std::string out = dir.file("o.csv");
  std::filesystem::create_symlink(victim, out + ".tmp-" + std::to_string(::getpid()));
  graspmap::writeFileAtomic(out, "new\n");
  EXPECT_EQ(readFile(victim), "precious\n");
  EXPECT_EQ(readFile(out), "new\n");
  EXPECT_FALSE(std::filesystem::is_symlink(out));
}

// While a command runs (InputTracking), no output may be one of the files it read: by name, through a
// symbolic link or a hard link. Its own earlier output read back (OwnOutputRead) is not an input.
TEST(Files, AnOutputThatIsAnInputIsRefused) {
  TempDir dir;
  const std::string in = dir.write("m.gmap", "the map");
  std::filesystem::create_symlink(in, dir.file("link.gmap"));
  std::filesystem::create_hard_link(in, dir.file("hard.gmap"));
  {
    const graspmap::InputTracking tracking;
    EXPECT_EQ(readFile(in), "the map");
    for (const std::string& out : {in, dir.file("link.gmap"), dir.file("hard.gmap"), dir.file("./m.gmap")}) {
      EXPECT_THROW_MSG(graspmap::checkOutputFile(out), InputError,
                       out + ": the same file as the input " + in + ": refusing to overwrite an input");
      EXPECT_THROW_MSG(graspmap::writeFileAtomic(out, "csv"), InputError, "refusing to overwrite an input");
      AtomicFileSet set;
      EXPECT_THROW_MSG(set.add(out, "csv"), InputError, "refusing to overwrite an input");
    }
    EXPECT_EQ(readFile(in), "the map");
    graspmap::writeFileAtomic(dir.file("other.csv"), "csv");  // another file is fine
    const std::string own = dir.write("own.gmap", "old");
    {
      const graspmap::OwnOutputRead resume;
      EXPECT_EQ(readFile(own), "old");
    }
    graspmap::writeFileAtomic(own, "new");
    EXPECT_EQ(readFile(own), "new");
  }
  // Without tracking (the library from C++ or Python) a file read may be written again.
  EXPECT_EQ(readFile(in), "the map");
  graspmap::writeFileAtomic(in, "rewritten");
  EXPECT_EQ(readFile(in), "rewritten");
}

// A directory output is checked without being made: a refused run leaves no directory behind.
TEST(Files, CheckOutputDirectoryCreatesNothing) {
  TempDir dir;
  const std::string fresh = dir.file("a/b/c");
  EXPECT_NO_THROW(graspmap::checkOutputDirectory(fresh, {"study.csv"}));
  EXPECT_FALSE(std::filesystem::exists(dir.file("a")));
  const std::string file = dir.write("plain", "x");
  EXPECT_THROW_MSG(graspmap::checkOutputDirectory(file), InputError,
                   file + ": cannot create the directory: Not a directory");
  EXPECT_THROW_MSG(graspmap::checkOutputDirectory(file + "/sub/more"), InputError,
                   file + "/sub/more: cannot create the directory: Not a directory");
  std::filesystem::create_directories(dir.file("out/study.csv"));  // a file name taken by a directory
  EXPECT_THROW_MSG(graspmap::checkOutputDirectory(dir.file("out"), {"study.csv"}), InputError,
                   dir.file("out/study.csv") + ": Is a directory");
  EXPECT_THROW_MSG(graspmap::checkOutputDirectory(""), InputError, "'': empty output directory");
}

TEST(Files, FileNameProblemAcceptsPlainNamesOnly) {
  for (const char* ok : {"thumb", "index_2", ".hidden", "a.b", "caf\xc3\xa9", "-x"}) {
    EXPECT_EQ(graspmap::fileNameProblem(ok), "") << ok;
  }
  EXPECT_EQ(graspmap::fileNameProblem(std::string(200, 'n')), "");
  EXPECT_EQ(graspmap::fileNameProblem(""), "must not be empty");
  EXPECT_EQ(graspmap::fileNameProblem("../x"), "must not hold '/'");
  EXPECT_EQ(graspmap::fileNameProblem("/abs"), "must not hold '/'");
  EXPECT_EQ(graspmap::fileNameProblem(".."), "must not hold '..'");
  EXPECT_EQ(graspmap::fileNameProblem("a..b"), "must not hold '..'");
  EXPECT_EQ(graspmap::fileNameProblem(std::string("a\0b", 3)), "must not hold control characters");
  EXPECT_EQ(graspmap::fileNameProblem("a\x1b"), "must not hold control characters");
  EXPECT_EQ(graspmap::fileNameProblem(std::string(201, 'n')), "must be at most 200 bytes long");
}
