// Internal to core/edit's journal (journal.h): the file framing that both the writer
// (journal.cpp: create, open_append) and the reader (journal_read.cpp) need. The functions are
// defined in journal_read.cpp. Format: docs/journal.md.
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <span>
#include <string>

#include "core/base/result.h"
#include "core/edit/journal.h"
#include "core/io/deck_io.h"

namespace mw::edit::detail {

constexpr std::uint8_t kMagic[8] = {'M', 'W', 'J', 'R', 'N', 'L', '\r', '\n'};
constexpr std::uint32_t kVersion = 1;
constexpr std::uint64_t kHeaderFixedBytes = 40;  // magic .. reserved, before the file entries
constexpr std::uint64_t kFileEntryBytes = 16;
constexpr std::uint64_t kRecordHeadBytes = 24;   // index, payload length, kind, 7 zero bytes
constexpr std::uint64_t kRecordTailBytes = 8;    // checksum
constexpr std::uint64_t kRecordMinBytes = kRecordHeadBytes + kRecordTailBytes;
constexpr std::uint32_t kMaxFiles = io::kMaxDeckFiles;

inline std::uint64_t header_bytes_for(std::uint64_t files) { return kHeaderFixedBytes + kFileEntryBytes * files + 8; }

// kIo naming `path`: "what: strerror(err)".
Error io_error(const std::filesystem::path& path, const std::string& what, int err);

// Opens the journal at `path` (O_RDONLY or O_RDWR in `flags`) without following a link or
// blocking on a FIFO; kIo when it is no regular file or cannot be opened.
Result<int> open_journal_fd(const std::filesystem::path& path, int flags);

struct Header {
  DeckFingerprint fp;
  std::uint64_t bytes = 0;
  std::uint64_t checksum = 0;  // seeds every record's checksum
};

struct Walked {
  Header header;
  JournalSummary summary;
};

using RecordVisitor = std::function<Status(std::uint64_t index, std::uint64_t offset, RecordKind kind,
                                           std::span<const std::uint8_t> payload)>;

// Reads the header and every record of an open journal; `visit` (may be empty) sees each
// committed record's payload. `expected`, when given, must equal the header's fingerprint
// (kChangedOnDisk otherwise, before any record is read). A torn tail is reported in the summary;
// a corrupt record followed by a valid one is kParse.
Result<Walked> walk(int fd, const std::filesystem::path& path, const DeckFingerprint* expected,
                    const RecordVisitor& visit);

}  // namespace mw::edit::detail
