// Recent files and directory listings. See recent_files.h.
#include "editor/app/recent_files.h"

#include <algorithm>
#include <cstdlib>
#include <fstream>
#include <system_error>

#include "core/io/deck_io.h"
#include "core/io/output_files.h"

namespace mw::editor {
namespace {

bool has_control(const std::string& s) {
  return std::any_of(s.begin(), s.end(), [](char c) { return static_cast<unsigned char>(c) < 0x20 || c == 0x7f; });
}

bool acceptable(const std::string& line) {
  return !line.empty() && line.size() <= kMaxRecentPath && line.front() == '/' && !has_control(line);
}

}  // namespace

std::filesystem::path recent_files_path() {
  const char* xdg = std::getenv("XDG_CONFIG_HOME");
  // The XDG spec: a relative value is invalid and ignored.
  if (xdg && xdg[0] == '/') return std::filesystem::path(xdg) / "meshwright" / "recent";
  const char* home = std::getenv("HOME");
  if (home && home[0] == '/') return std::filesystem::path(home) / ".config" / "meshwright" / "recent";
  return {};
}

std::vector<std::string> read_recent(const std::filesystem::path& file) {
  std::vector<std::string> out;
  std::error_code ec;
  if (file.empty() || !std::filesystem::is_regular_file(file, ec)) return out;
  std::ifstream in(file, std::ios::binary);
  if (!in) return out;
  std::string text(kMaxRecentBytes, '\0');
  in.read(text.data(), std::streamsize(text.size()));
  text.resize(std::size_t(in.gcount()));
  for (std::size_t b = 0; b < text.size() && out.size() < kMaxRecent;) {
    std::size_t e = text.find('\n', b);
    // A last line cut by the byte limit is not a whole path.
    if (e == std::string::npos) {
      if (text.size() == kMaxRecentBytes) break;
      e = text.size();
    }
    std::string line = text.substr(b, e - b);
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (acceptable(line) && std::find(out.begin(), out.end(), line) == out.end()) out.push_back(std::move(line));
    b = e + 1;
  }
  return out;
}

std::vector<std::string> add_recent(std::vector<std::string> list, const std::string& path) {
  std::error_code ec;
  std::filesystem::path p = std::filesystem::absolute(path, ec);
  if (ec) return list;
  const std::string s = p.lexically_normal().string();
  if (!acceptable(s)) return list;
  list.erase(std::remove(list.begin(), list.end(), s), list.end());
  list.insert(list.begin(), s);
  if (list.size() > kMaxRecent) list.resize(kMaxRecent);
  return list;
}

Status write_recent(const std::filesystem::path& file, const std::vector<std::string>& list) {
  if (file.empty()) return make_error(ErrorCode::kIo, "recent files: no place for them (neither XDG_CONFIG_HOME nor HOME is set)");
  std::string text;
  for (std::size_t i = 0; i < list.size() && i < kMaxRecent; ++i)
    if (acceptable(list[i])) text += list[i] + "\n";
  io::WritePolicy policy;
  policy.make_folders = true;
  return io::write_output_file(file, text, policy);
}

Result<DirListing> list_directory(const std::filesystem::path& dir_in, bool hidden) {
  std::error_code ec;
  DirListing out;
  out.dir = std::filesystem::absolute(dir_in, ec).lexically_normal();
  if (ec) return make_error(ErrorCode::kIo, "cannot read the folder " + dir_in.string() + ": " + ec.message());
  std::filesystem::directory_iterator it(out.dir, std::filesystem::directory_options::skip_permission_denied, ec);
  if (ec) return make_error(ErrorCode::kIo, "cannot read the folder " + out.dir.string() + ": " + ec.message());
  for (const std::filesystem::directory_iterator end; it != end; it.increment(ec)) {
    if (ec) break;
    DirEntry e;
    e.name = it->path().filename().string();
    if (e.name.empty() || has_control(e.name) || (!hidden && e.name.front() == '.')) continue;
    if (out.entries.size() >= kMaxDirectoryEntries) {
      out.truncated = true;
      break;
    }
    std::error_code sec;
    e.directory = it->is_directory(sec);  // follows links, as opening would
    if (!e.directory) {
      e.size = it->is_regular_file(sec) ? it->file_size(sec) : 0;
      e.deck = io::format_from_extension(it->path()).has_value();
    }
    out.entries.push_back(std::move(e));
  }
  std::sort(out.entries.begin(), out.entries.end(), [](const DirEntry& a, const DirEntry& b) {
    return a.directory != b.directory ? a.directory : a.name < b.name;
  });
  return out;
}

}  // namespace mw::editor
