#include "core/io/file_io.h"

#include "core/io/output_files.h"

#include <algorithm>
#include <cassert>
#include <cerrno>
#include <cstdio>
#include <cstring>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

namespace mw::io {

Result<std::string> read_file(const std::filesystem::path& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return make_error(ErrorCode::kIo, std::string("cannot open: ") + std::strerror(errno), path.string());
  struct stat st {};
  if (::fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
    ::close(fd);
    return make_error(ErrorCode::kIo, "not a regular file", path.string());
  }
  std::string text;
  text.resize(static_cast<std::size_t>(st.st_size));
  std::size_t got = 0;
  while (got < text.size()) {
    const ssize_t n = ::read(fd, text.data() + got, text.size() - got);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      const int err = errno;
      ::close(fd);
      if (n == 0) {
        text.resize(got);  // file shrank while reading: take what is there
        return text;
      }
      return make_error(ErrorCode::kIo, std::string("read failed: ") + std::strerror(err), path.string());
    }
    got += static_cast<std::size_t>(n);
  }
  ::close(fd);
  return text;
}

Status write_file_atomically(const std::filesystem::path& path, std::span<const std::string_view> chunks,
                             const std::function<Status()>& before_commit) {
  OutputBatch batch;
  if (Status st = batch.stage(path, chunks); !st) return st;
  return batch.commit(before_commit);
}

Status write_file_atomically(const std::filesystem::path& path, std::string_view text) {
  const std::string_view one[1] = {text};
  return write_file_atomically(path, std::span<const std::string_view>(one));
}

Status validate_edits(std::string_view text, std::vector<TextEdit>& edits, const std::string& file_name) {
  std::stable_sort(edits.begin(), edits.end(),
                   [](const TextEdit& a, const TextEdit& b) { return a.offset < b.offset; });
  std::uint64_t pos = 0;
  for (const TextEdit& e : edits) {
    if (e.offset < pos || e.offset > text.size() || e.length > text.size() - e.offset)
      return make_error(ErrorCode::kInternal,
                        "writer produced overlapping or out-of-range edits at byte " + std::to_string(e.offset),
                        file_name);
    pos = e.offset + e.length;
  }
  return ok_status();
}

std::vector<std::string_view> apply_edits(std::string_view text, std::vector<TextEdit>& edits) {
  std::stable_sort(edits.begin(), edits.end(),
                   [](const TextEdit& a, const TextEdit& b) { return a.offset < b.offset; });
  std::vector<std::string_view> out;
  out.reserve(edits.size() * 2 + 1);
  std::uint64_t pos = 0;
  for (const TextEdit& e : edits) {
    assert(e.offset >= pos && e.offset + e.length <= text.size());
    if (e.offset > pos) out.push_back(text.substr(pos, e.offset - pos));
    if (!e.replacement.empty()) out.emplace_back(e.replacement);
    pos = e.offset + e.length;
  }
  if (pos < text.size()) out.push_back(text.substr(pos));
  return out;
}

}  // namespace mw::io
