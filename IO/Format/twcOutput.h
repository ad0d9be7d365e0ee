// SPDX-License-Identifier: BSD-3-Clause
// Outputs that are complete or absent. A file is written where nobody sees
// it and renamed over its target only when every byte is on disk; a folder
// of frames is written beside its target and swapped in whole. Every write is
// checked: a full disk is an error in words, and the earlier output stays.
#ifndef twcOutput_h
#define twcOutput_h

#include "twcSequence.h" // twc::Error

#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace twc
{

/// Writes to `path` through a file with no name in the same folder
/// (O_TMPFILE: a process killed mid-write leaves nothing behind), named and
/// renamed over `path` once written and synced. Where the file system has no
/// unnamed files, a hidden temporary name is used and removed on failure.
/// Throws twc::Error in words (the folder missing, the disk full...).
void writeFileAtomically(const std::string& path, const std::vector<std::uint8_t>& bytes);

/// The same, written a piece at a time (a streaming encoder's segments):
/// nothing shows under `path` until commit(); destroyed without commit(),
/// it leaves nothing behind. Every write is checked.
class AtomicFile
{
public:
  explicit AtomicFile(const std::string& path);
  ~AtomicFile();
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;
  void write(const std::uint8_t* data, std::size_t size);
  void write(const std::vector<std::uint8_t>& bytes);
  /// Overwrites bytes already written (a header completed at the end).
  void writeAt(std::uint64_t offset, const std::uint8_t* data, std::size_t size);
  /// The bytes written so far.
  std::uint64_t size() const;
  void commit();

private:
  struct Internal;
  std::unique_ptr<Internal> I;
};

/// The folder that `path` is to be written into, which must exist: TWC, like
/// cp and VTK's writers, does not create folders that were not asked for.
std::filesystem::path outputFolderOf(const std::string& path);

// --- Interruption ------------------------------------------------------------

/// Thrown when a write stops because the program was asked to (SIGINT,
/// SIGTERM): its temporary files are removed on the way out.
class Interrupted : public Error
{
public:
  explicit Interrupted(int signal);
  int signal() const { return Signal; }

private:
  int Signal;
};

/// For a signal handler: asks the writes in progress to stop (they poll
/// between files, remove what they wrote and throw Interrupted). Returns
/// whether any write was in progress; if none was, there is nothing to clean
/// and the handler may end the program at once. Async-signal-safe.
bool requestInterrupt(int signal) noexcept;

/// Throws Interrupted if requestInterrupt was called.
void throwIfInterrupted();
/// The signal requestInterrupt was called with, or 0: a program whose writes
/// held a signal until they were complete ends by it afterwards.
int interruptRequested() noexcept;

/// A folder of files (a decoded series) written under a hidden name beside
/// its target and moved into place by commit(); destroyed without commit(),
/// it removes what it holds. While it lives, requestInterrupt() reports a
/// write in progress.
class StagingFolder
{
public:
  /// `target` is the folder of frames to replace (it may not exist yet);
  /// `ours` tells the names of files that an earlier run wrote there, which
  /// commit() may replace: a folder holding any other file is refused, so
  /// that nobody's files are lost.
  StagingFolder(const std::filesystem::path& target,
    const std::function<bool(const std::string& name)>& ours);
  ~StagingFolder();
  StagingFolder(const StagingFolder&) = delete;
  StagingFolder& operator=(const StagingFolder&) = delete;

  /// Where the new frames go; commit() moves it to the target.
  const std::filesystem::path& folder() const { return Staged; }
  /// A place beside folder() for one more file (the collection), moved to
  /// `file` by commit() after the folder.
  std::filesystem::path stageFile(const std::filesystem::path& file);
  /// Swaps the new folder in (atomically where the system can exchange two
  /// names, Linux renameat2), then renames the staged files over theirs, and
  /// removes the earlier frames.
  void commit();

private:
  std::filesystem::path Target;
  std::filesystem::path Root;   ///< hidden, beside the target: .NAME.partial-PID
  std::filesystem::path Staged; ///< Root / NAME
  std::vector<std::pair<std::filesystem::path, std::filesystem::path>> Files; ///< staged, final
};

} // namespace twc

#endif
