// JsonLocator (json_locator.h): one pass over a JSON text that nlohmann has already accepted.
#include "core/base/json_locator.h"

namespace mw {

JsonLocator::JsonLocator(std::string_view text, int max_depth) : text_(text), max_depth_(max_depth) { value("", 0); }

void JsonLocator::skip_ws() {
  while (pos_ < text_.size() && (text_[pos_] == ' ' || text_[pos_] == '\t' || text_[pos_] == '\n' || text_[pos_] == '\r'))
    ++pos_;
}

// At '"': the raw text up to the closing quote (escapes kept).
std::string JsonLocator::string_token() {
  std::string s;
  ++pos_;
  while (pos_ < text_.size() && text_[pos_] != '"') {
    if (text_[pos_] == '\\' && pos_ + 1 < text_.size()) s += text_[pos_++];
    s += text_[pos_++];
  }
  ++pos_;
  return s;
}

// Past the recorded levels a value is skipped without recursion: the text may nest deeper than
// the stack allows (a criteria file is scanned before nlohmann has judged it).
void JsonLocator::skip_nested() {
  std::size_t open = 0;
  while (pos_ < text_.size()) {
    const char ch = text_[pos_];
    if (ch == '"') {
      string_token();
      continue;
    }
    ++pos_;
    if (ch == '{' || ch == '[') {
      ++open;
    } else if (ch == '}' || ch == ']') {
      if (--open == 0) return;
    }
  }
}

void JsonLocator::value(const std::string& path, int depth) {
  skip_ws();
  if (pos_ >= text_.size()) return;
  const char ch = text_[pos_];
  if ((ch == '{' || ch == '[') && depth >= max_depth_) {
    skip_nested();
    return;
  }
  if (ch == '{' || ch == '[') {
    const bool object = ch == '{';
    ++pos_;
    for (std::size_t i = 0; pos_ < text_.size(); ++i) {
      skip_ws();
      if (pos_ >= text_.size()) return;
      if (text_[pos_] == (object ? '}' : ']')) {
        ++pos_;
        return;
      }
      const bool recorded = depth < max_depth_;
      std::string child;
      if (object) {
        const std::size_t at = pos_;
        const std::string key = string_token();
        child = path.empty() ? key : path + "." + key;
        if (recorded) offsets_.emplace(child, at);
        skip_ws();
        ++pos_;  // ':'
      } else {
        skip_ws();
        child = path + "[" + std::to_string(i) + "]";
        if (recorded) offsets_.emplace(child, pos_);
      }
      // Below the recorded levels no path is built (the paths of deep values would only cost).
      value(depth + 1 < max_depth_ ? child : std::string(), depth + 1);
      skip_ws();
      if (pos_ < text_.size() && text_[pos_] == ',') ++pos_;
    }
    return;
  }
  if (ch == '"') {
    string_token();
    return;
  }
  while (pos_ < text_.size() && text_[pos_] != ',' && text_[pos_] != '}' && text_[pos_] != ']' && text_[pos_] != ' ' &&
         text_[pos_] != '\n' && text_[pos_] != '\r' && text_[pos_] != '\t')
    ++pos_;
}

}  // namespace mw
