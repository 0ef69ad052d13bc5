// Recent files and the open dialog's directory listing (issue #16: "open and save decks (a file
// dialog and the command line), recent files") without ImGui.
//
// The recent list lives in $XDG_CONFIG_HOME/meshwright/recent (else $HOME/.config/meshwright/
// recent): one absolute path a line, newest first, at most kMaxRecent. The file is hostile
// input (another program may write it): only a regular file is read, at most kMaxRecentBytes
// of it; a line that is not an absolute path, is longer than kMaxRecentPath, or holds a control
// character is ignored, as are duplicates; nothing in it is ever run or opened without the user
// choosing it. Written atomically (a temporary, then a rename).
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "core/base/result.h"

namespace mw::editor {

inline constexpr std::size_t kMaxRecent = 10;
inline constexpr std::size_t kMaxRecentBytes = 64 * 1024;
inline constexpr std::size_t kMaxRecentPath = 4096;
inline constexpr std::size_t kMaxDirectoryEntries = 5000;

// The recent list's file; empty when neither XDG_CONFIG_HOME (absolute) nor HOME is set.
std::filesystem::path recent_files_path();

// The list in `file` (missing, unreadable or not a regular file: empty). Never throws.
std::vector<std::string> read_recent(const std::filesystem::path& file);
// `path` (made absolute) first, duplicates removed, at most kMaxRecent; unchanged for a path
// that read_recent would ignore.
std::vector<std::string> add_recent(std::vector<std::string> list, const std::string& path);
// Writes the list (creating the folder); kIo naming the file on failure.
Status write_recent(const std::filesystem::path& file, const std::vector<std::string>& list);

// One entry of a directory: folders first, then files, each by name.
struct DirEntry {
  std::string name;
  bool directory = false;
  bool deck = false;  // a deck's extension (io::format_from_extension)
  std::uintmax_t size = 0;
};
struct DirListing {
  std::filesystem::path dir;  // absolute, normalized
  std::vector<DirEntry> entries;
  bool truncated = false;     // more than kMaxDirectoryEntries
};
// The entries of `dir` ("." and ".." left out; names starting with "." unless `hidden`; names
// with control characters left out). kIo naming the folder when it cannot be read.
Result<DirListing> list_directory(const std::filesystem::path& dir, bool hidden = false);

}  // namespace mw::editor
