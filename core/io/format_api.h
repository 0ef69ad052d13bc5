// The functions every deck format provides (core/io/<format>/). Internal to core/io:
// callers use deck_io.h.
#pragma once

#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "core/io/deck_io.h"
#include "core/io/file_io.h"

namespace mw::io {
class TextStream;  // core/io/export_format.h
}

#define MW_DECLARE_DECK_FORMAT(ns)                                                               \
  namespace mw::io::ns {                                                                         \
  /* Parses `text` (the main file's bytes, read from `path`) and its includes. */               \
  Result<Deck> read(const std::filesystem::path& path, std::string text, const ReadOptions& options); \
  /* Edits that turn each source file into its updated text: per_file[i] for files[i].          \
     Moved nodes: their cards in the original field layout; deleted shells: cards removed;      \
     changed connectivity: cards rewritten; new nodes/shells: new blocks in the deck's style. */ \
  Status collect_edits(const Deck& deck, std::vector<std::vector<TextEdit>>& per_file,           \
                       WriteReport& report);                                                     \
  /* A fresh deck of this format for `model` (conversion from another format). With a         \
     `stream`, finished text is handed to it as the export goes and the result holds the rest. */ \
  Result<std::string> export_text(const Model& model, const ExportOptions& options,              \
                                  WriteReport& report, TextStream* stream = nullptr);            \
  }

MW_DECLARE_DECK_FORMAT(lsdyna)
namespace mw::io::lsdyna {
// Same as read(), the main file's text left in a file mapping (see SourceFile).
Result<Deck> read_mapped(const std::filesystem::path& path, std::shared_ptr<MappedText> text,
                         const ReadOptions& options);
}  // namespace mw::io::lsdyna
MW_DECLARE_DECK_FORMAT(radioss)
MW_DECLARE_DECK_FORMAT(nastran)
namespace mw::io::nastran {
// Same as read(), the main file's text left in a file mapping (see SourceFile); read_deck maps
// main files of at least ReadOptions::nastran_map_min_bytes.
Result<Deck> read_mapped(const std::filesystem::path& path, std::shared_ptr<MappedText> text,
                         const ReadOptions& options);
}  // namespace mw::io::nastran
MW_DECLARE_DECK_FORMAT(abaqus)

#undef MW_DECLARE_DECK_FORMAT
