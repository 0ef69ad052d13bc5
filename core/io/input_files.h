// Reading deck files as hostile input: regular files only, and bounded work per deck.
//
// A deck from a supplier must not be able to hang the reader (a FIFO blocks in open(), a
// device never ends), exhaust memory (a sparse 30 GiB file, a "diamond" of includes that
// reads the same 20 MiB file hundreds of times) or overflow the 16-bit file index of a
// CardRef. Every reader opens its main file and includes through one InputBudget per deck,
// which enforces InputLimits (documented in the README, overridable on the command line).
#pragma once

#include <cstdint>
#include <filesystem>
#include <map>
#include <memory>
#include <string>
#include <utility>

#include "core/base/result.h"

namespace mw::io {

class MappedText;

struct InputLimits {
  // Files read for one deck, main file included, a file included twice counted twice.
  // At most 65,535: CardRef (deck.h) keeps the file index in 16 bits.
  std::uint32_t max_files = 10000;
  // Bytes of all those files together (8 GiB; the largest full-vehicle decks are ~2 GB).
  std::uint64_t max_total_bytes = std::uint64_t{8} << 30;
  // Times the same file (by identity) may be included. (Include nesting is bounded by each
  // reader: 32 levels in every format.)
  std::uint32_t max_repeats = 16;
};

inline constexpr std::uint32_t kMaxDeckFiles = 65535;

// "a directory", "a character device", "a FIFO (named pipe)", ... for a st_mode that is not a
// regular file's, as messages name it.
const char* file_kind_name(unsigned st_mode);

// Opens `path` without blocking (O_NONBLOCK, so a FIFO cannot hang us) and checks that it is
// a regular file once symbolic links are followed. Returns the descriptor (blocking again)
// and the file's size; kIo naming the file and what it is otherwise ("a FIFO", "a directory").
struct OpenedFile {
  int fd = -1;
  std::uint64_t size = 0;
  std::uint64_t device = 0, inode = 0;
};
Result<OpenedFile> open_regular_file(const std::filesystem::path& path);

// Fails (kParse, naming file and line) when the text ends its lines with a lone carriage
// return (classic Mac OS line ends), which no reader splits on. "\r\n" and "\r\r\n" are fine.
Status check_line_ends(std::string_view text, const std::filesystem::path& path);

class InputBudget {
 public:
  explicit InputBudget(InputLimits limits = {});

  const InputLimits& limits() const { return limits_; }
  std::uint32_t files() const { return files_; }
  std::uint64_t bytes() const { return bytes_; }

  // Counts one more file of `size` bytes (identity device/inode) against the limits; an Error
  // (kUnsupported) says which limit and how to raise it.
  Status admit(const std::filesystem::path& path, std::uint64_t size, std::uint64_t device, std::uint64_t inode);

  // Opens, admits and reads a whole regular file (bytes untouched), with its line ends checked.
  Result<std::string> read(const std::filesystem::path& path);
  // The same, left in a file mapping when it is at least `map_min_bytes` long (LS-DYNA's large
  // files, see SourceFile); `mapped` is set then and the returned text is empty.
  Result<std::string> read_or_map(const std::filesystem::path& path, std::size_t map_min_bytes,
                                  std::shared_ptr<MappedText>& mapped);

 private:
  InputLimits limits_;
  std::uint32_t files_ = 0;
  std::uint64_t bytes_ = 0;
  std::map<std::pair<std::uint64_t, std::uint64_t>, std::uint32_t> repeats_;
};

}  // namespace mw::io
