#include "editor/cli/cli_json.h"

#include <algorithm>
#include <cctype>
#include <iostream>
#include <ostream>
#include <streambuf>

#include "core/base/json_text.h"
#include "editor/cli/cli_checks.h"
#include "editor/cli/cli_common.h"

namespace mw::cli {

namespace {

bool names_json_file(const std::string& token) {
  if (token.size() < 5) return false;
  std::string ext = token.substr(token.size() - 5);
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  return ext == ".json";
}

// A stream buffer that accepts and drops everything.
class NullBuffer : public std::streambuf {
 protected:
  int overflow(int c) override { return traits_type::not_eof(c); }
  std::streamsize xsputn(const char*, std::streamsize n) override { return n; }
};

// stdout's own buffer while std::cout is reserved for the JSON object; null otherwise.
std::streambuf* real_stdout = nullptr;

}  // namespace

std::vector<std::string> normalize_json_arguments(int argc, const char* const* argv) {
  std::vector<std::string> out;
  out.reserve(static_cast<std::size_t>(std::max(argc, 0)));
  bool options_ended = false;
  for (int i = 0; i < argc; ++i) {
    std::string token = argv[i];
    if (!options_ended && token == "--") options_ended = true;
    if (!options_ended && i > 0 && token == "--json") {
      // An empty next token is taken too, so that `--json ''` is refused as an empty path.
      const bool takes_next = i + 1 < argc && (std::string(argv[i + 1]).empty() ||
                                               std::string(argv[i + 1]) == kJsonStdout || names_json_file(argv[i + 1]));
      if (!takes_next) token = std::string("--json=") + kJsonStdout;
    }
    out.push_back(std::move(token));
  }
  return out;
}

CLI::Option* add_json_option(CLI::App* app, std::string& target, const std::string& what) {
  return app
      ->add_option("--json", target,
                   "Write " + what +
                       " as one JSON object: --json alone to stdout (then no text summary), --json=PATH "
                       "to that file (--json PATH when PATH ends in .json; - is stdout)")
      ->check(non_empty());
}

bool emit_json(const std::string& target, const nlohmann::ordered_json& j, const io::WritePolicy& policy) {
  return emit_json_text(target, json_text(j), policy);
}

bool emit_json(const std::string& target, const nlohmann::json& j, const io::WritePolicy& policy) {
  return emit_json_text(target, json_text(j), policy);
}

bool emit_json_text(const std::string& target, std::string text, const io::WritePolicy& policy) {
  if (text.empty() || text.back() != '\n') text += '\n';
  if (json_to_stdout(target)) {
    std::ostream out(real_stdout ? real_stdout : std::cout.rdbuf());
    out << text << std::flush;
    if (!out) {
      std::cerr << "meshwright: error: cannot write the JSON object to stdout\n";
      return false;
    }
    return true;
  }
  return write_output(target, text, policy);
}

nlohmann::ordered_json diagnostics_json(const Diagnostics& d) {
  nlohmann::ordered_json a = nlohmann::ordered_json::array();
  for (const Diagnostic& x : d) {
    nlohmann::ordered_json o;
    o["severity"] = x.severity == Severity::kNote ? "note" : "warning";
    o["file"] = x.file;
    o["line"] = x.line;
    o["column"] = x.column;
    o["keyword"] = x.keyword;
    o["message"] = x.message;
    a.push_back(std::move(o));
  }
  return a;
}

void reserve_stdout_for_json(const std::string& json_target) {
  if (!json_to_stdout(json_target) || real_stdout) return;
  real_stdout = std::cout.rdbuf();
  std::cout.rdbuf(new NullBuffer);  // never freed: std::cout outlives every static
}

}  // namespace mw::cli
