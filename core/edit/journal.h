// The crash-safe edit journal (issue #14): every step the Document takes (an applied edit, an
// undo, a redo) is appended to a file beside the deck, DECK + ".mwjournal", and made durable
// (fdatasync) before the step counts as done. After a crash, reopening the deck finds the
// journal, checks that it was written for exactly these deck bytes (a fingerprint in its
// header) and replays the steps through the Document, so that positions, flags and the undo
// history come back bit for bit. The on-disk format is docs/journal.md.
//
// A journal is hostile input: every count and length is checked against the bytes that are
// there and against the deck's node and shell counts before anything is allocated, and reading
// any file ends (no loop depends on a value read from it without a bound).
//
// Flow (DocumentJournal below does all of it as the Document's observer):
//   open deck -> probe_recovery(deck) -> (user agrees) replay(doc, journal, fingerprint)
//             -> Journal::open_append(journal, fingerprint)   (keeps the records, drops a torn tail)
//   or        -> Journal::create(journal, fingerprint)        (starts empty, replacing an old one)
//   each step -> journal.append(RecordKind::kApply / kUndo / kRedo, edit)
//   save      -> after the atomic rename succeeded: journal.on_saved(new path, new fingerprint)
//
// In code:
//   Result<Document> doc = Document::open(deck_path);
//   RecoveryProbe p = probe_recovery(doc->deck());
//   auto journal = p.state == RecoveryProbe::State::kRecoverable && user_agrees
//                      ? DocumentJournal::recover(*doc) : DocumentJournal::start(*doc);
//   ... doc->apply(edit) ... doc->save(out) ...   // journaled, cleared after the save
//
// Not thread-safe: one Journal is driven by one thread (the Document's).
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "core/base/result.h"
#include "core/edit/document.h"
#include "core/edit/edit.h"
#include "core/io/deck.h"

namespace mw::edit {

// What identifies a deck as it was opened: its node and shell counts and, for the main file
// and each include in read order, the size and XXH3-64 hash of its bytes.
struct FileFingerprint {
  std::uint64_t size = 0;
  std::uint64_t hash = 0;  // XXH3_64bits of the file's bytes, seed 0
  bool operator==(const FileFingerprint&) const = default;
};

struct DeckFingerprint {
  std::uint64_t node_count = 0;
  std::uint64_t shell_count = 0;
  std::vector<FileFingerprint> files;  // files[0] = the main file
  bool operator==(const DeckFingerprint&) const = default;
};

// Fingerprint of a deck from its source text in memory (owned or mapped). Counts come from the
// card lists (parallel to the model's nodes and shells). Hashes at memory speed (~10 GB/s).
DeckFingerprint fingerprint(const io::DeckSource& source);
// The same from the files on disk at source.files[i].path (what a saved deck now holds);
// kIo naming the file when one cannot be read.
Result<DeckFingerprint> fingerprint_on_disk(const io::DeckSource& source);
// "3 files, 120000 nodes, 118000 shells, main file 1234567 bytes" (for messages).
std::string describe(const DeckFingerprint& fp);
// How `journal` differs from `deck` in words ("the main file has 1234 bytes now, 1200 when the
// journal was written"); empty when equal.
std::string fingerprint_difference(const DeckFingerprint& journal, const DeckFingerprint& deck);

// The journal beside a deck: DECK + ".mwjournal" (car.k -> car.k.mwjournal).
std::filesystem::path journal_path_for(const std::filesystem::path& deck_path);

// kBase: only as record 0 of a journal started after a save: the document state the saved deck
// does not hold (exact bits of moved nodes, node and shell flags: selections, locks, deleted
// shells; named sets), with the session's node and shell counts (docs/journal.md).
enum class RecordKind : std::uint8_t { kApply = 1, kUndo = 2, kRedo = 3, kBase = 4 };
const char* record_kind_name(RecordKind k);  // "apply", "undo", "redo", "base"

// An open journal, appending. Move-only; closes its file when destroyed (the file stays).
class Journal {
 public:
  // Starts an empty journal at `path` for the deck `fp`, replacing any file there atomically
  // (written beside as PATH.tmp, fsynced, renamed, the folder fsynced). kIo when the folder is
  // not writable (pass another path: the deck's folder may be read-only), or when the journal
  // there is held by another open Journal (an advisory flock, held while a Journal is open, so
  // two sessions never append to one journal).
  static Result<Journal> create(const std::filesystem::path& path, const DeckFingerprint& fp);
  // Opens an existing journal to append to it: checks the header and every record, truncates a
  // torn last record away (fsynced), and positions at the end. Errors as read_journal's (a
  // fingerprint mismatch is kChangedOnDisk, a corrupt record in the middle kParse); kIo when
  // another open Journal holds it.
  static Result<Journal> open_append(const std::filesystem::path& path, const DeckFingerprint& fp);

  Journal(Journal&& other) noexcept;
  Journal& operator=(Journal&& other) noexcept;
  Journal(const Journal&) = delete;
  Journal& operator=(const Journal&) = delete;
  ~Journal();

  // Appends one step and returns once it is on disk (one write, then fdatasync: the file's size
  // is flushed with the data, other metadata is not needed to read it back). `e` is the edit the
  // step applied (for undo/redo: the edit the history applied, i.e. the inverse for an undo;
  // recovery checks it against the model; an empty edit there is allowed and not checked).
  // On an error (disk full, I/O) the file is truncated back to its last whole record when
  // possible and the step must be treated as not journaled.
  Status append(RecordKind kind, const Edit& e);
  // Drops every record (truncate to the header, fsynced); the fingerprint stays.
  Status clear();
  // After a save, once the saved deck's atomic rename succeeded: removes this journal's file and
  // starts a fresh one at `new_path` (journal_path_for(saved deck), or an explicit path) for the
  // saved deck's fingerprint. `base`, when given and not empty (or when the session's counts
  // differ from the saved deck's), is written as record 0 (RecordKind::kBase) with the session's
  // node and shell counts. On an error the old journal is left as it was.
  Status on_saved(const std::filesystem::path& new_path, const DeckFingerprint& saved, const Edit* base = nullptr,
                  std::uint64_t session_nodes = 0, std::uint64_t session_shells = 0);

  const std::filesystem::path& path() const { return path_; }
  const DeckFingerprint& deck() const { return fp_; }
  std::uint64_t records() const { return records_; }  // committed records in the file
  std::uint64_t file_bytes() const { return end_; }    // bytes of the file (header + records)

 private:
  Journal() = default;
  void close_fd();
  Status append_record(RecordKind kind, const Edit& e, const std::uint64_t* base_counts);
  static Result<Journal> create_impl(const std::filesystem::path& path, const DeckFingerprint& fp, bool check_lock);

  int fd_ = -1;
  std::filesystem::path path_;
  DeckFingerprint fp_;
  std::uint64_t seed_ = 0;  // the header's checksum, seeding every record's checksum
  std::uint64_t records_ = 0;
  std::uint64_t end_ = 0;  // offset of the next record
  bool broken_ = false;  // an append failed in a way that leaves the file's state unknown
};

struct RecoveredStep {
  RecordKind kind = RecordKind::kApply;
  Edit edit;
};

struct Recovered {
  std::vector<RecoveredStep> steps;  // the committed records, in order
  bool torn_tail_dropped = false;    // an incomplete last record was found and ignored
  std::uint64_t torn_bytes = 0;      // its bytes (0 when none)
  std::uint64_t committed() const { return steps.size(); }
};

// What a journal holds, without decoding edits (checksums are checked): fast.
struct JournalSummary {
  DeckFingerprint deck;              // as the header states it
  std::uint64_t records = 0;         // committed records
  std::uint64_t apply = 0, undo = 0, redo = 0;  // steps (a base record is none of them)
  std::uint64_t steps() const { return apply + undo + redo; }
  bool torn_tail_dropped = false;
  std::uint64_t torn_bytes = 0;
  std::uint64_t valid_bytes = 0;     // header + committed records (where appending resumes)
};

// Checks a journal (header, then every record's framing and checksum) without decoding the
// edits. Errors name the journal file: kIo (cannot read), kParse (not a journal, corrupt header,
// a corrupt record followed by valid ones: "record 12 at byte 40960"), kUnsupported (a newer
// version). A torn or corrupt last record is not an error: it is reported and dropped. The
// fingerprint is not compared here.
Result<JournalSummary> scan_journal(const std::filesystem::path& path);

// Reads every committed record of the journal at `path` for the deck `expected`, one at a time,
// handing each to `step` (record index, kind, edit); a Status error from `step` stops the
// reading and is returned. Fingerprint mismatch: kChangedOnDisk saying what differs, and no
// record is read. Errors otherwise as scan_journal's, plus kParse for a record whose checksum
// holds but whose content is invalid (a count beyond the bytes there or beyond the deck's
// nodes/shells, an unknown change kind), naming record index, byte offset and field.
// Memory: one record at a time (its bytes plus its decoded Edit).
Result<JournalSummary> read_journal(const std::filesystem::path& path, const DeckFingerprint& expected,
                                    const std::function<Status(std::uint64_t, RecordKind, Edit&&)>& step);
// All committed records in memory.
Result<Recovered> read_journal(const std::filesystem::path& path, const DeckFingerprint& expected);

// Whether a deck has a journal to recover, for the CLI (`meshwright edit DECK --recover`) and
// the editor's question at open.
struct RecoveryProbe {
  enum class State : std::uint8_t {
    kNone,         // no journal file
    kEmpty,        // a journal with no committed step (nothing to recover)
    kRecoverable,  // matches the deck; `steps` committed steps to replay (a base record not counted)
    kMismatch,     // written for other deck bytes (edited or replaced since): not to be applied
    kUnreadable,   // not a journal, corrupt in the middle, unreadable: `message` says why
  };
  State state = State::kNone;
  std::filesystem::path journal;
  std::uint64_t steps = 0;
  bool torn_tail_dropped = false;
  std::string message;  // one line for the user
};
// `journal` defaults to journal_path_for(the deck's main file). Reads only the journal (framing
// and checksums), not the deck again.
RecoveryProbe probe_recovery(const io::Deck& deck, const std::optional<std::filesystem::path>& journal = {});
const char* recovery_state_name(RecoveryProbe::State s);  // "none", "empty", "recoverable", ...

// Re-applies the journal's steps to `doc` through its apply()/undo()/redo(), so that the
// model and the undo/redo history end as they were when the last committed step was written.
// `doc` must be the deck as opened (no steps taken) with no observer attached (or replay would
// journal the steps again). Undo/redo records carry the edit the session applied: after the
// document's undo/redo it is checked against the model (positions and flags bit for bit; a
// difference is kInternal naming the record). A journal started after a save begins with a base
// record (RecordKind::kBase): its exact positions, flags and named sets are applied as one first
// step, shells the session had deleted (which the saved deck leaves out) are mapped out of every
// later record, and steps the recovered history does not hold (undo past the save) are applied
// as new steps from their edits: positions and flags come back exactly, the history back to the
// save. A later record that names a shell deleted at the save (e.g. undoing the deletion) cannot
// be replayed: kUnsupported naming the record. On an error the document is in a partial
// state: discard it.
Result<JournalSummary> replay(Document& doc, const std::filesystem::path& path, const DeckFingerprint& expected);

// The journal as the Document's observer (document.h): appends each applied step (fdatasync
// before apply/undo/redo return; a failed append makes the Document take the step back), and
// after a save starts a fresh journal beside the saved deck for the saved bytes. Attach with
// start() or recover(); it must stay alive while attached (doc.set_observer(nullptr) detaches),
// and the document must not move while it is attached (both hold a pointer to the other).
class DocumentJournal final : public DocumentObserver {
 public:
  // Starts an empty journal for `doc` as it is now (opened, nothing unsaved) at `journal`
  // (default journal_path_for(doc.path()); a document built in code has no path: give one) and
  // attaches it. An existing journal there is replaced: call probe_recovery first.
  static Result<std::unique_ptr<DocumentJournal>> start(Document& doc,
                                                        const std::optional<std::filesystem::path>& journal = {});
  // Replays the journal into `doc` (as opened, no steps taken, no observer attached), then
  // attaches it for appending after the recovered steps (a torn tail truncated). `summary`, when
  // given, receives what was replayed. On an error nothing is attached; discard `doc` when the
  // error came from replaying (kInternal or an apply error naming the record).
  static Result<std::unique_ptr<DocumentJournal>> recover(Document& doc,
                                                          const std::optional<std::filesystem::path>& journal = {},
                                                          JournalSummary* summary = nullptr);

  Status on_applied(const Edit& applied, ApplyKind kind) override;
  // `written`: the saved main file. The saved deck's fingerprint is read from the files as
  // written (io::deck_output_paths; counts: the model's nodes and its shells not deleted); the
  // new journal is journal_path_for(written), or the same explicit path when one was given, and
  // starts with a base record of the flags and named sets (what the deck file does not keep).
  Status on_saved(const std::filesystem::path& written) override;

  const Journal& journal() const { return journal_; }

 private:
  DocumentJournal(Document& doc, Journal j, bool explicit_path, std::uint64_t positions_at_open);

  Document* doc_ = nullptr;
  Journal journal_;
  io::DeckSource layout_;  // the deck's files (paths, include names; no text) as last opened or saved
  bool explicit_path_ = false;
  std::uint64_t positions_at_open_ = 0;  // the model's position version when the deck was opened
};

// The same as probe_recovery(deck) for a deck on disk: reads it (io::read_deck, default options)
// to fingerprint it. Errors: the deck cannot be read.
Result<RecoveryProbe> probe_recovery_at(const std::filesystem::path& deck_path,
                                        const std::optional<std::filesystem::path>& journal = {});

// Whether the model holds the values `e` sets (new positions bit for bit, new flags); changes
// other than moves and flags are not checked. The first difference is the error.
Status check_edit_result(const Model& model, const Edit& e);

// --- serialisation, for tests, benches and fuzzing -------------------------------------------
// Appends the payload bytes of one edit to `out` (docs/journal.md, "Edit payload").
// kInvalidArgument when the edit's parallel arrays disagree in length (nothing appended then).
Status encode_edit(const Edit& e, std::vector<std::uint8_t>& out);
// Decodes a payload. `max_nodes`/`max_shells` bound every count and index (the deck's counts
// plus what earlier records appended); they grow by what this edit appends. Errors name the
// field and its byte offset within the payload.
Result<Edit> decode_edit(std::span<const std::uint8_t> payload, std::uint64_t& max_nodes, std::uint64_t& max_shells);

}  // namespace mw::edit
