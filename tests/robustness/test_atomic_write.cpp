// Atomic outputs (issue 9): a writer killed mid-file leaves the old file intact and no partial
// new file at the path; a writer that fails cleans up its temporary.
#include "tests/robustness/helpers.hpp"
#include "workloads/io/atomic_file.hpp"

#include <gtest/gtest.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <thread>

namespace fs = std::filesystem;
using namespace spikenerf;

namespace {

std::string pattern(size_t n, char seed) {
  std::string s(n, '\0');
  for (size_t i = 0; i < n; ++i) s[i] = static_cast<char>(seed + (i * 131) % 251);
  return s;
}

std::vector<std::string> listing(const std::string& dir) {
  std::vector<std::string> v;
  for (const auto& e : fs::directory_iterator(dir)) v.push_back(e.path().filename().string());
  std::sort(v.begin(), v.end());
  return v;
}

}  // namespace

// A child writes a large file through write_file_atomic; the parent SIGKILLs it as soon as the
// temporary exists (the child is then writing or flushing it). The path must still hold the old
// bytes exactly, and the only other file is the child's partial temporary.
TEST(AtomicWrite, KillMidFileLeavesOldFileIntact) {
  const std::string dir = robust::temp_dir("atomic_kill");
  const std::string path = dir + "/out.bin";
  const std::string old_bytes = pattern(4096, 'a');
  write_file_atomic(path, old_bytes);

  bool caught = false;
  size_t tmp_size = 0, new_size = 0;
  std::string tmp;
  for (size_t size = size_t{64} << 20; size <= (size_t{512} << 20) && !caught; size *= 2) {
    const std::string new_bytes = pattern(size, 'A');  // allocated before fork: no malloc race
    new_size = size;
    const pid_t pid = ::fork();
    ASSERT_GE(pid, 0);
    if (pid == 0) {
      ::setpriority(PRIO_PROCESS, 0, 19);  // slow writer, so the parent surely sees it mid-file
      try {
        write_file_atomic(path, new_bytes);
      } catch (...) {
        ::_exit(2);
      }
      ::_exit(0);
    }
    tmp = fmt::format("{}.tmp.{}", path, pid);
    int status = 0;
    const auto t0 = std::chrono::steady_clock::now();
    while (std::chrono::steady_clock::now() - t0 < std::chrono::seconds(60)) {
      struct stat st {};
      if (::stat(tmp.c_str(), &st) == 0 && st.st_size > 0) {
        ::kill(pid, SIGKILL);
        ::waitpid(pid, &status, 0);
        // A writer that finished between the stat and the kill is a lost race: retry bigger.
        caught = WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL && ::stat(tmp.c_str(), &st) == 0;
        tmp_size = static_cast<size_t>(st.st_size);
        break;
      }
      if (::waitpid(pid, &status, WNOHANG) == pid) break;  // finished before we looked: retry bigger
      std::this_thread::sleep_for(std::chrono::microseconds(50));
    }
    if (!caught) {
      if (::waitpid(pid, &status, WNOHANG) == 0) {
        ::kill(pid, SIGKILL);
        ::waitpid(pid, &status, 0);
      }
      fs::remove(tmp);
      write_file_atomic(path, old_bytes);  // the child won the race; restore and try bigger
    }
  }
  ASSERT_TRUE(caught) << "never saw the writer mid-file";
  EXPECT_EQ(read_file(path), old_bytes) << "the path must still hold the old file, byte for byte";
  EXPECT_GT(tmp_size, 0u);
  EXPECT_LE(tmp_size, new_size);
  // Nothing but the old file and the killed writer's temporary (never renamed into place).
  EXPECT_EQ(listing(dir), (std::vector<std::string>{"out.bin", fs::path(tmp).filename().string()}));
  fs::remove_all(dir);
}

// A write error part-way (the file-size limit, EFBIG) throws spikenerf::Error, removes the
// temporary and leaves the old file untouched.
TEST(AtomicWrite, WriteErrorRemovesTemporary) {
  const std::string dir = robust::temp_dir("atomic_efbig");
  const std::string path = dir + "/out.bin";
  const std::string old_bytes = pattern(1000, 'x');
  write_file_atomic(path, old_bytes);
  const std::string new_bytes = pattern(size_t{1} << 20, 'y');
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    ::signal(SIGXFSZ, SIG_IGN);
    struct rlimit lim {
      65536, 65536
    };
    ::setrlimit(RLIMIT_FSIZE, &lim);
    try {
      write_file_atomic(path, new_bytes);
    } catch (const Error& e) {
      ::_exit(std::string(e.what()).find("write failed") != std::string::npos ? 0 : 3);
    } catch (...) {
      ::_exit(4);
    }
    ::_exit(5);  // the write must not succeed
  }
  int status = 0;
  ::waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 0) << "3: wrong message, 4: not a spikenerf::Error, 5: no error";
  EXPECT_EQ(read_file(path), old_bytes);
  EXPECT_EQ(listing(dir), std::vector<std::string>{"out.bin"});
  fs::remove_all(dir);
}

// A folder that does not exist: one error naming the temporary path, nothing created.
TEST(AtomicWrite, MissingFolderIsAnError) {
  const std::string dir = robust::temp_dir("atomic_nodir");
  const std::string msg = robust::error_of([&] { write_file_atomic(dir + "/no/such/out.bin", "x"); });
  EXPECT_NE(msg.find(dir + "/no/such/out.bin.tmp."), std::string::npos) << msg;
  EXPECT_TRUE(listing(dir).empty());
  fs::remove_all(dir);
}
