// Where things stand in a JSON text. nlohmann's DOM keeps no positions, so the readers of
// JSON files (edit scripts, criteria files) scan the text once more and record the byte offset
// of each object key and array element by its path, so that errors found after parsing can
// still name a line and column.
#pragma once

#include <cstddef>
#include <string>
#include <string_view>
#include <unordered_map>

namespace mw {

// Byte offsets of the values of a JSON text by path: "operations[2].steps" for an object key
// (the offset of its opening quote), "parts[1]" for an array element (the offset of its first
// byte). Keys are kept raw (escapes as written), which is enough for the ASCII keys the readers
// look up. Only the first `max_depth` levels are recorded (level 0: the top-level value's
// members). The offsets mean something only for text that nlohmann accepts; on other text the
// scan still stops at its end. The text is read in the constructor only (offsets are copied).
// The scan recurses once per recorded level only, so any nesting is safe.
class JsonLocator {
 public:
  JsonLocator(std::string_view text, int max_depth);

  // The offset of `path`, or std::string_view::npos when the text has no such path (or it lies
  // deeper than max_depth).
  std::size_t offset(const std::string& path) const {
    const auto it = offsets_.find(path);
    return it == offsets_.end() ? std::string_view::npos : it->second;
  }

 private:
  void skip_ws();
  std::string string_token();
  void skip_nested();
  void value(const std::string& path, int depth);

  std::string_view text_;
  std::size_t pos_ = 0;
  int max_depth_;
  std::unordered_map<std::string, std::size_t> offsets_;
};

}  // namespace mw
