// JSON text of every report Meshwright writes (check --json, relax --report, info --json,
// criteria files). Titles and names come from decks in any encoding (Latin-1 part titles are
// common); nlohmann's dump throws type_error 316 on bytes that are not UTF-8, so every writer
// goes through json_text, which replaces each invalid byte sequence with U+FFFD (the
// replacement character, written as UTF-8 since ensure_ascii is off). Valid UTF-8 passes
// through unchanged. NaN and infinities are written as null (nlohmann's rule).
#pragma once

#include <string>

#include <nlohmann/json.hpp>

namespace mw {

// `j` as JSON text, indented by `indent` spaces per level (-1: one line); never throws on
// string contents.
template <class Json>
std::string json_text(const Json& j, int indent = 2) {
  return j.dump(indent, ' ', false, Json::error_handler_t::replace);
}

}  // namespace mw
