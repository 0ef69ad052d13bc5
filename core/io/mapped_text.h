// A deck file's text kept in a read-only file mapping instead of process memory, for the
// large files of a deck (see DeckSource in deck.h and bench/README.md for why).
//
// Safety against the file changing underneath: a mapping is private and read-only, and a
// process-wide SIGBUS handler turns a page lost to truncation into a page of zeros (and
// marks the mapping), so reading it never crashes. seal(), when the reader is done, checks
// that size and mtime (fstat of the descriptor kept open) did not change while it read.
// Whoever uses the text for output calls verify() first: it checks the size and compares a
// content hash with the one seal() took, and reports a changed file as
// ErrorCode::kChangedOnDisk. A file replaced by rename (the usual way editors and
// Meshwright save) keeps the mapped inode and its bytes, so that is no change.
#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>
#include <string_view>
#include <vector>

#include "core/base/result.h"

namespace mw::io {

// A byte range [begin, end) of a text and its range_hash().
struct HashedRange {
  std::uint64_t begin = 0;
  std::uint64_t end = 0;
  std::uint64_t hash = 0;
};

// Hash of text[begin, end) (not cryptographic: it tells changed bytes from those read).
std::uint64_t range_hash(std::string_view text, std::uint64_t begin, std::uint64_t end);

class MappedText {
 public:
  // Maps the whole file read-only, pages populated. kIo when it cannot be opened or mapped;
  // an empty file gives an empty view. Call seal() once the text has been read.
  static Result<std::shared_ptr<MappedText>> open(const std::filesystem::path& path);
  // The same for a file already opened and vetted (open_regular_file): takes `fd` (closed by
  // the object, or on error), so the file mapped is the one vetted, not whatever the name
  // names by now. `path` only for messages and checks.
  static Result<std::shared_ptr<MappedText>> adopt(int fd, const std::filesystem::path& path);
  ~MappedText();
  MappedText(const MappedText&) = delete;
  MappedText& operator=(const MappedText&) = delete;

  // The file's bytes as mapped. Valid while this object lives; reading it is always safe,
  // but after the file changed the bytes may differ from those read (verify()).
  std::string_view view() const { return {data_, size_}; }
  const std::filesystem::path& path() const { return path_; }

  // Takes the content hash and checks the file did not change since open(); then gives the
  // mapping's pages back to the page cache (they stay cached and come back on the next
  // read, but no longer count as this process's resident memory). kChangedOnDisk when the
  // file changed while it was read. Thread-safe against readers of view(); call once.
  //
  // `hashed`: ranges of the text the reader already hashed with range_hash() while it had
  // them in cache (the node and shell chunks, most of a deck), disjoint, in any order; seal()
  // hashes the rest. verify() hashes the same partition again.
  Status seal(std::vector<HashedRange> hashed = {});
  // kChangedOnDisk (naming the file and what differs) unless the file still holds the bytes
  // seal() hashed (a new mtime alone is no change). Reads the whole text (the page cache or
  // the disk). Thread-safe.
  Status verify() const;
  // Gives the pages back to the page cache again (after a verify() or a write).
  void release_pages() const;

 private:
  MappedText() = default;
  // Truncation mark, size and (with_mtime) mtime against those at open().
  Status check_file(const char* when, bool with_mtime) const;

  std::filesystem::path path_;
  int fd_ = -1;
  const char* data_ = nullptr;
  std::size_t size_ = 0;
  std::size_t map_size_ = 0;  // size_ rounded up to whole pages (0: nothing mapped)
  int slot_ = -1;             // in the SIGBUS registry
  std::int64_t mtime_ns_ = 0;
  std::uint64_t hash_ = 0;
  std::vector<std::uint64_t> partition_;  // ends of the hashed ranges, in order
  bool sealed_ = false;
};

}  // namespace mw::io
