// Writing output files safely: decks, reports and pictures alike.
//
// A command's outputs are staged first and replace their targets together:
// - every target is checked before anything is written: a regular file or nothing (devices,
//   FIFOs, sockets and directories are refused), reached through symbolic links as cp and
//   editors do, never a file the command read (unless WritePolicy::in_place), never a
//   read-only file (unless WritePolicy::force);
// - each file's bytes go to an unnamed temporary in its target's folder (O_TMPFILE; a named
//   one created exclusively with an unpredictable name where the file system has no
//   O_TMPFILE), synced to disk;
// - commit() names the temporaries, keeps a hard link to every old target, renames all new
//   files over their targets and, when one rename fails, puts every old file back. A batch
//   destroyed without commit() leaves every target untouched and no temporary behind.
// Named temporaries are removed on SIGINT, SIGTERM and SIGHUP too (a process-wide handler,
// installed on first use, that then re-raises the signal); an unnamed one vanishes with the
// process whatever kills it, so even SIGKILL while writing leaves nothing behind.
// An existing target keeps its permission bits (and owner, where the process may set it).
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "core/base/result.h"

namespace mw::io {

// The identity of a file (device and inode): two paths name the same file when these match.
struct FileId {
  std::uint64_t device = 0;
  std::uint64_t inode = 0;
  bool operator==(const FileId&) const = default;
};
// Identity of the file `path` names, symbolic links followed; nullopt when there is none.
std::optional<FileId> file_id(const std::filesystem::path& path);

struct WritePolicy {
  bool in_place = false;  // may replace a file the command read (`--in-place`)
  bool force = false;     // may replace a read-only file (`--force`)
  // May create a missing output folder (the command line's `--mkdir`/`-p`; without it a
  // missing folder is an error, as for cp). write_deck always creates the subfolders of
  // includes below the main output's folder.
  bool make_folders = true;
  std::vector<FileId> inputs{};  // the files the command read; never replaced unless in_place
};

class OutputBatch {
 public:
  explicit OutputBatch(WritePolicy policy = {});
  ~OutputBatch();  // without commit(): removes every temporary, targets untouched
  OutputBatch(const OutputBatch&) = delete;
  OutputBatch& operator=(const OutputBatch&) = delete;

  // Where `target` would be written: itself, or the file its symbolic links lead to. An error
  // (kIo / kInvalidArgument) when it may not be written under the policy; nothing is created.
  Result<std::filesystem::path> check_target(const std::filesystem::path& target) const;

  // Checks `target`, creates its missing folders and writes `chunks` to a synced temporary
  // beside it. Nothing is replaced yet. The same target twice is an error.
  Status stage(const std::filesystem::path& target, std::span<const std::string_view> chunks);
  Status stage(const std::filesystem::path& target, std::string_view text);

  // stage() in pieces, for text made while it is written (export_deck): open_stage() checks
  // `target` and opens its temporary; append() writes the next bytes to it and starts the disk
  // write of what it holds so far, so the sync at the end waits for the last piece only;
  // finish_stage() syncs it. One streamed stage at a time; after an error the stage is dropped
  // (the batch writes nothing of it) and append() / finish_stage() repeat the error.
  Status open_stage(const std::filesystem::path& target);
  Status append(std::string_view text);
  Status finish_stage();

  // Replaces every target with its staged file, all or none. `before_rename`, when given, runs
  // after every temporary is named and before the first rename; an error from it abandons the
  // batch (write_deck checks there that mapped sources held still).
  Status commit(const std::function<Status()>& before_rename = {});

  // The final targets (symbolic links resolved), in staging order.
  std::vector<std::filesystem::path> targets() const;

 private:
  struct Staged;
  void discard();
  Status drop_streamed(Error e);
  WritePolicy policy_;
  std::vector<Staged> staged_;
  bool streaming_ = false;     // staged_.back() is open for append()
  std::optional<Error> stream_error_;  // the error that dropped the streamed stage
  bool committed_ = false;
};

// Puts the handler that removes named temporaries on SIGINT/SIGTERM/SIGHUP (installed on
// first use) in front again, for a process that installed handlers of its own afterwards (a
// test framework, a window toolkit); the handlers found are called after it, as before.
void reinstall_temporary_cleanup_handlers();

// One file written through a batch of its own.
Status write_output_file(const std::filesystem::path& path, std::string_view text, const WritePolicy& policy = {});

}  // namespace mw::io
