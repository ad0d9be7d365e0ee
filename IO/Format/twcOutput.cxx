// SPDX-License-Identifier: BSD-3-Clause
#include "twcOutput.h"

#include <atomic>
#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <memory>
#include <string>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

namespace twc
{
namespace fs = std::filesystem;

namespace
{
/// The signal that asked the writes to stop (0: none), and how many writes
/// that have something to clean up are in progress. Both are read in a
/// signal handler, hence sig_atomic_t and a lock-free atomic.
volatile std::sig_atomic_t RequestedSignal = 0;
std::atomic<int> ActiveWrites{ 0 };
static_assert(std::atomic<int>::is_always_lock_free, "a signal handler reads ActiveWrites");

/// Marks a write with something to clean up while it lives.
struct ActiveWrite
{
  ActiveWrite() { ++ActiveWrites; }
  ~ActiveWrite() { --ActiveWrites; }
  ActiveWrite(const ActiveWrite&) = delete;
  ActiveWrite& operator=(const ActiveWrite&) = delete;
};

std::string why(int error)
{
  return error == ENOSPC ? "the disk is full" : std::strerror(error);
}


mode_t currentUmask()
{
  const mode_t m = ::umask(0);
  ::umask(m);
  return m;
}

/// A hidden name beside `target` that does not exist yet.
std::string hiddenNameBeside(const fs::path& target, const char* what)
{
  static std::atomic<unsigned> counter{ 0 };
  const fs::path dir = target.has_parent_path() ? target.parent_path() : fs::path(".");
  for (;;)
  {
    const fs::path p = dir /
      ("." + target.filename().string() + "." + what + "-" + std::to_string(::getpid()) + "-" +
        std::to_string(counter++));
    std::error_code ec;
    if (!fs::exists(fs::symlink_status(p, ec)))
    {
      return p.string();
    }
  }
}
} // namespace

fs::path outputFolderOf(const std::string& path)
{
  const fs::path target(path);
  const fs::path dir = target.has_parent_path() ? target.parent_path() : fs::path(".");
  std::error_code ec;
  if (!fs::exists(dir, ec))
  {
    throw Error("Cannot write '" + path + "': the folder '" + dir.string() +
      "' does not exist (create it first).");
  }
  if (!fs::is_directory(dir, ec))
  {
    throw Error("Cannot write '" + path + "': '" + dir.string() + "' is not a folder.");
  }
  return dir;
}

struct AtomicFile::Internal
{
  std::string Path;
  fs::path Target;
  int Fd = -1;
  bool Unnamed = false;
  std::string Temporary;
  std::unique_ptr<ActiveWrite> Active;
  std::uint64_t Size = 0;

  /// Closes and removes what was written; the error to throw.
  Error fail(const std::string& reason)
  {
    if (Fd >= 0)
      ::close(Fd);
    Fd = -1;
    if (!Temporary.empty())
      ::unlink(Temporary.c_str());
    Temporary.clear();
    return Error("Cannot write '" + Path + "': " + reason + "; the file was left as it was.");
  }
};

AtomicFile::AtomicFile(const std::string& path)
  : I(new Internal)
{
  I->Path = path;
  I->Target = fs::path(path);
  const fs::path dir = outputFolderOf(path);
  std::error_code ec;
  if (fs::is_directory(I->Target, ec))
  {
    throw Error("Cannot write '" + path + "': it is a folder.");
  }
  // An unnamed file vanishes with the process that made it: a kill at any
  // point before it is named leaves nothing. mkstemp where the file system
  // has no O_TMPFILE.
  I->Fd = ::open(dir.c_str(), O_TMPFILE | O_RDWR | O_CLOEXEC, 0644);
  I->Unnamed = I->Fd >= 0;
  if (!I->Unnamed)
  {
    I->Active = std::make_unique<ActiveWrite>();
    I->Temporary = (dir / ("." + I->Target.filename().string() + ".XXXXXX")).string();
    I->Fd = ::mkstemp(I->Temporary.data());
    if (I->Fd < 0)
    {
      I->Temporary.clear();
      throw Error("Cannot create a file in '" + dir.string() + "': " + why(errno) + ".");
    }
    ::fchmod(I->Fd, 0644 & ~currentUmask()); // mkstemp makes 0600; O_TMPFILE got 0644 less umask
  }
}

AtomicFile::~AtomicFile()
{
  if (I->Fd >= 0)
    I->fail("abandoned");
}

void AtomicFile::write(const std::uint8_t* data, std::size_t size)
{
  if (I->Fd < 0)
    throw Error("Cannot write '" + I->Path + "': the file was closed.");
  std::size_t done = 0;
  while (done < size)
  {
    const ssize_t n = ::write(I->Fd, data + done, size - done);
    if (n < 0 && errno == EINTR)
      continue;
    if (n <= 0)
      throw I->fail(why(n < 0 ? errno : ENOSPC));
    done += static_cast<std::size_t>(n);
  }
  I->Size += size;
}

void AtomicFile::write(const std::vector<std::uint8_t>& bytes)
{
  write(bytes.data(), bytes.size());
}

void AtomicFile::writeAt(std::uint64_t offset, const std::uint8_t* data, std::size_t size)
{
  if (I->Fd < 0)
    throw Error("Cannot write '" + I->Path + "': the file was closed.");
  std::size_t done = 0;
  while (done < size)
  {
    const ssize_t n = ::pwrite(I->Fd, data + done, size - done, static_cast<off_t>(offset + done));
    if (n < 0 && errno == EINTR)
      continue;
    if (n <= 0)
      throw I->fail(why(n < 0 ? errno : ENOSPC));
    done += static_cast<std::size_t>(n);
  }
}

std::uint64_t AtomicFile::size() const
{
  return I->Size;
}

void AtomicFile::commit()
{
  if (I->Fd < 0)
    throw Error("Cannot write '" + I->Path + "': the file was closed.");
  if (::fsync(I->Fd) != 0)
  {
    throw I->fail(why(errno));
  }
  if (RequestedSignal)
  {
    throw I->fail("interrupted");
  }
  if (I->Unnamed)
  {
    // Name it (linkat cannot replace a file), then rename over the target;
    // a signal in between is held until the rename is done, so that the
    // hidden name never outlives the program.
    I->Active = std::make_unique<ActiveWrite>();
    const std::string self = "/proc/self/fd/" + std::to_string(I->Fd);
    for (;;)
    {
      I->Temporary = hiddenNameBeside(I->Target, "new");
      if (::linkat(AT_FDCWD, self.c_str(), AT_FDCWD, I->Temporary.c_str(), AT_SYMLINK_FOLLOW) == 0)
        break;
      if (errno != EEXIST)
      {
        const int e = errno;
        I->Temporary.clear();
        throw I->fail(why(e));
      }
    }
  }
  if (::close(I->Fd) != 0)
  {
    I->Fd = -1;
    throw I->fail(why(errno));
  }
  I->Fd = -1;
  if (::rename(I->Temporary.c_str(), I->Target.c_str()) != 0)
  {
    const int e = errno;
    throw I->fail(why(e));
  }
  I->Temporary.clear();
  I->Active.reset();
}

void writeFileAtomically(const std::string& path, const std::vector<std::uint8_t>& bytes)
{
  AtomicFile file(path);
  file.write(bytes);
  file.commit();
}

// --- Interruption ------------------------------------------------------------

Interrupted::Interrupted(int signal)
  : Error(std::string("Interrupted by ") + (signal == SIGINT ? "SIGINT" : signal == SIGTERM ? "SIGTERM" : "a signal") +
      ": the output was left as it was.")
  , Signal(signal)
{
}

bool requestInterrupt(int signal) noexcept
{
  RequestedSignal = signal;
  return ActiveWrites.load() > 0;
}

int interruptRequested() noexcept
{
  return RequestedSignal;
}

void throwIfInterrupted()
{
  if (RequestedSignal)
  {
    throw Interrupted(RequestedSignal);
  }
}

// --- StagingFolder ------------------------------------------------------------

namespace
{
/// Removes the staging folders that runs killed before they could clean up
/// left beside `target`: .NAME.partial-PID whose process no longer exists.
void removeAbandonedStaging(const fs::path& target)
{
  const fs::path dir = target.has_parent_path() ? target.parent_path() : fs::path(".");
  const std::string prefix = "." + target.filename().string() + ".partial-";
  std::error_code ec;
  for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec))
  {
    const std::string name = it->path().filename().string();
    if (name.compare(0, prefix.size(), prefix) != 0 || !it->is_directory(ec))
      continue;
    const std::string digits = name.substr(prefix.size());
    if (digits.empty() || digits.find_first_not_of("0123456789") != std::string::npos ||
      digits.size() > 9)
      continue;
    const pid_t pid = static_cast<pid_t>(std::stol(digits));
    if (pid != ::getpid() && ::kill(pid, 0) != 0 && errno == ESRCH)
    {
      std::error_code ignored;
      fs::remove_all(it->path(), ignored);
    }
  }
}
} // namespace

StagingFolder::StagingFolder(
  const fs::path& target, const std::function<bool(const std::string& name)>& ours)
  : Target(target)
{
  outputFolderOf(target.string());
  std::error_code ec;
  const fs::file_status st = fs::symlink_status(target, ec);
  if (fs::exists(st))
  {
    if (!fs::is_directory(st))
    {
      throw Error("Cannot write the frames into '" + target.string() + "': it is a file, not a folder.");
    }
    for (fs::directory_iterator it(target, ec), end; !ec && it != end; it.increment(ec))
    {
      const std::string name = it->path().filename().string();
      if (!it->is_regular_file(ec) || !ours(name))
      {
        throw Error("The folder '" + target.string() + "' holds '" + name +
          "', which an earlier decode did not write: the new frames would replace the folder, so "
          "choose another output name or move that file away.");
      }
    }
    if (ec)
    {
      throw Error("Cannot read the folder '" + target.string() + "': " + ec.message() + ".");
    }
  }
  removeAbandonedStaging(target);
  Root = fs::path(target).replace_filename(
    "." + target.filename().string() + ".partial-" + std::to_string(::getpid()));
  ++ActiveWrites;
  fs::remove_all(Root, ec);
  if (!fs::create_directory(Root, ec) || !fs::create_directory(Root / target.filename(), ec))
  {
    --ActiveWrites;
    fs::remove_all(Root, ec);
    throw Error("Cannot create a folder beside '" + target.string() + "': " + ec.message() + ".");
  }
  Staged = Root / target.filename();
}

StagingFolder::~StagingFolder()
{
  std::error_code ignored;
  fs::remove_all(Root, ignored);
  --ActiveWrites;
}

fs::path StagingFolder::stageFile(const fs::path& file)
{
  const fs::path staged = Root / ("file-" + std::to_string(Files.size()) + "-" + file.filename().string());
  Files.emplace_back(staged, file);
  return staged;
}

void StagingFolder::commit()
{
  throwIfInterrupted();
  std::error_code ec;
  const bool replacing = fs::is_directory(fs::symlink_status(Target, ec));
  if (replacing)
  {
    // One step where the kernel can exchange two names: the target is at
    // every instant either the old frames or the new ones.
    if (::renameat2(AT_FDCWD, Staged.c_str(), AT_FDCWD, Target.c_str(), RENAME_EXCHANGE) != 0)
    {
      const fs::path old = Root / "earlier";
      if (::rename(Target.c_str(), old.c_str()) != 0)
      {
        throw Error("Cannot replace the folder '" + Target.string() + "': " + why(errno) + ".");
      }
      if (::rename(Staged.c_str(), Target.c_str()) != 0)
      {
        const int e = errno;
        ::rename(old.c_str(), Target.c_str()); // put the earlier frames back
        throw Error("Cannot replace the folder '" + Target.string() + "': " + why(e) + ".");
      }
    }
  }
  else if (::rename(Staged.c_str(), Target.c_str()) != 0)
  {
    throw Error("Cannot create the folder '" + Target.string() + "': " + why(errno) + ".");
  }
  for (const auto& f : Files)
  {
    if (::rename(f.first.c_str(), f.second.c_str()) != 0)
    {
      throw Error("Cannot write '" + f.second.string() + "': " + why(errno) + ".");
    }
  }
  // What is left under Root (the earlier frames) goes with the destructor.
}

} // namespace twc
