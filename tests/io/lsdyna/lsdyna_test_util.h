// Helpers of the LS-DYNA reader/writer tests: decks from strings, files, line diffs.
#pragma once

#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <string_view>
#include <vector>

#include "core/io/deck_io.h"
#include "core/io/file_io.h"
#include "tests/support/test_paths.h"

namespace mw::test::lsdyna {

inline void write_text(const std::filesystem::path& p, std::string_view text) {
  std::filesystem::create_directories(p.parent_path());
  std::ofstream f(p, std::ios::binary);
  f.write(text.data(), static_cast<std::streamsize>(text.size()));
}

inline std::string slurp(const std::filesystem::path& p) {
  std::ifstream f(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>()};
}

// Read options set field by field (designated initialisers would have to name every member).
inline io::ReadOptions read_options(bool follow_includes, bool parallel = true) {
  io::ReadOptions o;
  o.follow_includes = follow_includes;
  o.parallel = parallel;
  return o;
}

// Reads `text` as an LS-DYNA deck named `name` in the test's own output folder.
inline Result<io::Deck> read_text(const std::string& test, std::string_view text, const std::string& name = "deck.k",
                                  io::ReadOptions options = {}) {
  const std::filesystem::path p = output_dir("lsdyna_" + test) / name;
  write_text(p, text);
  return io::read_deck(p, io::DeckFormat::kLsDyna, options);
}

// The lines of a text, without their line breaks.
inline std::vector<std::string> lines_of(std::string_view text) {
  std::vector<std::string> out;
  std::size_t pos = 0;
  while (pos < text.size()) {
    std::size_t e = text.find('\n', pos);
    if (e == std::string_view::npos) e = text.size();
    std::string_view l = text.substr(pos, e - pos);
    if (!l.empty() && l.back() == '\r') l.remove_suffix(1);
    out.emplace_back(l);
    pos = e + 1;
  }
  return out;
}

// 0-based line of a byte offset.
inline std::size_t line_index(std::string_view text, std::uint64_t offset) {
  std::size_t n = 0;
  for (std::uint64_t i = 0; i < offset && i < text.size(); ++i) n += text[i] == '\n';
  return n;
}

}  // namespace mw::test::lsdyna
