// JsonLocator: offsets of keys and array elements by path, the recorded depth, and texts that
// nest far deeper than the stack would allow a recursive scan.
#include <doctest/doctest.h>

#include <string>

#include "core/base/json_locator.h"

using mw::JsonLocator;

TEST_CASE("JsonLocator finds keys at their opening quote and elements at their first byte") {
  const std::string text = R"({"operations": [ {"op": "grow", "steps": 2}, 7 ], "k\"q": "x"})";
  const JsonLocator at(text, 3);
  CHECK(at.offset("operations") == text.find("\"operations\""));
  CHECK(at.offset("operations[0]") == text.find("{\"op\""));
  CHECK(at.offset("operations[0].op") == text.find("\"op\""));
  CHECK(at.offset("operations[0].steps") == text.find("\"steps\""));
  CHECK(at.offset("operations[1]") == text.find('7'));
  CHECK(at.offset("k\\\"q") == text.find("\"k\\"));  // keys are kept raw, escapes as written
  CHECK(at.offset("operations[2]") == std::string::npos);
  CHECK(at.offset("nothing") == std::string::npos);
}

TEST_CASE("JsonLocator records only the first max_depth levels") {
  const std::string text = R"({"a": {"b": {"c": [1, {"d": 2}]}}, "e": 3})";
  const JsonLocator shallow(text, 2);
  CHECK(shallow.offset("a") != std::string::npos);
  CHECK(shallow.offset("a.b") != std::string::npos);
  CHECK(shallow.offset("a.b.c") == std::string::npos);
  CHECK(shallow.offset("e") == text.find("\"e\""));  // the scan goes on after a deep value
  const JsonLocator deep(text, 64);
  CHECK(deep.offset("a.b.c[1].d") == text.find("\"d\""));
  CHECK(deep.offset("e") == text.find("\"e\""));
}

TEST_CASE("JsonLocator scans a text nested a million levels deep without recursing into it") {
  const std::size_t levels = 1'000'000;
  const std::string text = "{\"deep\": " + std::string(levels, '[') + std::string(levels, ']') + ", \"after\": \"]\"}";
  const JsonLocator at(text, 64);
  CHECK(at.offset("deep") == 1);
  CHECK(at.offset("after") == text.find("\"after\""));
  const std::string unclosed = "{\"deep\": " + std::string(levels, '{');  // not JSON: stops at the end
  CHECK(JsonLocator(unclosed, 64).offset("deep") == 1);
}
