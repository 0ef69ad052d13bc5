// libFuzzer target for one deck reader (MW_FUZZ_FORMAT picks which): any byte string must
// come back as a deck or as an Error, never as a crash, hang or sanitizer report. When it
// reads, writing it back losslessly must reproduce the input byte for byte.
//
// Include trees: the input is cut at each "\n@@\n" into a main file and up to seven files
// named a.inc ... g.inc, laid out in a private temporary folder (g.inc in a subfolder sub/),
// and read with includes followed, within small input limits. Whatever the names in the
// decks say (`../../x`, absolute paths, FIFOs, cycles, diamonds), the read ends with a deck or
// an Error, and an unedited write to an output folder writes no file outside that folder.
#include <unistd.h>

#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <string_view>
#include <vector>

#include "core/io/deck_io.h"
#include "core/io/file_io.h"
#include "core/io/format_api.h"

namespace {

namespace fs = std::filesystem;

const fs::path& scratch() {
  static const fs::path dir = [] {
    fs::path d = fs::temp_directory_path() / ("mw-fuzz-" + std::to_string(::getpid()));
    fs::remove_all(d);
    fs::create_directories(d / "in" / "sub");
    return d;
  }();
  return dir;
}

const char* main_name() {
  switch (static_cast<mw::io::DeckFormat>(MW_FUZZ_FORMAT)) {
    case mw::io::DeckFormat::kLsDyna: return "main.k";
    case mw::io::DeckFormat::kRadioss: return "main_0000.rad";
    case mw::io::DeckFormat::kNastran: return "main.bdf";
    case mw::io::DeckFormat::kAbaqus: return "main.inp";
  }
  return "main";
}

void no_edits_expected(const mw::io::Deck& deck) {
  using namespace mw::io;
  WriteReport report;
  std::vector<std::vector<TextEdit>> per_file(deck.source.files.size());
  mw::Status st = mw::ok_status();
  switch (deck.source.format) {
    case DeckFormat::kLsDyna: st = lsdyna::collect_edits(deck, per_file, report); break;
    case DeckFormat::kRadioss: st = radioss::collect_edits(deck, per_file, report); break;
    case DeckFormat::kNastran: st = nastran::collect_edits(deck, per_file, report); break;
    case DeckFormat::kAbaqus: st = abaqus::collect_edits(deck, per_file, report); break;
  }
  if (st)
    for (const auto& edits : per_file)
      if (!edits.empty()) std::abort();  // an unedited deck must round-trip unchanged
}

void include_tree(std::string_view text) {
  using namespace mw::io;
  const fs::path in = scratch() / "in";
  static const char* const kNames[] = {"a.inc", "b.inc", "c.inc", "d.inc", "e.inc", "f.inc", "sub/g.inc"};
  std::vector<std::string_view> parts;
  for (std::size_t pos = 0; parts.size() < 8;) {
    const std::size_t cut = text.find("\n@@\n", pos);
    parts.push_back(text.substr(pos, cut == std::string_view::npos ? std::string_view::npos : cut - pos));
    if (cut == std::string_view::npos) break;
    pos = cut + 4;
  }
  for (std::size_t i = 0; i < 8; ++i) {
    const fs::path p = i == 0 ? in / main_name() : in / kNames[i - 1];
    std::error_code ec;
    fs::remove(p, ec);
    if (i < parts.size()) {
      std::ofstream out(p, std::ios::binary);
      out.write(parts[i].data(), static_cast<std::streamsize>(parts[i].size()));
    }
  }
  ReadOptions options;
  options.parallel = false;
  options.limits.max_files = 64;
  options.limits.max_total_bytes = 4u << 20;
  mw::Result<Deck> deck = read_deck(in / main_name(), static_cast<DeckFormat>(MW_FUZZ_FORMAT), options);
  if (!deck) return;
  no_edits_expected(*deck);
  const fs::path out = scratch() / "out" / "o";
  std::error_code ec;
  fs::remove_all(scratch() / "out", ec);
  mw::Result<WriteReport> w = write_deck(*deck, out / main_name());
  if (!w) return;
  const fs::path root = fs::weakly_canonical(out);
  for (const fs::path& f : w->files_written) {
    const fs::path rel = fs::weakly_canonical(f).lexically_relative(root);
    if (rel.empty() || *rel.begin() == "..") std::abort();  // written outside the output folder
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace mw::io;
  std::string text(reinterpret_cast<const char*>(data), size);
  if (text.find("\n@@\n") != std::string::npos) {
    include_tree(text);
    return 0;
  }
  ReadOptions options;
  options.follow_includes = false;  // a single file: includes are kept, not opened
  options.parallel = false;
  mw::Result<Deck> deck = read_deck_text("fuzz-input", text, static_cast<DeckFormat>(MW_FUZZ_FORMAT), options);
  if (!deck) return 0;
  no_edits_expected(*deck);
  return 0;
}
